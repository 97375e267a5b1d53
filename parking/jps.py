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

Search. The open list, keys and tie-breaking are those of the A* kernel in
:mod:`parking.astar`, both defined in :mod:`parking.gridsearch` (16-byte entries
ordered by f, then float32 h, then flat cell index, pushed and popped by its
``_heap_push`` and ``_heap_pop``; one node state per cell, no reopening of
closed nodes; a parent is replaced only on a strictly smaller g), and the work
arrays come from the same per-thread workspace. There is no "pending" slot in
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

from .gridsearch import _h, _heap_pop, _heap_push

__all__: list[str] = []  # private kernel; the public entry point is parking.plan

# Directions in the order of parking.astar: N, S, W, E, NW, NE, SW, SE.
_DR = (-1, 1, 0, 0, -1, -1, 1, 1)
_DC = (0, 0, -1, 1, -1, 1, -1, 1)


@njit(cache=True)
def _scan_straight(state, y, off, lat, goal):
    """Jump from flat index y along the straight offset ``off``.

    ``lat`` is the offset of a side neighbour (either sign). Returns the first
    jump point (the goal or a cell with a forced neighbour), or -1 at a blocked
    cell. state: 3 = blocked, anything else free.
    """
    # Blocked flags of the two side cells of the previous cell (first: of y).
    side_a = state[np.uint64(y + lat)] == 3
    side_b = state[np.uint64(y - lat)] == 3
    while True:
        y += off
        if state[np.uint64(y)] == 3:
            return -1
        if y == goal:
            return y
        now_a = state[np.uint64(y + lat)] == 3
        now_b = state[np.uint64(y - lat)] == 3
        # Forced neighbour: a side cell free here but blocked one step back.
        if (side_a and not now_a) or (side_b and not now_b):
            return y
        side_a = now_a
        side_b = now_b


@njit(cache=True)
def _scan_diagonal(state, y, off_r, off_c, goal):
    """Jump from flat index y diagonally (row offset ``off_r``, column ``off_c``).

    Returns the first jump point (the goal or a cell from which a straight scan
    along ``off_r`` or ``off_c`` finds one), or -1 when the next diagonal step is
    illegal.
    """
    while True:
        if state[np.uint64(y + off_r)] == 3 or state[np.uint64(y + off_c)] == 3:
            return -1
        y += off_r + off_c
        if state[np.uint64(y)] == 3:
            return -1
        if y == goal:
            return y
        if _scan_straight(state, y, off_r, off_c, goal) >= 0:
            return y
        if _scan_straight(state, y, off_c, off_r, goal) >= 0:
            return y


@njit(cache=True)
def _fill_state(grid, state):
    """state := 0 (unseen) on free cells, 3 on blocked ones and the padding ring.

    The same loop as at the top of ``parking.astar._astar``. It is a separate
    function here because inlined into ``_jps`` LLVM compiled it to a scalar
    loop with a branch per cell, about 0.3 ms instead of 0.02 ms on the 512 x 512
    lot (numba 0.68; re-measure after editing).
    """
    H, W = grid.shape
    Wp = W + 2
    n_pad = (H + 2) * Wp
    for q in range(Wp):
        state[q] = 3
        state[n_pad - Wp + q] = 3
    for r in range(H):
        base = (r + 1) * Wp
        state[base] = 3
        state[base + Wp - 1] = 3
        for c in range(W):
            state[base + 1 + c] = 3 if grid[r, c] != 0 else 0


@njit(cache=True)
def _jps(grid, start_r, start_c, goal_r, goal_c, h_code, D, g, parent, state):
    """Jump Point Search on a C-contiguous uint8 grid (nonzero = blocked).

    8-connected, no corner cutting. Work arrays and return value as in
    ``parking.astar._astar``: (path (N, 2) int64, cost, expanded, found), where
    the path lists every cell start to goal inclusive and ``expanded`` counts
    closed jump points. On return ``state`` holds 2 at the closed jump points.
    """
    H, W = grid.shape
    Wp = W + 2
    D2 = math.sqrt(2.0) * D
    zero = np.uint64(0)
    one = np.uint64(1)
    low32 = np.int64(0xFFFFFFFF)

    dir_dr = np.array(_DR, dtype=np.int64)
    dir_dc = np.array(_DC, dtype=np.int64)
    # dir_index[dr + 1, dc + 1] = index k of direction (dr, dc) in _DR/_DC.
    dir_index = np.array([[4, 0, 5], [2, -1, 3], [6, 1, 7]], dtype=np.int64)

    _fill_state(grid, state)

    f_buf = np.empty(1, dtype=np.float64)
    f_bits = f_buf.view(np.int64)
    h_buf = np.empty(1, dtype=np.float32)
    h_bits = h_buf.view(np.int32)

    heap = np.empty((1024, 2), dtype=np.int64)
    size = zero

    start = (start_r + 1) * Wp + start_c + 1
    goal = (goal_r + 1) * Wp + goal_c + 1
    g[start] = 0.0
    parent[start] = -1
    state[start] = 1
    h0 = _h(h_code, start_r, start_c, goal_r, goal_c, D, D2)
    f_buf[0] = h0
    h_buf[0] = h0
    heap[0, 0] = f_bits[0]
    heap[0, 1] = (np.int64(h_bits[0]) << 32) | start
    size = one

    expanded = 0
    found = False
    while size > zero:
        _, k1 = _heap_pop(heap, size)
        size -= one
        node = k1 & low32
        if state[np.uint64(node)] == 2:  # outdated entry (lazy deletion)
            continue
        state[np.uint64(node)] = 2
        expanded += 1
        if node == goal:
            found = True
            break

        r = node // Wp - 1
        c = node - (r + 1) * Wp - 1
        g_node = g[node]

        # Directions to scan, as a bit mask over the 8 directions.
        par = parent[node]
        if par == -1:
            mask = 0xFF  # start: every legal move
        else:
            pr = par // Wp - 1
            pc = par - (pr + 1) * Wp - 1
            dr = (r > pr) - (r < pr)
            dc = (c > pc) - (c < pc)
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
                    if state[np.uint64(node + s_off)] != 3 and (
                        state[np.uint64(node + back + s_off)] == 3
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
                off = kr * Wp + kc
                lat = Wp if kr == 0 else 1
                jp = _scan_straight(state, node, off, lat, goal)
            else:
                jp = _scan_diagonal(state, node, kr * Wp, kc, goal)
            if jp < 0:
                continue
            st = state[np.uint64(jp)]
            if st == 2:
                continue
            jr = jp // Wp - 1
            jc = jp - (jr + 1) * Wp - 1
            steps = max(abs(jr - r), abs(jc - c))
            g_new = g_node + steps * (D if k < 4 else D2)
            if st == 1 and g_new >= g[jp]:
                continue
            g[jp] = g_new
            parent[jp] = node
            state[np.uint64(jp)] = 1
            h_nb = _h(h_code, jr, jc, goal_r, goal_c, D, D2)
            f_buf[0] = g_new + h_nb
            h_buf[0] = h_nb
            heap = _heap_push(heap, size, f_bits[0], (np.int64(h_bits[0]) << 32) | jp)
            size += one

    if not found:
        return np.empty((0, 2), dtype=np.int64), np.inf, expanded, False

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
        sr = (r0 > r1) - (r0 < r1)
        sc = (c0 > c1) - (c0 < c1)
        steps = max(abs(r1 - r0), abs(c1 - c0))
        for t in range(1, steps + 1):
            j -= 1
            path[j, 0] = r1 + t * sr
            path[j, 1] = c1 + t * sc
        node = par
    return path, g[goal], expanded, True
