"""Jump Point Search for 8-connected grids without corner cutting.

Jump Point Search (JPS; D. Harabor and A. Grastien, "Online Graph Pruning for
Pathfinding on Grid Maps", AAAI 2011) is A* on a uniform-cost 8-connected grid
whose successor generation skips the many symmetric (equal-cost, differently
ordered) paths of open areas: from a node it scans straight or diagonal lines
and puts only "jump points" on the open list. The returned cost is the same
optimal cost A* finds (for an admissible heuristic), usually after far fewer
heap operations. It is not in the paper: it is a faster kernel for the A*
planning of Celebi et al. 2021 (Section 2, Eqs. 1-5), reached through
``parking.plan(..., algorithm="jps")``. This module implements the variant for
the move rule of :mod:`parking.gridsearch` and the Moving AI / GPPC benchmarks:
straight steps cost D, diagonal steps sqrt(2) * D, and a diagonal step needs
both orthogonally adjacent cells free (no corner cutting; the rule of Harabor
and Grastien, "Improving Jump Point Search", ICAPS 2014). The code is ours; the
rules below are derived for this move set.

Notation: x is the node being expanded, p its parent (the previous jump point),
d = (dr, dc) the unit direction of travel from p to x (each component -1, 0, 1).
"Free" means inside the grid and not blocked.

Canonical paths. Among the optimal paths between two cells, JPS keeps the ones
that take diagonal steps as early as possible ("diagonal first") and change
direction only at jump points. Swapping a straight step followed by a diagonal
step into diagonal-then-straight, e.g. E then SE into SE then E, keeps the cost
and needs one extra free cell, the southern neighbour of the cell the pair
starts from. So a straight-then-diagonal order is only needed where that cell
is blocked: this is where the forced neighbours below come from.

Pruning rules (the neighbours of x kept given d):

* Diagonal d = (dr, dc): the natural neighbours x + (dr, 0), x + (0, dc) and
  x + (dr, dc). A diagonal move has **no forced neighbours** without corner
  cutting: the step p -> x needed p + (dr, 0) = x - (0, dc) and p + (0, dc) =
  x - (dr, 0) free, and then every other neighbour n of x is reached from p
  without x at no more cost than through x (e.g. x + (-dr, dc) = p + (0, 2 dc):
  2 D through p + (0, dc) against 2 sqrt(2) D through x).
* Straight, e.g. east d = (0, 1): the natural neighbour x + (0, 1). For each side
  s in {(-1, 0), (1, 0)}: if x + s is free but p + s = x - d + s is blocked, then
  x + s is **forced** (p cannot step to it diagonally, and the only paths of
  cost <= 2 D from p pass x), and so is x + d + s (p -> x -> x + d + s costs
  D + sqrt(2) D; the diagonal-first alternative p -> x + s is illegal, and
  p -> x -> x + s -> x + d + s costs 3 D). If p + s is free, x + s and x + d + s
  are reached at no more cost through p + s / the diagonal p -> x + s and are
  pruned. (If x + s is blocked the diagonal x -> x + d + s is illegal anyway.)
* Start: all legal moves.

Jumping. From x in a straight direction d the scan steps y = x + d, x + 2d, ...
and stops with no successor at the first blocked cell, or returns y as a jump
point if y is the goal or has a forced neighbour (the straight rule above with
p = y - d, i.e. y + s free and y - d + s blocked). From x in a diagonal
direction d it steps y = x + d, x + 2d, ... as long as each diagonal step is
legal (both orthogonal cells and the target free), and returns y if y is the
goal or if a straight scan from y along (dr, 0) or along (0, dc) finds a jump
point (then y is where the path must turn). Every edge between a jump point and
its parent is therefore a straight or a diagonal segment of k steps, cost k D or
k sqrt(2) D; the returned path expands each segment into its cells.

Block-based scanning. The straight jumps read the grid 64 cells at a time
(as warthog's jps2 and Harabor and Grastien's JPS+ do): the context packs the
blocked cells into 64-bit words per row and per column, and one word of the
line scanned and of its two side lines gives, for 64 cells at once, which are
blocked and which have a forced neighbour (a side cell free here but blocked one
step back); the first such cell, or the goal, ends the jump. The result is that
of the cell-by-cell rule above, cell for cell (tests/test_search_context.py
checks it against a slow scan). Diagonal jumps step cell by cell and start the
two straight jumps from each cell.

Early exit. With a consistent heuristic, when the goal is generated with a g no
larger than the f of the node being expanded, the goal is the next node the
search would pop, with this parent; the kernel stops there instead of scanning
the node's remaining directions, which gives the same path, cost, ``expanded``
and closed marks as the full search.

Search. The open list, keys and tie-breaking are those of the A* kernel in
:mod:`parking.astar`, both defined in :mod:`parking.gridsearch` (16-byte entries
ordered by f, then float32 h, then flat cell index, pushed and popped by its
``_heap_push`` and ``_heap_pop``; one node state per cell, no reopening of
closed nodes; a parent is replaced only on a strictly smaller g), and the node
arrays are those of the same search context. There is no "pending" slot in
front of the heap as in the A* kernel: JPS pushes few entries, so it would save
little. The direction of
travel into a node is not stored: it is the sign of the offset from its parent
(start: no parent, all moves). As in the original JPS, a cell has one search
state whichever direction it is reached from (the pruning at its expansion uses
the direction from its parent at that time); tests/test_jps.py checks the
resulting costs against a plain Dijkstra on random grids and against the Moving
AI optima. A heuristic consistent on unit steps is consistent on segments
(triangle inequality), so every admissible heuristic of :mod:`parking.gridsearch`
gives the optimal cost; the inadmissible ones (manhattan on 8, chebyshev with
D > sqrt(2)) give legal but possibly longer paths, as with A*.

``expanded`` counts the jump points popped from the open list and closed (the
start, and the goal when it is found). It is **not** comparable with A*'s count
of expanded cells: each JPS expansion also scans many cells (often hundreds)
that are never put on the open list. Likewise ``Plan.closed``
(``keep_closed=True``) marks only the closed jump points, not the scanned cells.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from numba import config as _numba_config

if _numba_config.DISABLE_JIT:
    # numba's bit-count intrinsics cannot run as Python; these twins let NUMBA_DISABLE_JIT=1
    # (the coverage run) execute the same scans.
    def trailing_zeros(m):
        m = int(m)
        return (m & -m).bit_length() - 1

    def leading_zeros(m):
        return 64 - int(m).bit_length()
else:
    from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros

from .gridsearch import _h, _heap_pop, _heap_push

__all__: list[str] = []  # private kernel; the public entry point is parking.plan

# Directions in the order of parking.astar: N, S, W, E, NW, NE, SW, SE.
_DR = (-1, 1, 0, 0, -1, -1, 1, 1)
_DC = (0, 0, -1, 1, -1, 1, -1, 1)


# inline="always" (numba-level inlining) for the two word scans: left to LLVM, the
# diagonal jump, which calls them from four places, ran five times slower (numba
# 0.68, 8room_000). Re-measure after editing.
@njit(cache=True, inline="always")
def _scan_up(bits, line, pos, goal_line, goal_pos):
    """Jump along one line of the bit grid towards larger positions, 64 cells a step.

    ``bits[line]`` holds the blocked cells of the line scanned (a row for an
    east scan, a column for a south scan), ``bits[line - 1]`` and
    ``bits[line + 1]`` those of its two sides. From position ``pos`` it looks
    at pos + 1, pos + 2, ... for the first cell y that is blocked (returns -1),
    is the goal, or has a forced neighbour: a side cell free at y but blocked at
    y - 1. Returns y (a position on the line), exactly as the cell-by-cell scan
    of the module docstring does.
    """
    one = np.uint64(1)
    top = np.uint64(63)
    la = line - 1
    lb = line + 1
    y = pos + 1
    w = y >> 6
    # Everything below y in the first word is ignored.
    first = ~((one << np.uint64(y & 63)) - one)
    goal_w = -1
    goal_bit = np.uint64(0)
    if goal_line == line and goal_pos > pos:
        goal_w = goal_pos >> 6
        goal_bit = one << np.uint64(goal_pos & 63)
    while True:
        a = bits[la, w]
        b = bits[lb, w]
        mid = bits[line, w]
        if w > 0:
            a_prev = (a << one) | (bits[la, w - 1] >> top)
            b_prev = (b << one) | (bits[lb, w - 1] >> top)
        else:
            a_prev = a << one
            b_prev = b << one
        m = mid | (a_prev & ~a) | (b_prev & ~b)
        if w == goal_w:
            m |= goal_bit
        m &= first
        if m != 0:
            t = np.int64(trailing_zeros(m))
            if (mid >> np.uint64(t)) & one:
                return -1
            return (w << 6) + t
        first = ~np.uint64(0)
        w += 1


@njit(cache=True, inline="always")
def _scan_down(bits, line, pos, goal_line, goal_pos):
    """As :func:`_scan_up`, towards smaller positions (west or north): forced where a
    side cell is free at y but blocked at y + 1."""
    one = np.uint64(1)
    top = np.uint64(63)
    la = line - 1
    lb = line + 1
    y = pos - 1
    w = y >> 6
    # Everything above y in the first word is ignored (2 << 63 wraps to 0: all ones).
    first = (np.uint64(2) << np.uint64(y & 63)) - one
    goal_w = -1
    goal_bit = np.uint64(0)
    if goal_line == line and goal_pos < pos:
        goal_w = goal_pos >> 6
        goal_bit = one << np.uint64(goal_pos & 63)
    while True:
        a = bits[la, w]
        b = bits[lb, w]
        mid = bits[line, w]
        a_next = (a >> one) | (bits[la, w + 1] << top)
        b_next = (b >> one) | (bits[lb, w + 1] << top)
        m = mid | (a_next & ~a) | (b_next & ~b)
        if w == goal_w:
            m |= goal_bit
        m &= first
        if m != 0:
            t = 63 - np.int64(leading_zeros(m))
            if (mid >> np.uint64(t)) & one:
                return -1
            return (w << 6) + t
        first = ~np.uint64(0)
        w -= 1


@njit(cache=True)
def _scan_straight(row_bits, col_bits, Wp, pr, pc, dr, dc, goal_pr, goal_pc):
    """Jump from padded cell (pr, pc) in the straight direction (dr, dc); flat index of the jump point or -1."""
    if dr == 0:
        if dc > 0:
            x = _scan_up(row_bits, pr, pc, goal_pr, goal_pc)
        else:
            x = _scan_down(row_bits, pr, pc, goal_pr, goal_pc)
        return -1 if x < 0 else pr * Wp + x
    if dr > 0:
        x = _scan_up(col_bits, pc, pr, goal_pc, goal_pr)
    else:
        x = _scan_down(col_bits, pc, pr, goal_pc, goal_pr)
    return -1 if x < 0 else x * Wp + pc


@njit(cache=True)
def _scan_diagonal(mark, row_bits, col_bits, Wp, pr, pc, dr, dc, goal_pr, goal_pc):
    """Jump from padded cell (pr, pc) diagonally along (dr, dc).

    Returns the flat index of the first jump point (the goal or a cell from
    which a straight scan along (dr, 0) or along (0, dc) finds one), or -1 when
    the next diagonal step is illegal (``mark[0]``, a ring cell, is the blocked
    mark).
    """
    blocked = mark[0]
    off_r = dr * Wp
    y = pr * Wp + pc
    while True:
        if mark[y + off_r] == blocked or mark[y + dc] == blocked:
            return -1
        y += off_r + dc
        pr += dr
        pc += dc
        if mark[y] == blocked:
            return -1
        if pr == goal_pr and pc == goal_pc:
            return y
        if (_scan_up(col_bits, pc, pr, goal_pc, goal_pr) if dr > 0
                else _scan_down(col_bits, pc, pr, goal_pc, goal_pr)) >= 0:
            return y
        if (_scan_up(row_bits, pr, pc, goal_pr, goal_pc) if dc > 0
                else _scan_down(row_bits, pr, pc, goal_pr, goal_pc)) >= 0:
            return y


@njit(cache=True)
def _jps(mark, row_bits, col_bits, g, parent, heap, search, Wp, start_r, start_c, goal_r, goal_c, h_code, D,
         exit_early):
    """Jump Point Search on the padded grid of a :class:`~parking.gridsearch.SearchContext`.

    8-connected, no corner cutting. ``mark``, g, parent, heap and the return
    value as in ``parking.astar._astar``; ``row_bits``/``col_bits`` are the
    context's bit grids. The path lists every cell start to goal inclusive and
    ``expanded`` counts closed jump points. On return the closed jump points
    carry the mark ``search + 1``.

    ``exit_early`` (for consistent heuristics): when the goal is generated with
    g no larger than the f of the node being expanded, it would be the next node
    popped (every other entry has f >= that f, and among equal f the goal's h = 0
    comes first) with this parent (no later successor can lower its g), so the
    search stops there without scanning the remaining directions. The result,
    including ``expanded`` and the closed marks, is that of the full search.
    """
    D2 = math.sqrt(2.0) * D
    zero = np.uint64(0)
    one = np.uint64(1)
    low32 = np.int64(0xFFFFFFFF)
    blocked = mark[0]  # the padding ring's first cell is always blocked
    is_open = search
    is_closed = search + 1

    dir_dr = np.array(_DR, dtype=np.int64)
    dir_dc = np.array(_DC, dtype=np.int64)
    # dir_index[dr + 1, dc + 1] = index k of direction (dr, dc) in _DR/_DC.
    dir_index = np.array([[4, 0, 5], [2, -1, 3], [6, 1, 7]], dtype=np.int64)

    f_buf = np.empty(1, dtype=np.float64)
    f_bits = f_buf.view(np.int64)
    h_buf = np.empty(1, dtype=np.float32)
    h_bits = h_buf.view(np.int32)

    size = zero
    goal_pr = goal_r + 1
    goal_pc = goal_c + 1
    start = (start_r + 1) * Wp + start_c + 1
    goal = goal_pr * Wp + goal_pc
    g[start] = 0.0
    parent[start] = -1
    mark[start] = is_open
    h0 = _h(h_code, start_r, start_c, goal_r, goal_c, D, D2)
    f_buf[0] = h0
    h_buf[0] = h0
    heap[0, 0] = f_bits[0]
    heap[0, 1] = (np.int64(h_bits[0]) << 32) | start
    size = one

    expanded = 0
    found = False
    while size > zero:
        k0, k1 = _heap_pop(heap, size)
        size -= one
        node = k1 & low32
        if mark[np.uint64(node)] == is_closed:  # outdated entry (lazy deletion)
            continue
        mark[np.uint64(node)] = is_closed
        expanded += 1
        if node == goal:
            found = True
            break

        r = node // Wp - 1
        c = node - (r + 1) * Wp - 1
        g_node = g[node]
        f_bits[0] = k0
        f_node = f_buf[0]

        # Directions to scan, as a bit mask over the 8 directions.
        par = parent[node]
        if par == -1:
            mask = 0xFF  # start: every legal move
        else:
            pr = par // Wp - 1
            pc = par - (pr + 1) * Wp - 1
            dr = int(r > pr) - int(r < pr)
            dc = int(c > pc) - int(c < pc)
            if dr != 0 and dc != 0:
                # Diagonal: its two components and itself; no forced neighbours.
                mask = (
                    (1 << dir_index[dr + 1, 1])
                    | (1 << dir_index[1, dc + 1])
                    | (1 << dir_index[dr + 1, dc + 1])
                )
            else:
                # Straight: the natural direction, plus for each side s with x + s
                # free and p-side x - d + s blocked the side s and the diagonal d + s.
                mask = 1 << dir_index[dr + 1, dc + 1]
                back = -(dr * Wp + dc)
                for s in (-1, 1):
                    if dr == 0:
                        s_off = s * Wp
                    else:
                        s_off = s
                    if mark[np.uint64(node + s_off)] != blocked and (
                        mark[np.uint64(node + back + s_off)] == blocked
                    ):
                        if dr == 0:
                            mask |= (1 << dir_index[s + 1, 1]) | (1 << dir_index[s + 1, dc + 1])
                        else:
                            mask |= (1 << dir_index[1, s + 1]) | (1 << dir_index[dr + 1, s + 1])

        for k in range(8):
            if not (mask >> k) & 1:
                continue
            kr = dir_dr[k]
            kc = dir_dc[k]
            if k < 4:
                jp = _scan_straight(row_bits, col_bits, Wp, r + 1, c + 1, kr, kc, goal_pr, goal_pc)
            else:
                jp = _scan_diagonal(mark, row_bits, col_bits, Wp, r + 1, c + 1, kr, kc, goal_pr, goal_pc)
            if jp < 0:
                continue
            st = mark[np.uint64(jp)]
            if st == is_closed:
                continue
            jr = jp // Wp - 1
            jc = jp - (jr + 1) * Wp - 1
            steps = max(abs(jr - r), abs(jc - c))
            g_new = g_node + steps * (D if k < 4 else D2)
            if st == is_open and g_new >= g[jp]:
                continue
            g[jp] = g_new
            parent[jp] = node
            mark[np.uint64(jp)] = is_open
            if exit_early and jp == goal and g_new <= f_node:
                mark[np.uint64(jp)] = is_closed
                expanded += 1
                found = True
                break
            h_nb = _h(h_code, jr, jc, goal_r, goal_c, D, D2)
            f_buf[0] = g_new + h_nb
            h_buf[0] = h_nb
            heap = _heap_push(heap, size, f_bits[0], (np.int64(h_bits[0]) << 32) | jp)
            size += one
        if found:
            break

    if not found:
        return np.empty((0, 2), dtype=np.int64), np.inf, expanded, False, heap

    # Expand the jump-point chain into cells: count, then fill from the goal back.
    n_path = 1
    node = goal
    while parent[node] != -1:
        par = parent[node]
        n_path += max(abs(node // Wp - par // Wp), abs(node % Wp - par % Wp))
        node = par
    path = np.empty((n_path, 2), dtype=np.int64)
    j = n_path - 1
    node = goal
    path[j, 0] = node // Wp - 1
    path[j, 1] = node % Wp - 1
    while parent[node] != -1:
        par = parent[node]
        r1 = node // Wp - 1
        c1 = node % Wp - 1
        r0 = par // Wp - 1
        c0 = par % Wp - 1
        sr = int(r0 > r1) - int(r0 < r1)
        sc = int(c0 > c1) - int(c0 < c1)
        steps = max(abs(r1 - r0), abs(c1 - c0))
        for t in range(1, steps + 1):
            j -= 1
            path[j, 0] = r1 + t * sr
            path[j, 1] = c1 + t * sc
        node = par
    return path, g[goal], expanded, True, heap
