"""What the grid planners share (Celebi et al. 2021, Section 2, Eqs. 1-5).

The paper plans on an occupancy grid (obstacle = 1, free = 0, Section 3.1) with A*
and one of three heuristics built from d_x = |node_x - goal_x| (Eq. 1) and
d_y = |node_y - goal_y| (Eq. 2). Two search kernels implement it: A* in
:mod:`parking.grid.astar` (which also holds the public :func:`parking.plan`) and Jump
Point Search in :mod:`parking.grid.jps`. This module holds what both use, and imports
no other module of the package: the :class:`Plan` record, the heuristics, the
move costs, the heap layout and tie-breaking keys, the reusable search context and
the input checks.

Heuristics (:data:`heuristic_names`, the kernel ``_h`` and the vectorised
:func:`heuristic_distance`):

* ``"manhattan"``  D * (d_x + d_y)                                  (Eq. 3)
* ``"diagonal"``   D * (d_x + d_y) + (D2 - 2 D) * min(d_x, d_y),
                   D2 = sqrt(2) * D: the octile distance. This is our reading of
                   Eq. 4; the paper prints ``D^2`` where the usual formula [15] has
                   the diagonal step cost D2.
* ``"euclidean"``  D * sqrt(d_x^2 + d_y^2)                           (Eq. 5)
* ``"chebyshev"``  Eq. 4 exactly as printed, D * (d_x + d_y) + (D**2 - 2 D) *
                   min(d_x, d_y); for D = 1 this is max(d_x, d_y).
* ``"zero"``       h = 0, i.e. Dijkstra's algorithm.

Moves: ``connectivity=4`` steps N/S/W/E at cost D each; ``connectivity=8`` adds
diagonal steps at cost sqrt(2) * D, allowed only when both orthogonally adjacent
cells are free (no corner cutting, the rule of the Moving AI / GPPC benchmarks).
:func:`path_length` measures a path in cells with the same costs for D = 1.

Admissibility (see :func:`heuristic_admissible`): ``zero``, ``diagonal`` and
``euclidean`` are admissible and consistent on both connectivities; ``manhattan``
is exact on an empty 4-connected grid but over-estimates diagonal moves, so on 8
it is inadmissible and the returned cost may exceed the optimum; ``chebyshev``
equals D*max + (D**2 - D)*min, which is admissible and consistent on 8 iff
D <= sqrt(2) and on 4 iff D <= 2. Every admissible pair here is also consistent,
so a closed node is never reopened and the returned cost is optimal. With an
inadmissible pair closed nodes are still not reopened (each node is expanded at
most once), so the path is legal but possibly longer than optimal.

Tie-breaking (deterministic): the open list of both kernels is a min-heap
(A*: 4-ary with decrease-key, see :mod:`parking.grid.astar`; JPS: the binary heap
with outdated entries of ``_heap_push``/``_heap_pop`` below) ordered by the key
(f, h, cell): lowest f = g + h first; among equal f the smaller
h (equivalently the larger g, i.e. the node closer to the goal) first, which keeps
the search from fanning out over the many equal-f nodes of open grids; among
equal f and h the smaller flat cell index, i.e. the smaller (row, col) in
lexicographic order. The h tie-break compares h rounded to float32 (f is compared
exactly); this packs a heap entry into 16 bytes, see the layout notes below. (We
use the cell index rather than an insertion counter as the last key for the same
reason; both are deterministic.)

Search context (:class:`SearchContext`): the kernels keep g (float64), the
parent flat index (int32), for A* the heap index (int32, see below) and a
one-byte search mark (uint8) per cell of the
grid padded with a ring of blocked cells. Blocked cells carry the largest mark
(255) for good; a free cell is open in the current search when its mark equals
the search number, closed when it equals the number + 1, unseen when smaller,
and the number grows by 2 per query, so no array is filled per query and g and
parent are read only where the mark says so (the search stamps of warthog).
After 125 queries the numbers run out and the marks of the free cells are
cleared once (one pass over the grid, a fraction of a microsecond per query on
average). One byte a cell, not four, because the marks are the array every
step of both searches reads: four times denser, they stay in cache (a 32-bit
mark measured up to 1.5 times slower for jump point search on the maze map). The heap array
is kept too, and for jump point search the blocked cells packed as 64-bit words
per row and per column. A query on a context therefore costs what it expands
and scans; the set-up, O(H * W), is paid once per grid.

Where the context lives, and why: ``parking.plan(context, ...)`` takes one
explicitly (the public face is unchanged, the grid argument may be a context);
:func:`parking.plan_route` keeps one with each :class:`~parking.GridMap`, whose
occupancy is its own read-only copy, so that cache can never be stale. A plain
array cannot be cached safely by identity (its owner may write into it), and a
hash of its content costs O(H * W), the very cost the context removes; so
``parking.plan(array, ...)`` keeps one context per thread and reuses it while
the array holds the same cells (compared 8 bytes at a time, about as fast as
the input check that converts the array anyway), rebuilding it when they
differ. Contexts of up to ``_WORKSPACE_MAX_CELLS`` padded cells are kept per
thread; larger grids get a fresh context per call. Grids must satisfy
(H + 2) * (W + 2) < 2**31 (:func:`check_grid`).

The numba functions here are compiled into the kernels that call them, which
are cached on disk by ``cache=True``. Numba (0.68) checks a cached kernel only
against its own source file: after editing a numba function of this module,
delete ``parking/__pycache__/*.nbi`` (or touch ``astar.py`` and ``jps.py``), or
the kernels keep running the old compiled copy.
"""

from __future__ import annotations

import math
import numbers
import operator
import threading
from dataclasses import dataclass

import numpy as np
from numba import njit

from parking.config import ALGORITHMS, HEURISTICS

__all__ = [
    "Plan",
    "SearchContext",
    "path_length",
    "heuristic_names",
    "heuristic_distance",
    "heuristic_admissible",
    "as_cell",
    "check_grid",
]

#: Heuristic names accepted by :func:`parking.plan`, in kernel-code order.
heuristic_names = HEURISTICS  # written once, in parking.config
_HEURISTIC_CODE = {name: code for code, name in enumerate(heuristic_names)}
_CONNECTIVITIES = (4, 8)
_ALGORITHMS = ALGORITHMS
_SQRT2 = math.sqrt(2.0)
_MAX_CELLS = 2**31 - 1  # padded flat indices must fit int32 parents and 32 key bits
_WORKSPACE_MAX_CELLS = 2**22  # keep a per-thread context for grids up to 4.2 M cells (~72 MB)
_MARK_DTYPE = np.uint8  # search marks, one byte a cell; blocked cells carry the dtype's largest value
_BLOCKED = int(np.iinfo(_MARK_DTYPE).max)  # the mark of a blocked cell (and of the padding ring), never reset
_LAST_SEARCH = _BLOCKED - 3  # marks are cleared and numbering restarts before the counter gets here
_workspace = threading.local()


class SearchContext:
    """Reusable search state for one grid: a query then costs what it expands.

    Built once per grid (O(H * W)); every query on it (``parking.plan(context,
    start, goal, ...)``) then touches only the cells it expands or scans:

    * ``mark`` (uint8, padded grid): blocked cells and the padding ring carry
      255 for good; a free cell is open in the current search when its mark
      equals the search number ``search``, closed when it equals ``search + 1``,
      and unseen when it is smaller. Each query adds 2 to the number instead of
      clearing the array (warthog's search stamps); every 125 queries the marks
      of the free cells are cleared once and the numbering restarts.
    * ``g`` (float64) and ``parent`` (int32): read only where the mark says open
      or closed, so never cleared.
    * ``pos`` (int32): for A*, an open node's index in the heap (-1 while it
      waits in the kernel's pending slot), for decrease-key; read only where
      the mark says open.
    * ``heap``: the open list's (n, 2) int64 array, kept (and grown) across
      queries.
    * ``jump_tables``: what jump point search and JPS+ need of the grid (their
      stop bits and jump distances, :func:`parking.grid.jps.prepare`), built on
      first use and kept with the context, which never changes its grid.

    The grid is copied on construction: later changes to the caller's array do
    not reach the context (make a new one). A context is not for concurrent use;
    ``plan`` holds its lock during a query. ``parking.plan`` called with a plain
    array uses a per-thread context that it keeps as long as the grid's content
    stays the same (compared cell by cell, which is O(H * W) but reads memory
    only once and writes none).
    """

    def __init__(self, grid):
        occ = check_grid(grid)
        if occ is grid or (isinstance(grid, np.ndarray) and np.shares_memory(occ, grid)):
            occ = occ.copy()
        self._reset(occ, None)

    @classmethod
    def _reusing(cls, occ, old):
        """A context for ``occ`` (already checked, owned), reusing ``old``'s buffers where they fit."""
        self = cls.__new__(cls)
        self._reset(occ, old)
        return self

    def _reset(self, occ, old):
        occ.flags.writeable = False
        self.occupancy = occ
        H, W = occ.shape
        self.shape = (H, W)
        self.Wp = W + 2
        n = (H + 2) * (W + 2)
        self.n_cells = n
        if old is not None and old._capacity >= n:
            mark, g, parent, pos, heap = old._mark_buf, old._g_buf, old._parent_buf, old._pos_buf, old.heap
        else:
            mark = np.empty(n, dtype=_MARK_DTYPE)
            g = np.empty(n, dtype=np.float64)
            parent = np.empty(n, dtype=np.int32)
            pos = np.empty(n, dtype=np.int32)
            heap = np.empty((4096, 2), dtype=np.int64)
        self._mark_buf, self._g_buf, self._parent_buf, self._pos_buf = mark, g, parent, pos
        self._capacity = mark.size
        self.mark, self.g, self.parent, self.pos = mark[:n], g[:n], parent[:n], pos[:n]
        self.heap = heap
        _fill_marks(occ, self.mark, _MARK_DTYPE(_BLOCKED))
        self.search = 0
        self.jump_tables = {}
        self.lock = threading.Lock()

    def __reduce__(self):  # pickled as its grid; the receiver builds its own buffers and lock
        return (SearchContext, (self.occupancy,))

    def next_search(self) -> int:
        """The number of a new search (even); clears the marks when the counter runs out."""
        if self.search + 2 >= _LAST_SEARCH:
            _clear_marks(self.mark)
            self.search = 0
        self.search += 2
        return self.search

    def closed_mask(self) -> np.ndarray:
        """The (H, W) bool mask of the cells closed by the last search."""
        H, W = self.shape
        padded = self.mark.reshape(H + 2, W + 2)
        return padded[1:-1, 1:-1] == self.search + 1

    def __repr__(self) -> str:
        return f"SearchContext(shape={self.shape}, searches={self.search // 2})"


def _context_for(occ) -> SearchContext:
    """The per-thread context for a checked grid ``occ``: kept while the grid's content is the same."""
    if occ.size + 2 * (occ.shape[0] + occ.shape[1]) + 4 > _WORKSPACE_MAX_CELLS:
        return SearchContext._reusing(occ, None)
    ctx = getattr(_workspace, "context", None)
    if ctx is not None and ctx.shape == occ.shape and _same_grid(ctx.occupancy, occ):
        return ctx
    ctx = SearchContext._reusing(occ, ctx)  # occ is check_grid's fresh array: the context may keep it
    _workspace.context = ctx
    return ctx


@njit(cache=True)
def _fill_marks(grid, mark, blocked):
    """mark := 0 on free cells, ``blocked`` on blocked ones and on the padding ring."""
    H, W = grid.shape
    Wp = W + 2
    n_pad = (H + 2) * Wp
    for q in range(Wp):
        mark[q] = blocked
        mark[n_pad - Wp + q] = blocked
    for r in range(H):
        base = (r + 1) * Wp
        mark[base] = blocked
        mark[base + Wp - 1] = blocked
        for c in range(W):
            mark[base + 1 + c] = blocked if grid[r, c] != 0 else 0


@njit(cache=True)
def _clear_marks(mark):
    blocked = mark[0]  # the padding ring's first cell is always blocked
    for i in range(mark.size):
        if mark[i] != blocked:
            mark[i] = 0


@njit(cache=True)
def _same_grid(a, b):
    """Whether two C-contiguous uint8 grids of one shape hold the same cells (8 bytes at a time)."""
    fa = a.ravel()
    fb = b.ravel()
    n = fa.size
    n8 = n // 8
    wa = fa[: n8 * 8].view(np.uint64)
    wb = fb[: n8 * 8].view(np.uint64)
    block = 512
    for start in range(0, n8, block):
        diff = np.uint64(0)
        for i in range(start, min(start + block, n8)):
            diff |= wa[i] ^ wb[i]
        if diff != 0:
            return False
    for i in range(n8 * 8, n):
        if fa[i] != fb[i]:
            return False
    return True


@dataclass(frozen=True, eq=False)
class Plan:
    """Result of one grid search query (:func:`parking.plan`, A* or JPS).

    path: (N, 2) int64 array of (row, col) cells from start to goal inclusive
        (read-only; shape (0, 2) when no path exists).
    cost: sum of step costs, D per straight and sqrt(2) * D per diagonal step
        (0 when start == goal, inf when not found).
    expanded: number of nodes popped from the open list and closed.
    found: whether the goal was reached.
    heuristic, connectivity, D: the query's settings, kept for records.
    closed: with ``plan(..., keep_closed=True)``, the (H, W) bool mask of the
        expanded cells (for heat maps of the search); otherwise None.
    algorithm: ``"astar"`` or ``"jps"``; with ``"jps"``, ``expanded`` and
        ``closed`` count and mark jump points only (see :mod:`parking.grid.jps`).
    """

    path: np.ndarray
    cost: float
    expanded: int
    found: bool
    heuristic: str
    connectivity: int
    D: float
    closed: np.ndarray | None = None
    algorithm: str = "astar"

    @classmethod
    def _fast(cls, path, cost, expanded, found, heuristic, connectivity, D, closed, algorithm):
        """A Plan without the frozen dataclass's per-field ``__setattr__`` (a third of a trivial query)."""
        plan = object.__new__(cls)
        plan.__dict__.update(path=path, cost=cost, expanded=expanded, found=found, heuristic=heuristic,
                             connectivity=connectivity, D=D, closed=closed, algorithm=algorithm)
        return plan

    def __repr__(self) -> str:  # arrays make the default repr unwieldy
        return (
            f"Plan(found={self.found}, cost={self.cost!r}, n_cells={len(self.path)}, "
            f"expanded={self.expanded}, heuristic={self.heuristic!r}, "
            f"connectivity={self.connectivity}, D={self.D!r}, algorithm={self.algorithm!r})"
        )


# --------------------------------------------------------------------------- kernels
#
# Layout: the kernels work on a copy of the grid padded with a ring of blocked
# cells, so neighbours never need bounds checks. Cell (r, c) has the flat index
# (r + 1) * (W + 2) + (c + 1); this index is row-major, so comparing indices
# compares (row, col) lexicographically.
#
# Heap entries are two int64 words, compared lexicographically:
#   key0 = bit pattern of f (float64; for f >= 0 the bits order like the values),
#   key1 = (bit pattern of float32(h)) << 32 | flat index.
# Sixteen bytes per entry with integer compares made the heap about 30% faster
# than a four-field float entry. The h tie-break is therefore at float32 precision
# (f itself is exact float64; the tie-break order does not affect optimality).
# Heap indices are uint64 because numba skips negative-index wraparound checks
# for unsigned indices (about 10% faster).


@njit(cache=True)
def _h(code, r, c, goal_r, goal_c, D, D2):
    """Heuristic value of cell (r, c); code indexes ``heuristic_names``."""
    dy = float(abs(r - goal_r))
    dx = float(abs(c - goal_c))
    if code == 0:
        return 0.0
    if code == 1:
        h = D * (dx + dy)
    elif code == 2:
        h = D * (dx + dy) + (D2 - 2.0 * D) * min(dx, dy)
    elif code == 3:
        h = D * math.sqrt(dx * dx + dy * dy)
    else:
        h = D * (dx + dy) + (D * D - 2.0 * D) * min(dx, dy)
    # Keep h >= 0 against rounding (chebyshev with tiny D), so the key bits order.
    return max(h, 0.0)


@njit(cache=True)
def _before(heap, i, key0, key1):
    """Whether heap entry i precedes the key (key0, key1)."""
    a = heap[i, 0]
    if a != key0:
        return a < key0
    return heap[i, 1] < key1


@njit(cache=True)
def _heap_push(heap, size, k0, k1):
    """Push (k0, k1) onto the binary heap of ``size`` entries (used by JPS).

    Returns the heap: the same array, or a copy of twice the capacity when it
    was full. The caller increments ``size``.
    """
    if size == np.uint64(heap.shape[0]):
        grown = np.empty((heap.shape[0] * 2, 2), dtype=np.int64)
        grown[:size] = heap[:size]
        heap = grown
    zero = np.uint64(0)
    one = np.uint64(1)
    i = size
    while i > zero:
        up = (i - one) >> one
        if _before(heap, up, k0, k1):
            break
        heap[i, 0] = heap[up, 0]
        heap[i, 1] = heap[up, 1]
        i = up
    heap[i, 0] = k0
    heap[i, 1] = k1
    return heap


@njit(cache=True)
def _heap_pop(heap, size):
    """Remove and return the top (k0, k1) of a heap of ``size`` >= 1 entries.

    Floyd's variant of the binary heap. The caller decrements ``size``. (The A*
    kernel has a heap of its own, 4-ary with decrease-key, written inline: see
    the notes in parking.grid.astar.)
    """
    zero = np.uint64(0)
    one = np.uint64(1)
    t0 = heap[0, 0]
    t1 = heap[0, 1]
    size -= one
    if size > zero:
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
    return t0, t1


# --------------------------------------------------------------------------- checks


def as_cell(value, name: str, shape: tuple[int, int]) -> tuple[int, int]:
    """A checked (row, col) cell of a grid of ``shape``: two integers (floats and bools rejected) inside it.

    The grid searches' and the smoother's one cell check; a plain tuple of two
    in-range ints takes a short path (a query's cost, not a check's, on small maps).
    """
    if type(value) is tuple and len(value) == 2:
        r, c = value
        if type(r) is int and type(c) is int and 0 <= r < shape[0] and 0 <= c < shape[1]:
            return value
    try:
        items = tuple(value)
    except TypeError:
        raise ValueError(f"{name} must be a (row, col) pair of integers, got {value!r}") from None
    if len(items) != 2:
        raise ValueError(f"{name} must be a (row, col) pair of integers, got {value!r}")
    cell = []
    for v in items:
        if isinstance(v, (bool, np.bool_)):
            raise ValueError(f"{name} must be a (row, col) pair of integers, got {value!r}")
        try:
            cell.append(operator.index(v))
        except TypeError:
            raise ValueError(
                f"{name} must be a (row, col) pair of integers, got {value!r}"
            ) from None
    r, c = cell
    H, W = shape
    if not (0 <= r < H and 0 <= c < W):
        raise ValueError(f"{name} ({r}, {c}) is outside the {H} x {W} grid")
    return r, c


def check_grid(grid) -> np.ndarray:
    """Validated uint8 C-contiguous occupancy array (1 = blocked): the grid searches' and the smoother's one grid check."""
    arr = np.asarray(grid)
    if arr.ndim != 2:
        raise ValueError(f"grid must be a 2-D array, got {arr.ndim}-D with shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"grid must not be empty, got shape {arr.shape}")
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"grid must have a bool, integer or float dtype, got {arr.dtype}")
    if (arr.shape[0] + 2) * (arr.shape[1] + 2) > _MAX_CELLS:
        raise ValueError(
            f"grid is too large: (H + 2) * (W + 2) must not exceed {_MAX_CELLS}, "
            f"got shape {arr.shape}"
        )
    # NaN != 0 is True, so a NaN cell counts as an obstacle.
    return np.ascontiguousarray(arr != 0).view(np.uint8)


def _check_D(D) -> float:
    if isinstance(D, (bool, np.bool_)) or not isinstance(D, numbers.Real):
        raise ValueError(f"D must be a finite number > 0, got {D!r}")
    try:
        D_value = float(D)
    except OverflowError:
        raise ValueError(f"D must be a finite number > 0, got an integer of {len(str(D))} digits") from None
    if not math.isfinite(D_value) or D_value <= 0.0:
        raise ValueError(f"D must be a finite number > 0, got {D!r}")
    return D_value


def _check_heuristic(heuristic) -> str:
    if not isinstance(heuristic, str) or heuristic not in _HEURISTIC_CODE:
        raise ValueError(f"heuristic must be one of {heuristic_names}, got {heuristic!r}")
    return heuristic


def _check_connectivity(connectivity) -> int:
    if (isinstance(connectivity, (bool, np.bool_)) or not isinstance(connectivity, numbers.Real)
            or connectivity not in _CONNECTIVITIES):
        raise ValueError(f"connectivity must be one of {_CONNECTIVITIES}, got {connectivity!r}")
    return int(connectivity)


def _check_algorithm(algorithm, connectivity: int) -> str:
    if not isinstance(algorithm, str) or algorithm not in _ALGORITHMS:
        raise ValueError(f"algorithm must be one of {_ALGORITHMS}, got {algorithm!r}")
    if algorithm != "astar" and connectivity != 8:
        raise ValueError(
            f"algorithm {algorithm!r} needs connectivity=8, got connectivity={connectivity!r}"
        )
    return algorithm


# --------------------------------------------------------------------------- public


def path_length(path) -> float:
    """Length of a cell path in cells: 1 per straight step, sqrt(2) per diagonal.

    Works for any (N, 2) sequence of points (Euclidean length of the polyline),
    so it also measures smoothed, non-integer paths. Empty or single-point paths
    have length 0.
    """
    pts = np.asarray(path, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"path must have shape (N, 2), got {pts.shape}")
    if len(pts) < 2:
        return 0.0
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())


def heuristic_distance(heuristic: str, d_row, d_col, D: float = 1.0):
    """Heuristic value for offsets (d_row, d_col) to the goal (numpy, vectorised).

    Same formulas as the kernel (Eqs. 3-5 and the two readings of Eq. 4); handy
    for plots and tables.
    """
    heuristic = _check_heuristic(heuristic)
    D_value = _check_D(D)
    dy = np.abs(np.asarray(d_row, dtype=np.float64))
    dx = np.abs(np.asarray(d_col, dtype=np.float64))
    if heuristic == "zero":
        return np.zeros(np.broadcast(dx, dy).shape)
    if heuristic == "manhattan":
        return D_value * (dx + dy)
    if heuristic == "diagonal":
        return D_value * (dx + dy) + (_SQRT2 * D_value - 2.0 * D_value) * np.minimum(dx, dy)
    if heuristic == "euclidean":
        return D_value * np.sqrt(dx * dx + dy * dy)
    return D_value * (dx + dy) + (D_value**2 - 2.0 * D_value) * np.minimum(dx, dy)


def heuristic_admissible(heuristic: str, connectivity: int, D: float = 1.0) -> bool:
    """Whether ``heuristic`` never over-estimates the cost on ``connectivity`` moves.

    For every pair this returns True the heuristic is also consistent, so
    :func:`parking.plan` returns an optimal cost. Chebyshev (Eq. 4 as printed) is
    D*max + (D**2 - D)*min: admissible on 8 iff D <= sqrt(2), on 4 iff D <= 2.
    """
    heuristic = _check_heuristic(heuristic)
    connectivity = _check_connectivity(connectivity)
    D_value = _check_D(D)
    if heuristic in ("zero", "diagonal", "euclidean"):
        return True
    if heuristic == "manhattan":
        return connectivity == 4
    limit = _SQRT2 if connectivity == 8 else 2.0
    return D_value <= limit * (1.0 + 1e-12)
