"""A* grid path planning (Celebi et al. 2021, Section 2, Eqs. 1-5) and :func:`plan`.

The paper plans on an occupancy grid (obstacle = 1, free = 0, Section 3.1) with
A*. This module holds the A* kernel ``_astar`` and the public :func:`plan`, which
validates and converts the inputs and dispatches to ``_astar`` or to the Jump
Point Search kernel of :mod:`parking.grid.jps`. What both kernels share lives in
:mod:`parking.grid.context`: the :class:`~parking.grid.context.Plan` record, the
heuristics of Eqs. 3-5 and the two readings of Eq. 4 (``heuristic_names``),
their admissibility, the move rule (4- or 8-connected, diagonal steps cost
sqrt(2) * D and may not cut a blocked corner), the heap keys and tie-breaking,
the search context (node arrays reused across queries) and the input checks.

A* in this kernel: the open list is a 4-ary min-heap with decrease-key,
ordered by the keys (f, float32 h, cell) of :mod:`parking.grid.context` (ties on
f go to the smaller h, i.e. the larger g); each open node has one entry, moved
up when its g drops. Neighbours are generated in the
fixed order N, S, W, E, NW, NE, SW, SE, and a node's parent is replaced only on a
strictly smaller g. With an admissible heuristic (each admissible one here is
also consistent) a closed node is never reopened and the returned cost is
optimal; with an inadmissible one nodes are still expanded at most once, so the
path is legal but possibly longer than optimal.

Implementation: the kernel ``_astar`` is a numba function compiled once and
cached on disk by ``cache=True`` (the first call in a fresh environment compiles
for several seconds, later processes load the cache). It works on the padded
grid of a :class:`~parking.grid.context.SearchContext` (search marks instead of
cleared arrays, see :mod:`parking.grid.context`); a one-entry "pending" slot
beside the heap saves a push + pop for successors that would be popped next
anyway, e.g. along corridors. The notes above the kernel say why it is shaped
as it is (measured with numba 0.68). :func:`plan` accepts the context in place of the
grid; given an array it uses a per-thread context kept while the array's cells
stay the same. Checked settings are remembered per argument set, so a trivial
query on a context costs a few microseconds in all.

Jump Point Search: ``plan(..., algorithm="jps")`` runs the kernel of
:mod:`parking.grid.jps` instead (Harabor & Grastien 2011, in the variant without
corner cutting), which needs ``connectivity=8`` and accepts every heuristic
name. It returns the same optimal cost as A* for the admissible heuristics
(``zero``, ``diagonal``, ``euclidean``, ``chebyshev`` with D <= sqrt(2)) and a
legal, possibly longer path for the others; among several optimal paths it may
return a different one than A*. Its ``expanded`` counts the jump points popped
and closed, not comparable with A*'s count (every JPS expansion also scans
cells it never queues), and ``keep_closed=True`` marks just those jump points.
The search context, heap layout and tie-breaking keys are shared with A*.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from parking.grid.context import (
    _HEURISTIC_CODE,
    _SQRT2,
    Plan,
    as_cell,
    _check_algorithm,
    _check_connectivity,
    _check_D,
    check_grid,
    _check_heuristic,
    SearchContext,
    _context_for,
    _h,
    heuristic_admissible,
)
from parking.grid.jps import _search as _jump_search

__all__ = ["plan"]


# --------------------------------------------------------------------------- kernel
#
# Padded layout, heap entries and keys: see the notes in parking.grid.context.
#
# The A* open list is a 4-ary min-heap with decrease-key (children of entry i:
# 4i + 1 .. 4i + 4; the pop picks the smallest child without a branch, see
# ``_first``): ``pos`` holds each
# open node's heap index (-1 while it waits in the pending slot), so a node
# whose g drops has its one entry moved up instead of a second entry pushed.
# Keys are unique (f, float32 h, cell) and both kinds of queue pop the open
# node of the smallest key, so the search expands the same nodes in the same
# order as the lazy-deletion heap this replaced (same paths, costs and
# expansions). On Moving AI maps the lazy heap popped 0.2-0.8 outdated entries
# per expansion, each a full sift-down through a heap of hundreds to thousands
# of entries; the sift-downs were the larger part of the kernel's time.
#
# The search loop ``_astar_run`` is a function of its own that never rebinds
# an array: numba (0.68) counts references to arrays that a loop may rebind
# (the heap when it grows), and those atomic increments and decrements took
# about a fifth of the time per expansion. When the heap may overflow in the
# next expansion, ``_astar_run`` returns and ``_astar`` grows the heap and
# resumes it. The heap is addressed as a flat int64 array (entry i in words
# 2i and 2i + 1), which spares a multiply per access.
#
# The heap code is written out inline here rather than in helpers like
# gridsearch._heap_push/_heap_pop (the JPS kernel's binary heap with outdated
# entries): those return the heap they may grow, so a loop calling them rebinds
# it, and calling them from the former A* loop measured 19-37% slower. Measured
# with numba 0.68.1 on the Moving AI maps, side by side with the kernel before:
# a 4-ary heap choosing its child with branches was 5-10% slower than the
# binary one; without branches it is faster than either; one interleaved
# record per cell for g, parent and pos instead of three arrays made no clear
# difference (within +-5%).


@njit(inline="always")
def _lt(a0, a1, b0, b1):
    """Whether the key (a0, a1) precedes (b0, b1)."""
    return a0 < b0 or (a0 == b0 and a1 < b1)


@njit(inline="always")
def _first(hp, a, b):
    """1 if heap entry a precedes entry b, else 0 (uint64, computed without branches)."""
    one = np.uint64(1)
    a0 = hp[a << one]
    b0 = hp[b << one]
    return np.uint64((a0 < b0) | ((a0 == b0) & (hp[(a << one) | one] < hp[(b << one) | one])))


@njit(cache=True)
def _astar(mark, g, parent, pos, heap, search, Wp, start_r, start_c, goal_r, goal_c, h_code, connectivity, D):
    """A* on the padded grid of a :class:`~parking.grid.context.SearchContext`.

    ``mark`` holds its type's largest value on blocked cells (``mark[0]``, a ring cell); a cell is open in this search
    when its mark equals ``search``, closed when it equals ``search + 1``,
    unseen when smaller. g (float64), parent (int32) and pos (int32, the heap
    index) are read only where the mark says open or closed. ``heap`` is the
    open list's (n, 2) int64 array (any contents). Inputs are assumed valid
    (checked by ``plan``). Returns (path (N, 2) int64, cost, expanded, found,
    heap), heap possibly grown.
    """
    D2 = math.sqrt(2.0) * D
    f_buf = np.empty(1, dtype=np.float64)
    f_bits = f_buf.view(np.int64)
    h_buf = np.empty(1, dtype=np.float32)
    h_bits = h_buf.view(np.int32)

    start = (start_r + 1) * Wp + start_c + 1
    goal = (goal_r + 1) * Wp + goal_c + 1
    g[start] = 0.0
    parent[start] = -1
    pos[start] = -1
    mark[start] = search
    h0 = _h(h_code, start_r, start_c, goal_r, goal_c, D, D2)
    f_buf[0] = h0
    h_buf[0] = h0
    # The start waits in the pending slot; the heap is empty.
    size, pending, p0, p1, expanded = np.uint64(0), True, f_bits[0], (np.int64(h_bits[0]) << 32) | start, 0
    while True:
        status, size, pending, p0, p1, expanded = _astar_run(
            mark, g, parent, pos, heap.reshape(-1), size, pending, p0, p1, expanded, search, Wp, goal,
            goal_r, goal_c, h_code, connectivity, D)
        if status != 2:
            break
        grown = np.empty((2 * heap.shape[0], 2), dtype=np.int64)
        grown[:size] = heap[:size]
        heap = grown

    if status == 0:
        return np.empty((0, 2), dtype=np.int64), np.inf, expanded, False, heap
    n_path = 1
    node = goal
    while parent[node] != -1:
        node = parent[node]
        n_path += 1
    path = np.empty((n_path, 2), dtype=np.int64)
    node = goal
    for j in range(n_path - 1, -1, -1):
        row_p = node // Wp
        path[j, 0] = row_p - 1
        path[j, 1] = node - row_p * Wp - 1
        node = parent[node]
    return path, g[goal], expanded, True, heap


@njit(cache=True)
def _astar_run(mark, g, parent, pos, hp, size, pending, p0, p1, expanded, search, Wp, goal, goal_r, goal_c, h_code,
               connectivity, D):
    """The search loop of :func:`_astar`, from the given open list until it ends or the heap is nearly full.

    ``hp`` is the heap as a flat array (entry i in words 2i, 2i + 1) holding
    ``size`` entries; (p0, p1) the key in the pending slot, if ``pending``.
    The pending slot holds at most one open node, outside the heap: a new node
    that would be popped next anyway waits there instead of a push and a pop
    (e.g. along corridors). Each pop takes the smaller of the pending key and
    the heap's top. Returns (status, size, pending, p0, p1, expanded) with
    status 0 (open list empty: no path), 1 (goal closed) or 2 (fewer than 8
    free heap slots before an expansion: grow the heap and call again).
    """
    D2 = math.sqrt(2.0) * D
    zero = np.uint64(0)
    one = np.uint64(1)
    two = np.uint64(2)
    three = np.uint64(3)
    low32 = np.int64(0xFFFFFFFF)
    blocked = mark[0]  # the padding ring's first cell is always blocked
    is_open = search
    is_closed = search + 1
    cap = np.uint64(hp.shape[0] >> 1)

    # Neighbour offsets: N, S, W, E, then NW, NE, SW, SE.
    n_moves = 4 if connectivity == 4 else 8
    move_dr = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
    move_dc = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)
    move_off = move_dr * Wp + move_dc
    move_cost = np.array([D, D, D, D, D2, D2, D2, D2], dtype=np.float64)

    # Scratch for reinterpreting f and h as integer bit patterns.
    f_buf = np.empty(1, dtype=np.float64)
    f_bits = f_buf.view(np.int64)
    h_buf = np.empty(1, dtype=np.float32)
    h_bits = h_buf.view(np.int32)

    while pending or size > zero:
        if size + np.uint64(8) > cap:
            return 2, size, pending, p0, p1, expanded
        if pending and (size == zero or _lt(p0, p1, hp[0], hp[1])):
            node = p1 & low32
            pending = False
        else:
            node = hp[1] & low32
            size -= one
            if size > zero:
                # Pop (Floyd): walk the hole down along the smallest children to
                # a leaf, then sift the former last entry up from there.
                l0 = hp[size << one]
                l1 = hp[(size << one) | one]
                i = zero
                while True:
                    child = (i << two) + one
                    if child >= size:
                        break
                    if child + three < size:
                        # The smallest of four children without a branch: which
                        # one it is is a coin toss the branch predictor loses.
                        m = child + _first(hp, child + one, child)
                        n = child + two + _first(hp, child + three, child + two)
                        child = m + (n - m) * _first(hp, n, m)
                    else:
                        j = child + one
                        while j < size:
                            child += (j - child) * _first(hp, j, child)
                            j += one
                    c0 = hp[child << one]
                    c1 = hp[(child << one) | one]
                    hp[i << one] = c0
                    hp[(i << one) | one] = c1
                    pos[c1 & low32] = i
                    i = child
                while i > zero:
                    up = (i - one) >> two
                    u0 = hp[up << one]
                    u1 = hp[(up << one) | one]
                    if _lt(u0, u1, l0, l1):
                        break
                    hp[i << one] = u0
                    hp[(i << one) | one] = u1
                    pos[u1 & low32] = i
                    i = up
                hp[i << one] = l0
                hp[(i << one) | one] = l1
                pos[l1 & low32] = i

        u_node = np.uint64(node)
        mark[u_node] = is_closed
        expanded += 1
        if node == goal:
            return 1, size, pending, p0, p1, expanded

        r = node // Wp - 1
        c = node - (r + 1) * Wp - 1
        g_node = g[u_node]
        for k in range(n_moves):
            nb = np.uint64(node + move_off[k])
            st = mark[nb]
            if st > is_open:  # closed or blocked
                continue
            if k >= 4:
                # No corner cutting: both orthogonal neighbours must be free.
                if mark[np.uint64(node + move_dc[k])] == blocked:
                    continue
                if mark[np.uint64(node + move_dr[k] * Wp)] == blocked:
                    continue
            g_new = g_node + move_cost[k]
            was_open = st == is_open
            if was_open and g_new >= g[nb]:
                continue
            g[nb] = g_new
            parent[nb] = node
            mark[nb] = is_open
            h_nb = _h(h_code, r + move_dr[k], c + move_dc[k], goal_r, goal_c, D, D2)
            f_buf[0] = g_new + h_nb
            h_buf[0] = h_nb
            k0 = f_bits[0]
            k1 = (np.int64(h_bits[0]) << 32) | np.int64(nb)
            if was_open:
                at = pos[nb]
                if at < 0:  # in the pending slot, whose key may only shrink
                    p0 = k0
                    p1 = k1
                    continue
                i = np.uint64(at)  # decrease-key: sift its entry up from where it is
            else:
                if pending:
                    if _lt(k0, k1, p0, p1):
                        # The new node goes first: it becomes pending, the old one is pushed.
                        pos[nb] = -1
                        k0, p0 = p0, k0
                        k1, p1 = p1, k1
                elif size == zero or not _lt(hp[0], hp[1], k0, k1):
                    pending = True
                    p0 = k0
                    p1 = k1
                    pos[nb] = -1
                    continue
                i = size  # push: sift a hole up from the end
                size += one
            # The same sift-up as the pop's, written out again: this loop must not call a function that
            # takes the heap array (numba reference-counts array arguments; see the module docstring).
            while i > zero:
                up = (i - one) >> two
                u0 = hp[up << one]
                u1 = hp[(up << one) | one]
                if _lt(u0, u1, k0, k1):
                    break
                hp[i << one] = u0
                hp[(i << one) | one] = u1
                pos[u1 & low32] = i
                i = up
            hp[i << one] = k0
            hp[(i << one) | one] = k1
            pos[k1 & low32] = i
    return 0, size, pending, p0, p1, expanded


# --------------------------------------------------------------------------- public


def plan(
    grid, start, goal, heuristic: str = "diagonal", connectivity: int = 8, D: float = 1.0,
    keep_closed: bool = False, algorithm: str = "astar",
) -> Plan:
    """Plan a shortest grid path from ``start`` to ``goal`` with A*.

    grid: 2-D array, nonzero = obstacle (bool, integer or float; NaN = obstacle),
        or a :class:`~parking.grid.context.SearchContext` built from one: then the
        query pays nothing per grid cell, only for what it expands.
    start, goal: (row, col) integer cells; must be inside the grid and free.
    heuristic: one of :data:`parking.grid.context.heuristic_names` (see that
        module's docstring for the formulas and their admissibility).
    connectivity: 4 or 8 (8 forbids corner cutting).
    D: cost of a straight step (> 0); a diagonal step costs sqrt(2) * D.
    keep_closed: also return the mask of expanded cells as ``Plan.closed``
        (with ``"jps"``: of the closed jump points).
    algorithm: ``"astar"``, ``"jps"`` (Jump Point Search) or ``"jps_plus"`` (JPS+,
        jumps precomputed per grid); the last two need ``connectivity=8`` and
        find the same optimal cost (see :mod:`parking.grid.jps`).

    An unreachable goal is not an error: the Plan has found=False, an empty
    (0, 2) path and cost inf. Invalid input raises ValueError.
    """
    settings = _settings(heuristic, connectivity, algorithm, D)
    heuristic, connectivity, algorithm, D_value, h_code, exit_early = settings
    if type(grid) is SearchContext:
        ctx = grid
    else:
        ctx = _context_for(check_grid(grid))
    H, W = ctx.shape
    start_rc = as_cell(start, "start", (H, W))
    goal_rc = as_cell(goal, "goal", (H, W))
    mark, Wp = ctx.mark, ctx.Wp
    blocked = mark[0]
    for name, (r, c) in (("start", start_rc), ("goal", goal_rc)):
        if mark[(r + 1) * Wp + c + 1] == blocked:
            raise ValueError(f"{name} ({r}, {c}) is on an obstacle")
    if D_value != 1.0 and not math.isfinite(D_value * _SQRT2 * (H * W + 1)):
        raise ValueError(
            f"D is too large for a {H} x {W} grid (path costs could overflow), got {D!r}"
        )
    with ctx.lock:
        search = ctx.next_search()
        if algorithm != "astar":  # "jps" or "jps_plus": parking.grid.jps, with its per-grid tables in the context
            path, cost, expanded, found = _jump_search(ctx, algorithm, search, start_rc, goal_rc, h_code, D_value,
                                                       exit_early)
        else:
            path, cost, expanded, found, ctx.heap = _astar(
                ctx.mark, ctx.g, ctx.parent, ctx.pos, ctx.heap, search, ctx.Wp,
                start_rc[0], start_rc[1], goal_rc[0], goal_rc[1], h_code, connectivity, D_value)
        closed = None
        if keep_closed:
            closed = ctx.closed_mask()
            closed.flags.writeable = False
    path.flags.writeable = False
    return Plan._fast(path, float(cost), int(expanded), bool(found), heuristic, connectivity, D_value, closed,
                      algorithm)


_SETTINGS: dict = {}


def _settings(heuristic, connectivity, algorithm, D):
    """Checked (heuristic, connectivity, algorithm, D, h_code, exit_early), remembered per argument set.

    The key holds the argument types as well, so that e.g. ``D=True`` or
    ``connectivity=8.5`` are still refused even though ``True == 1``.
    """
    key = (heuristic, connectivity, algorithm, D, type(heuristic), type(connectivity), type(algorithm), type(D))
    try:
        return _SETTINGS[key]
    except (KeyError, TypeError):  # TypeError: an unhashable argument, checked below
        pass
    heuristic = _check_heuristic(heuristic)
    connectivity = _check_connectivity(connectivity)
    algorithm = _check_algorithm(algorithm, connectivity)
    D_value = _check_D(D)
    h_code = _HEURISTIC_CODE[heuristic]
    # The early exit of the JPS kernel needs a consistent heuristic (zero gains nothing from it).
    exit_early = h_code != 0 and heuristic_admissible(heuristic, 8, D_value)
    settings = (heuristic, connectivity, algorithm, D_value, h_code, exit_early)
    if len(_SETTINGS) < 256:
        try:
            _SETTINGS[key] = settings
        except TypeError:
            pass
    return settings
