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
the move rule of :mod:`parking.grid.context` and the Moving AI / GPPC benchmarks:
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
(as warthog's jps2 and Harabor and Grastien's JPS+ do). Per grid, once, the
context keeps for every row (east and west) and column (south and north) of the
padded grid a line of 64-bit words with a "stop" bit per cell: blocked, or with
a forced neighbour for that direction of travel (a side cell free here but
blocked one step back). A jump then reads one word per 64 cells and ends at its
first stop bit, or at the goal; it finds nothing if that cell is blocked. The
result is that of the cell-by-cell rule above, cell for cell (tests/test_jps.py
checks it against a slow scan). Diagonal jumps step cell by cell and start the
two straight jumps from each cell.

JPS+ (``algorithm="jps_plus"``; Harabor and Grastien, ICAPS 2014, after S.
Rabin's JPS+): the same search with the jumps precomputed. Per grid, once, a
table holds for every cell and direction the distance to the first jump point
of the rules above (positive) or to the wall (zero or negative) regardless of
the goal. A query reads the table instead of scanning; the goal, which the
table cannot know, is handled as in Rabin's JPS+: a straight direction that
passes the goal before its jump point or wall stops at the goal, and a
diagonal direction whose quadrant holds the goal stops at the diagonal cell in
the goal's row or column, if that comes first. Every node it queues lies on a
legal segment of the stated cost, and every node online JPS would turn at is
among them, so the cost is the same optimum (tests/test_jps.py checks both
against Dijkstra).

Early exit. With a consistent heuristic, when the goal is generated with a g no
larger than the f of the node being expanded, the goal is the next node the
search would pop, with this parent; the kernel stops there instead of scanning
the node's remaining directions, which gives the same path, cost, ``expanded``
and closed marks as the full search.

Search. The open list, keys and tie-breaking are those of the A* kernel in
:mod:`parking.grid.astar`, both defined in :mod:`parking.grid.context` (16-byte entries
ordered by f, then float32 h, then flat cell index, pushed and popped by its
``_heap_push`` and ``_heap_pop``; one node state per cell, no reopening of
closed nodes; a parent is replaced only on a strictly smaller g), and the node
arrays are those of the same search context; JPS and JPS+ share this search
loop. There is no "pending" slot in front of the heap as in the A* kernel (not
tried; on the random maps the open list is most of an expansion). The direction of
travel into a node (the direction of the jump that last set its parent; the
start has none and scans all moves) is kept per cell with its parent, in an
array of the context written only where the parent is. As in the original JPS,
a cell has one search
state whichever direction it is reached from (the pruning at its expansion uses
the direction from its parent at that time); tests/test_jps.py checks the
resulting costs against a plain Dijkstra on random grids and against the Moving
AI optima. A heuristic consistent on unit steps is consistent on segments
(triangle inequality), so every admissible heuristic of :mod:`parking.grid.context`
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
import time
import types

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

from parking.grid.context import _before, _h, _heap_pop, _heap_push



def _inlined(kernel, **replace):
    """``kernel`` (a numba function of parking.grid.context) compiled anew to be inlined into the kernels here
    (numba-level inlining), with the numba functions it calls replaced by ``replace``.

    The heap of parking.grid.context is used this way, not called: a call that
    passes the heap array pays numba's reference counting on it, and its
    comparison ``_before`` runs O(log n) times per push and pop. Inlined, JPS
    measured 10-20% faster on the Moving AI maps (numba 0.68). The same holds
    for the jumps, which is why they are inlined too and all four stop lines
    are one array: the scans called with five arrays instead of two made JPS
    about 1.3 times slower.
    """
    fn = kernel.py_func
    code = types.FunctionType(fn.__code__, {**fn.__globals__, **replace}, fn.__name__, fn.__defaults__)
    return njit(inline="always")(code)


_before_inline = _inlined(_before)
_heap_pop_inline = _inlined(_heap_pop, _before=_before_inline)
_heap_push_inline = _inlined(_heap_push, _before=_before_inline)

__all__ = ["prepare"]  # the kernels are private; the public entry point is parking.plan

# Stand-ins for the table the JPS kernel does not read and the stop bits the JPS+ kernel does not read (numba
# compiles global arrays in as constants, so neither is allocated per query).
_NO_TABLE = np.zeros((1, 8), dtype=np.int32)
_NO_STOPS = np.zeros((4, 1, 1), dtype=np.uint64)

# Directions in the order of parking.grid.astar: N, S, W, E, NW, NE, SW, SE.
_DR = (-1, 1, 0, 0, -1, -1, 1, 1)
_DC = (0, 0, -1, 1, -1, 1, -1, 1)


# --------------------------------------------------------------------------- per-grid preprocessing


def _pack(lines: np.ndarray) -> np.ndarray:
    """Bool lines (n, L) as 64-bit words (n, L // 64 + 2): bit b of word w is cell 64 w + b.

    Bits past the end of a line, and one spare word at its end, are ones, so a
    scan for a set bit always stops inside the array.
    """
    n_lines, length = lines.shape
    words = (length + 63) // 64 + 1
    padded = np.ones((n_lines, words * 64), dtype=bool)
    padded[:, :length] = lines
    packed = np.packbits(padded, axis=1, bitorder="little")
    return np.ascontiguousarray(packed).view("<u8").astype(np.uint64)


def _line_stops(blocked: np.ndarray):
    """Stop bits of the lines of ``blocked`` (n, L), scanned towards larger and towards smaller positions.

    A position stops a scan along line i when it is blocked, or when one of the
    side lines i - 1, i + 1 is free there but blocked one step back (a forced
    neighbour); the side lines of the first and last line (the padding ring)
    are never scanned.
    """
    back_up = np.ones_like(blocked)
    back_up[:, 1:] = blocked[:, :-1]  # blocked one step back for a scan towards larger positions
    back_down = np.ones_like(blocked)
    back_down[:, :-1] = blocked[:, 1:]
    forced_up = back_up & ~blocked
    forced_down = back_down & ~blocked
    up = blocked.copy()
    down = blocked.copy()
    up[1:-1] |= forced_up[:-2] | forced_up[2:]
    down[1:-1] |= forced_down[:-2] | forced_down[2:]
    return _pack(up), _pack(down)


def _build_stops(occupancy: np.ndarray) -> np.ndarray:
    """The stop bits of the padded grid for the straight jumps of JPS, as one array (4, lines, words).

    ``stops[k]`` for the straight direction k of _DR/_DC: the columns scanned
    north (k = 0) and south (1), the rows scanned west (2) and east (3); line i
    of it is column or row i, bit b of its word w position 64 w + b.
    """
    blocked = np.pad(occupancy != 0, 1, constant_values=True)
    east, west = _line_stops(blocked)
    south, north = _line_stops(np.ascontiguousarray(blocked.T))
    parts = (north, south, west, east)
    stops = np.ones((4, max(p.shape[0] for p in parts), max(p.shape[1] for p in parts)), dtype=np.uint64)
    for k, part in enumerate(parts):
        stops[k, : part.shape[0], : part.shape[1]] = part
    return stops


@njit(cache=True)
def _build_jump_table(mark, Hp, Wp):
    """JPS+ jump distances: ``table[cell, k]`` for each padded cell and direction k of _DR/_DC.

    Positive d: the first jump point along direction k is d steps away (for a
    straight direction a cell with a forced neighbour, for a diagonal one a cell
    from which a straight direction along one of its components has a jump
    point). Zero or negative d: there is none, and -d steps are free before the
    wall (an illegal step). Blocked cells carry 0. Built by one sweep per
    direction, each cell from its successor's entry.
    """
    blocked = mark[0]
    n = Hp * Wp
    table = np.zeros((n, 8), dtype=np.int32)
    dr_k = (-1, 1, 0, 0, -1, -1, 1, 1)
    dc_k = (0, 0, -1, 1, -1, 1, -1, 1)
    # Straight directions first: the diagonal entries read them.
    for k in range(4):
        dr = dr_k[k]
        dc = dc_k[k]
        step = dr * Wp + dc
        side = 1 if dr != 0 else Wp  # the perpendicular offset
        for i in range(1, Hp - 1):
            r = Hp - 1 - i if dr > 0 else i
            for j in range(1, Wp - 1):
                c = Wp - 1 - j if dc > 0 else j
                x = r * Wp + c
                if mark[x] == blocked:
                    continue
                y = x + step
                if mark[y] == blocked:
                    d = 0
                elif ((mark[y + side] != blocked and mark[y - step + side] == blocked)
                      or (mark[y - side] != blocked and mark[y - step - side] == blocked)):
                    d = 1
                else:
                    d = table[y, k]
                    d = d + 1 if d > 0 else d - 1
                table[x, k] = d
    for k in range(4, 8):
        dr = dr_k[k]
        dc = dc_k[k]
        kv = 0 if dr < 0 else 1
        kh = 2 if dc < 0 else 3
        step = dr * Wp + dc
        for i in range(1, Hp - 1):
            r = Hp - 1 - i if dr > 0 else i
            for c in range(1, Wp - 1):
                x = r * Wp + c
                if mark[x] == blocked:
                    continue
                y = x + step
                if mark[x + dr * Wp] == blocked or mark[x + dc] == blocked or mark[y] == blocked:
                    d = 0
                elif table[y, kv] > 0 or table[y, kh] > 0:
                    d = 1
                else:
                    d = table[y, k]
                    d = d + 1 if d > 0 else d - 1
                table[x, k] = d
    return table


def prepare(context, algorithm: str) -> float:
    """Build what ``algorithm`` ("jps" or "jps_plus") needs for the grid of ``context``; seconds the build took.

    The result is kept in the :class:`~parking.grid.context.SearchContext`, so
    only the first call per context builds (later calls return the recorded
    time of that build). ``parking.plan`` calls it on first use; call it ahead
    to keep the build out of a timed query.
    """
    tables = context.jump_tables
    if algorithm not in tables:
        t0 = time.perf_counter()
        if algorithm == "jps":
            built = _build_stops(context.occupancy)
        elif algorithm == "jps_plus":
            H, W = context.shape
            built = _build_jump_table(context.mark, H + 2, context.Wp)
        else:
            raise ValueError(f"algorithm must be 'jps' or 'jps_plus' here, got {algorithm!r}")
        tables[algorithm] = (built, time.perf_counter() - t0)
    return tables[algorithm][1]


def _search(ctx, algorithm, search, start_rc, goal_rc, h_code, D, exit_early):
    """One query of ``algorithm`` ("jps" or "jps_plus") on context ``ctx`` (its lock held by the caller).

    Returns (path, cost, expanded, found) as the A* kernel does, and keeps the
    (possibly grown) heap in the context.
    """
    tables = ctx.jump_tables
    if algorithm not in tables:
        prepare(ctx, algorithm)
    built = tables[algorithm][0]
    travel = tables.get("travel")
    if travel is None:  # the direction each node was entered along, written with its parent
        travel = tables["travel"] = np.empty(ctx.n_cells, dtype=np.uint8)
    if algorithm == "jps":
        path, cost, expanded, found, ctx.heap = _jps(
            ctx.mark, built, travel, ctx.g, ctx.parent, ctx.heap, search, ctx.Wp,
            start_rc[0], start_rc[1], goal_rc[0], goal_rc[1], h_code, D, exit_early)
    else:
        path, cost, expanded, found, ctx.heap = _jps_plus(
            ctx.mark, built, travel, ctx.g, ctx.parent, ctx.heap, search, ctx.Wp,
            start_rc[0], start_rc[1], goal_rc[0], goal_rc[1], h_code, D, exit_early)
    return path, cost, expanded, found


# --------------------------------------------------------------------------- block-based jumps


# inline="always" (numba-level inlining) for the two word scans: left to LLVM, the
# diagonal jump, which calls them from four places, ran five times slower (numba
# 0.68, 8room_000). Re-measure after editing.
@njit(cache=True, inline="always")
def _jump_up(stop, line, pos, goal_line, goal_pos):
    """The first position y > pos of line ``line`` whose stop bit is set, or the goal's (the caller checks
    whether y is blocked: then the jump finds nothing)."""
    one = np.uint64(1)
    y = pos + 1
    w = y >> 6
    goal_w = -1
    goal_bit = np.uint64(0)
    if goal_line == line and goal_pos > pos:
        goal_w = goal_pos >> 6
        goal_bit = one << np.uint64(goal_pos & 63)
    first = ~((one << np.uint64(y & 63)) - one)  # positions below y do not count
    while True:
        m = stop[line, w]
        if w == goal_w:
            m |= goal_bit
        m &= first
        if m != 0:
            return (w << 6) + np.int64(trailing_zeros(m))
        first = ~np.uint64(0)
        w += 1


@njit(cache=True, inline="always")
def _jump_down(stop, line, pos, goal_line, goal_pos):
    """As :func:`_jump_up`, the last position y < pos."""
    one = np.uint64(1)
    y = pos - 1
    w = y >> 6
    goal_w = -1
    goal_bit = np.uint64(0)
    if goal_line == line and goal_pos < pos:
        goal_w = goal_pos >> 6
        goal_bit = one << np.uint64(goal_pos & 63)
    first = (np.uint64(2) << np.uint64(y & 63)) - one  # positions above y do not count (2 << 63 wraps to 0)
    while True:
        m = stop[line, w]
        if w == goal_w:
            m |= goal_bit
        m &= first
        if m != 0:
            return (w << 6) + 63 - np.int64(leading_zeros(m))
        first = ~np.uint64(0)
        w -= 1


@njit(cache=True, inline="always")
def _jump_straight(mark, stops, Wp, pr, pc, k, goal_pr, goal_pc):
    """Jump from padded cell (pr, pc) along straight direction k (N, S, W, E): the number of steps to the jump
    point, or -1 when there is none."""
    if k == 0:
        t = _jump_down(stops[0], pc, pr, goal_pc, goal_pr)
        return -1 if mark[t * Wp + pc] == mark[0] else pr - t
    if k == 1:
        t = _jump_up(stops[1], pc, pr, goal_pc, goal_pr)
        return -1 if mark[t * Wp + pc] == mark[0] else t - pr
    if k == 2:
        t = _jump_down(stops[2], pr, pc, goal_pr, goal_pc)
        return -1 if mark[pr * Wp + t] == mark[0] else pc - t
    t = _jump_up(stops[3], pr, pc, goal_pr, goal_pc)
    return -1 if mark[pr * Wp + t] == mark[0] else t - pc


@njit(cache=True)
def _scan_straight(mark, stops, Wp, pr, pc, k, goal_pr, goal_pc):
    """:func:`_jump_straight` as a function of its own (for the tests): the jump point's flat index or -1."""
    steps = _jump_straight(mark, stops, Wp, pr, pc, k, goal_pr, goal_pc)
    if steps < 0:
        return -1
    dr, dc = _direction(k)
    return (pr + steps * dr) * Wp + pc + steps * dc


@njit(cache=True, inline="always")
def _direction(k):
    """(dr, dc) of direction k of _DR/_DC."""
    if k < 4:
        return (-1 if k == 0 else (1 if k == 1 else 0)), (0 if k < 2 else (-1 if k == 2 else 1))
    return (-1 if k < 6 else 1), (-1 if (k & 1) == 0 else 1)


@njit(cache=True, inline="always")
def _scan_diagonal(mark, stops, Wp, pr, pc, dr, dc, goal_pr, goal_pc):
    """Jump from padded cell (pr, pc) diagonally along (dr, dc).

    Returns the number of diagonal steps to the first jump point (the goal or a
    cell from which a straight jump along (dr, 0) or along (0, dc) finds one),
    or -1 when the next diagonal step is illegal first (``mark[0]``, a ring
    cell, is the blocked mark).
    """
    blocked = mark[0]
    off_r = dr * Wp
    y = pr * Wp + pc
    n = 0
    while True:
        if mark[y + off_r] == blocked or mark[y + dc] == blocked:
            return -1
        y += off_r + dc
        pr += dr
        pc += dc
        n += 1
        if mark[y] == blocked:
            return -1
        if pr == goal_pr and pc == goal_pc:
            return n
        t = (_jump_up(stops[1], pc, pr, goal_pc, goal_pr) if dr > 0
             else _jump_down(stops[0], pc, pr, goal_pc, goal_pr))
        if mark[t * Wp + pc] != blocked:
            return n
        t = (_jump_up(stops[3], pr, pc, goal_pr, goal_pc) if dc > 0
             else _jump_down(stops[2], pr, pc, goal_pr, goal_pc))
        if mark[pr * Wp + t] != blocked:
            return n


# --------------------------------------------------------------------------- the search


@njit(cache=True, inline="always")
def _directions(mark, blocked, Wp, node, k_in):
    """The bit mask (over _DR/_DC) of the directions to scan from ``node``, entered along direction ``k_in``
    (255 for the start): the pruning rules of the module docstring."""
    if k_in == 255:
        return 0xFF  # start: every legal move
    dr, dc = _direction(k_in)
    if k_in >= 4:  # diagonal: its two components and itself; no forced neighbours
        return (1 << (0 if dr < 0 else 1)) | (1 << (2 if dc < 0 else 3)) | (1 << k_in)
    # Straight: the natural direction, plus for each side s with x + s free and
    # x - d + s blocked the side s and the diagonal d + s.
    back = -(dr * Wp + dc)
    mask = 1 << k_in
    if dr == 0:
        if mark[node - Wp] != blocked and mark[node + back - Wp] == blocked:
            mask |= (1 << 0) | (1 << _diagonal_index(-1, dc))
        if mark[node + Wp] != blocked and mark[node + back + Wp] == blocked:
            mask |= (1 << 1) | (1 << _diagonal_index(1, dc))
    else:
        if mark[node - 1] != blocked and mark[node + back - 1] == blocked:
            mask |= (1 << 2) | (1 << _diagonal_index(dr, -1))
        if mark[node + 1] != blocked and mark[node + back + 1] == blocked:
            mask |= (1 << 3) | (1 << _diagonal_index(dr, 1))
    return mask


@njit(cache=True, inline="always")
def _diagonal_index(dr, dc):
    """Index in _DR/_DC of the diagonal (dr, dc): NW 4, NE 5, SW 6, SE 7."""
    return 4 + (0 if dr < 0 else 2) + (0 if dc < 0 else 1)


@njit(cache=True)
def _trace(parent, goal, Wp):
    """The cells, start to goal, of the chain of straight or diagonal segments that ends at ``goal``."""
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
        for t in range(1, max(abs(r1 - r0), abs(c1 - c0)) + 1):
            j -= 1
            path[j, 0] = r1 + t * sr
            path[j, 1] = c1 + t * sc
        node = par
    return path


@njit(cache=True, inline="always")
def _jump_search(plus, mark, stops, table, travel, g, parent, heap, search, Wp, start_r, start_c,
                 goal_r, goal_c, h_code, D, exit_early):
    """The search loop of JPS (``plus`` False: jumps scan the stop bits) and JPS+ (``plus`` True: jumps read
    ``table``); arguments and result as :func:`_jps`."""
    D2 = math.sqrt(2.0) * D
    zero = np.uint64(0)
    one = np.uint64(1)
    low32 = np.int64(0xFFFFFFFF)
    blocked = mark[0]  # the padding ring's first cell is always blocked
    is_open = search
    is_closed = search + 1

    f_buf = np.empty(1, dtype=np.float64)
    f_bits = f_buf.view(np.int64)
    h_buf = np.empty(1, dtype=np.float32)
    h_bits = h_buf.view(np.int32)

    goal_pr = goal_r + 1
    goal_pc = goal_c + 1
    start = (start_r + 1) * Wp + start_c + 1
    goal = goal_pr * Wp + goal_pc
    g[start] = 0.0
    parent[start] = -1
    travel[start] = 255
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
        k0, k1 = _heap_pop_inline(heap, size)
        size -= one
        node = k1 & low32
        if mark[np.uint64(node)] == is_closed:  # outdated entry (lazy deletion)
            continue
        mark[np.uint64(node)] = is_closed
        expanded += 1
        if node == goal:
            found = True
            break

        pr = np.int64(np.uint32(node) // np.uint32(Wp))  # 32-bit division: flat indices are below 2**31
        pc = node - pr * Wp
        g_node = g[node]
        f_bits[0] = k0
        f_node = f_buf[0]
        mask = _directions(mark, blocked, Wp, node, travel[node])

        for k in range(8):
            if not (mask >> k) & 1:
                continue
            dr, dc = _direction(k)
            if plus:
                d = table[node, k]
                if k < 4:
                    if dr == 0:
                        aligned = goal_pr == pr and (goal_pc - pc) * dc > 0
                        diff = abs(goal_pc - pc)
                    else:
                        aligned = goal_pc == pc and (goal_pr - pr) * dr > 0
                        diff = abs(goal_pr - pr)
                else:
                    aligned = (goal_pr - pr) * dr > 0 and (goal_pc - pc) * dc > 0
                    diff = min(abs(goal_pr - pr), abs(goal_pc - pc))
                if aligned and diff <= abs(d):
                    steps = diff  # the goal, or the diagonal cell in its row or column
                elif d > 0:
                    steps = d
                else:
                    continue
            else:
                if k < 4:
                    steps = _jump_straight(mark, stops, Wp, pr, pc, k, goal_pr, goal_pc)
                else:
                    steps = _scan_diagonal(mark, stops, Wp, pr, pc, dr, dc, goal_pr, goal_pc)
                if steps < 0:
                    continue
            jp = node + steps * (dr * Wp + dc)
            st = mark[np.uint64(jp)]
            if st == is_closed:
                continue
            g_new = g_node + steps * (D if k < 4 else D2)
            if st == is_open and g_new >= g[jp]:
                continue
            g[jp] = g_new
            parent[jp] = node
            travel[jp] = k
            mark[np.uint64(jp)] = is_open
            if exit_early and jp == goal and g_new <= f_node:
                mark[np.uint64(jp)] = is_closed
                expanded += 1
                found = True
                break
            jr = pr - 1 + steps * dr
            jc = pc - 1 + steps * dc
            h_nb = _h(h_code, jr, jc, goal_r, goal_c, D, D2)
            f_buf[0] = g_new + h_nb
            h_buf[0] = h_nb
            heap = _heap_push_inline(heap, size, f_bits[0], (np.int64(h_bits[0]) << 32) | jp)
            size += one
        if found:
            break

    if not found:
        return np.empty((0, 2), dtype=np.int64), np.inf, expanded, False, heap
    return _trace(parent, goal, Wp), g[goal], expanded, True, heap


@njit(cache=True)
def _jps(mark, stops, travel, g, parent, heap, search, Wp, start_r, start_c, goal_r, goal_c, h_code,
         D, exit_early):
    """Jump Point Search on the padded grid of a :class:`~parking.grid.context.SearchContext`.

    8-connected, no corner cutting. ``mark``, g, parent, heap and the return
    value as in ``parking.grid.astar._astar``; ``stops`` holds the stop bits of
    :func:`_build_stops`. The path lists every cell start to goal
    inclusive and ``expanded`` counts closed jump points. On return the closed
    jump points carry the mark ``search + 1``.

    ``exit_early`` (for consistent heuristics): when the goal is generated with
    g no larger than the f of the node being expanded, it would be the next node
    popped (every other entry has f >= that f, and among equal f the goal's h = 0
    comes first) with this parent (no later successor can lower its g), so the
    search stops there without scanning the remaining directions. The result,
    including ``expanded`` and the closed marks, is that of the full search.
    """
    return _jump_search(False, mark, stops, _NO_TABLE, travel, g, parent,
                        heap, search, Wp, start_r, start_c, goal_r, goal_c, h_code, D, exit_early)


@njit(cache=True)
def _jps_plus(mark, table, travel, g, parent, heap, search, Wp, start_r, start_c, goal_r, goal_c, h_code, D,
              exit_early):
    """JPS+ on the padded grid of a search context: :func:`_jps` with the jumps read from ``table``
    (:func:`_build_jump_table`) instead of scanned."""
    return _jump_search(True, mark, _NO_STOPS, table, travel, g, parent, heap, search,
                        Wp, start_r, start_c, goal_r, goal_c, h_code, D, exit_early)
