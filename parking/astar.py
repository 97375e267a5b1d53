"""A* grid path planning (Celebi et al. 2021, Section 2, Eqs. 1-5) and :func:`plan`.

The paper plans on an occupancy grid (obstacle = 1, free = 0, Section 3.1) with
A*. This module holds the A* kernel ``_astar`` and the public :func:`plan`, which
validates and converts the inputs and dispatches to ``_astar`` or to the Jump
Point Search kernel of :mod:`parking.jps`. What both kernels share lives in
:mod:`parking.gridsearch`: the :class:`~parking.gridsearch.Plan` record, the
heuristics of Eqs. 3-5 and the two readings of Eq. 4 (``heuristic_names``),
their admissibility, the move rule (4- or 8-connected, diagonal steps cost
sqrt(2) * D and may not cut a blocked corner), the heap keys and tie-breaking,
the search context (node arrays reused across queries) and the input checks.

A* in this kernel: the open list is the binary min-heap of
:mod:`parking.gridsearch`, ordered by (f, float32 h, cell), with lazy deletion
(outdated heap entries are skipped when popped). Neighbours are generated in the
fixed order N, S, W, E, NW, NE, SW, SE, and a node's parent is replaced only on a
strictly smaller g. With an admissible heuristic (each admissible one here is
also consistent) a closed node is never reopened and the returned cost is
optimal; with an inadmissible one nodes are still expanded at most once, so the
path is legal but possibly longer than optimal.

Implementation: the kernel ``_astar`` is a numba function compiled once and
cached on disk by ``cache=True`` (the first call in a fresh environment compiles
for several seconds, later processes load the cache). It works on the padded
grid of a :class:`~parking.gridsearch.SearchContext` (search marks instead of
cleared arrays, see :mod:`parking.gridsearch`); a one-entry "pending" slot in
front of the heap saves a push + pop for successors that would be popped next
anyway, e.g. along corridors. :func:`plan` accepts the context in place of the
grid; given an array it uses a per-thread context kept while the array's cells
stay the same. Checked settings are remembered per argument set, so a trivial
query on a context costs a few microseconds in all.

Jump Point Search: ``plan(..., algorithm="jps")`` runs the kernel of
:mod:`parking.jps` instead (Harabor & Grastien 2011, in the variant without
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

from .gridsearch import (
    _HEURISTIC_CODE,
    _SQRT2,
    Plan,
    _as_cell,
    _before,
    _check_algorithm,
    _check_connectivity,
    _check_D,
    _check_grid,
    _check_heuristic,
    SearchContext,
    _context_for,
    _h,
    heuristic_admissible,
)
from .jps import _search as _jump_search

__all__ = ["plan"]


# --------------------------------------------------------------------------- kernel
#
# Padded layout, heap entries and keys: see the notes in parking.gridsearch.
#
# The heap push and pop are written out inline here, the same code as
# gridsearch._heap_push/_heap_pop (which the JPS kernel calls): measured with
# numba 0.68.1 on the lot's 14 queries and 15 queries each of three Moving AI
# maps (same results), calling those helpers made the A* kernel 19-37% slower,
# and with njit(inline="always") copies of them still 2-7% slower. Re-measure
# before sharing them.


@njit(cache=True)
def _astar(mark, g, parent, heap, search, Wp, start_r, start_c, goal_r, goal_c, h_code, connectivity, D):
    """A* on the padded grid of a :class:`~parking.gridsearch.SearchContext`.

    ``mark`` holds its type's largest value on blocked cells (``mark[0]``, a ring cell); a cell is open in this search
    when its mark equals ``search``, closed when it equals ``search + 1``,
    unseen when smaller. g (float64) and parent (int32) are read only where the
    mark says open or closed. ``heap`` is the open list's array (any contents).
    Inputs are assumed valid (checked by ``plan``). Returns
    (path (N, 2) int64, cost, expanded, found, heap), heap possibly grown.
    """
    D2 = math.sqrt(2.0) * D
    zero = np.uint64(0)
    one = np.uint64(1)
    low32 = np.int64(0xFFFFFFFF)
    blocked = mark[0]  # the padding ring's first cell is always blocked
    is_open = search
    is_closed = search + 1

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

    cap = np.uint64(heap.shape[0])
    size = zero

    start = (start_r + 1) * Wp + start_c + 1
    goal = (goal_r + 1) * Wp + goal_c + 1
    g[start] = 0.0
    parent[start] = -1
    mark[start] = is_open
    h0 = _h(h_code, start_r, start_c, goal_r, goal_c, D, D2)
    f_buf[0] = h0
    h_buf[0] = h0

    # Pending slot: at most one entry that precedes every heap entry. A successor
    # that would be popped next anyway waits here instead of a push + pop. The
    # pop order is exactly that of a plain heap (keys are unique: a node is
    # re-pushed only with a strictly smaller f).
    pending = True
    p0 = f_bits[0]
    p1 = (np.int64(h_bits[0]) << 32) | start

    expanded = 0
    found = False
    while pending or size > zero:
        if pending:
            node = p1 & low32
            pending = False
        else:
            node = heap[0, 1] & low32
            size -= one
            if size > zero:
                # Pop (Floyd): walk the hole down along smaller children to a
                # leaf, then sift the former last entry up from there.
                l0 = heap[size, 0]
                l1 = heap[size, 1]
                i = zero
                while True:
                    child = i + i + one
                    if child >= size:
                        break
                    right = child + one
                    if right < size and _before(heap, right, heap[child, 0], heap[child, 1]):
                        child = right
                    heap[i, 0] = heap[child, 0]
                    heap[i, 1] = heap[child, 1]
                    i = child
                while i > zero:
                    up = (i - one) >> one
                    if _before(heap, up, l0, l1):
                        break
                    heap[i, 0] = heap[up, 0]
                    heap[i, 1] = heap[up, 1]
                    i = up
                heap[i, 0] = l0
                heap[i, 1] = l1

        u_node = np.uint64(node)
        if mark[u_node] == is_closed:  # outdated entry (lazy deletion)
            continue
        mark[u_node] = is_closed
        expanded += 1
        if node == goal:
            found = True
            break

        r = node // Wp - 1
        c = node - (r + 1) * Wp - 1
        g_node = g[u_node]
        # The shape of this loop was tuned by measurement: seemingly equivalent
        # rewrites (a `continue` instead of the to_heap flag, an int64 copy of nb)
        # ran 20-40% slower with numba 0.68. Re-measure after editing.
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
            if st == is_open and g_new >= g[nb]:
                continue
            g[nb] = g_new
            parent[nb] = node
            mark[nb] = is_open
            h_nb = _h(h_code, r + move_dr[k], c + move_dc[k], goal_r, goal_c, D, D2)
            f_nb = g_new + h_nb
            f_buf[0] = f_nb
            h_buf[0] = h_nb
            k0 = f_bits[0]
            k1 = (np.int64(h_bits[0]) << 32) | np.int64(nb)

            to_heap = True
            if pending:
                if k0 < p0 or (k0 == p0 and k1 < p1):
                    # The new entry goes first: it becomes pending, the old one is pushed.
                    k0, p0 = p0, k0
                    k1, p1 = p1, k1
            elif size == zero or not _before(heap, zero, k0, k1):
                pending = True
                p0 = k0
                p1 = k1
                to_heap = False
            if to_heap:
                if size == cap:
                    cap = cap + cap
                    grown = np.empty((cap, 2), dtype=np.int64)
                    grown[:size] = heap[:size]
                    heap = grown
                # Push: sift the hole up from the end.
                i = size
                size += one
                while i > zero:
                    up = (i - one) >> one
                    if _before(heap, up, k0, k1):
                        break
                    heap[i, 0] = heap[up, 0]
                    heap[i, 1] = heap[up, 1]
                    i = up
                heap[i, 0] = k0
                heap[i, 1] = k1

    if not found:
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


# --------------------------------------------------------------------------- public


def plan(
    grid, start, goal, heuristic: str = "diagonal", connectivity: int = 8, D: float = 1.0,
    keep_closed: bool = False, algorithm: str = "astar",
) -> Plan:
    """Plan a shortest grid path from ``start`` to ``goal`` with A*.

    grid: 2-D array, nonzero = obstacle (bool, integer or float; NaN = obstacle),
        or a :class:`~parking.gridsearch.SearchContext` built from one: then the
        query pays nothing per grid cell, only for what it expands.
    start, goal: (row, col) integer cells; must be inside the grid and free.
    heuristic: one of :data:`parking.gridsearch.heuristic_names` (see that
        module's docstring for the formulas and their admissibility).
    connectivity: 4 or 8 (8 forbids corner cutting).
    D: cost of a straight step (> 0); a diagonal step costs sqrt(2) * D.
    keep_closed: also return the mask of expanded cells as ``Plan.closed``
        (with ``"jps"``: of the closed jump points).
    algorithm: ``"astar"``, ``"jps"`` (Jump Point Search) or ``"jps_plus"`` (JPS+,
        jumps precomputed per grid); the last two need ``connectivity=8`` and
        find the same optimal cost (see :mod:`parking.jps`).

    An unreachable goal is not an error: the Plan has found=False, an empty
    (0, 2) path and cost inf. Invalid input raises ValueError.
    """
    settings = _settings(heuristic, connectivity, algorithm, D)
    heuristic, connectivity, algorithm, D_value, h_code, exit_early = settings
    if type(grid) is SearchContext:
        ctx = grid
    else:
        ctx = _context_for(_check_grid(grid))
    H, W = ctx.shape
    start_rc = _cell(start, "start", H, W)
    goal_rc = _cell(goal, "goal", H, W)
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
        if algorithm != "astar":  # "jps" or "jps_plus": parking.jps, with its per-grid tables in the context
            path, cost, expanded, found = _jump_search(ctx, algorithm, search, start_rc, goal_rc, h_code, D_value,
                                                       exit_early)
        else:
            path, cost, expanded, found, ctx.heap = _astar(
                ctx.mark, ctx.g, ctx.parent, ctx.heap, search, ctx.Wp,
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


def _cell(value, name, H, W):
    """(row, col) of a checked cell; plain tuples of two ints take a short path."""
    if type(value) is tuple and len(value) == 2:
        r, c = value
        if type(r) is int and type(c) is int and 0 <= r < H and 0 <= c < W:
            return value
    return _as_cell(value, name, (H, W))
