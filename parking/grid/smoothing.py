"""Gradient path smoothing (Celebi et al. 2021, Section 2, Eqs. 6-7).

The paper smooths the A* path with the two updates of Thrun's "AI for Robotics"
smoother, weight_data = 0.1 and weight_smooth = 0.65:

    update1 = weight_data   * (path[i] - newpath[i])                          (Eq. 6)
    update2 = weight_smooth * (newpath[i-1] + newpath[i+1] - 2 * newpath[i])  (Eq. 7)
    newpath[i] += update1 + update2

newpath starts as a copy of path; the endpoints stay fixed; sweeps over the
interior points i = 1..N-2 repeat until the summed absolute change of a sweep
(both coordinates) drops below ``tolerance``. Both updates are computed from the
same newpath[i] (our reading of Eqs. 6-7; Thrun's classroom code applies them one
after the other, which moves the fixed point). Sweeps are in place, in index order
(Gauss-Seidel, as in Thrun's code): each update uses the already-updated
newpath[i-1].

Why the order matters (checked numerically in tests/test_smoothing.py). Write
wd, ws for the weights. Per coordinate, a fixed point solves A x = b with
A = (wd + 2 ws) I - ws T (T: adjacency of interior neighbours, endpoints moved to
b = wd p + ws * endpoints). A is symmetric positive definite for wd >= 0, ws >= 0
(not both 0): x minimises wd/2 |x - p|^2 + ws/2 sum |x_{i+1} - x_i|^2. The update
is x_i <- x_i - (A x - b)_i, i.e.

* in place (Gauss-Seidel order): SOR on A x = b with relaxation
  omega = wd + 2 ws, which converges iff 0 < omega < 2, i.e.
  ws < (2 - wd) / 2 = 0.95 for wd = 0.1 -- the paper's ws = 0.65 converges;
* all points from the previous sweep (Jacobi order): Richardson iteration with
  iteration-matrix eigenvalues 1 - wd - 4 ws sin^2(k pi / (2 (N - 1))),
  k = 1..N-2, which diverges once ws > (2 - wd) / 4 = 0.475 on long paths -- so
  the paper's weights diverge in Jacobi order.

:func:`smoothing_spectral_radius` computes the spectral radius of either iteration
matrix with numpy for the book.

Obstacle-aware mode (``grid=...``, our addition; the paper checks collisions only
in simulation): the path is in (row, col) cell coordinates of the grid and the
result must stay collision-free. Collision rule (conservative, exact geometry, see
:func:`path_collisions`): cell (i, j) is the closed square
[i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]; a point or straight segment collides if it
touches (intersects, boundary included) the square of any blocked cell or any cell
outside the grid. A raw A* path passes: its points are cell centres and a diagonal
step only touches, at one corner, the two orthogonal neighbours that the
no-corner-cutting rule requires to be free. Method: pin points. Smooth with the
endpoints fixed; for every colliding point pin it, and for every colliding segment
pin whichever of its two endpoints moved farthest from the raw path; reset to the
raw path and smooth again with the pinned points fixed; repeat until nothing
collides. Each round pins at least one new point (a segment between two pinned
points is a raw segment), so this ends after at most N - 2 rounds, at worst with
the raw path itself.
"""

from __future__ import annotations

import math
import numbers
import operator
import warnings
from dataclasses import dataclass

import numpy as np
from numba import njit

from parking.config import PlannerConfig
from parking.grid.context import check_grid

__all__ = [
    "PAPER_WEIGHT_DATA",
    "PAPER_WEIGHT_SMOOTH",
    "SmoothResult",
    "smooth",
    "smooth_report",
    "smoothing_orders",
    "smoothing_iteration_matrix",
    "smoothing_spectral_radius",
    "smoothing_converges",
    "smoothing_weight_limit",
    "path_collisions",
    "is_collision_free",
]

#: Paper's weights (Eq. 6-7), written once, in PlannerConfig.
PAPER_WEIGHT_DATA = PlannerConfig.weight_data
PAPER_WEIGHT_SMOOTH = PlannerConfig.weight_smooth
#: Sweep orders accepted by :func:`smooth`.
smoothing_orders = ("gauss-seidel", "jacobi")


@dataclass(frozen=True, eq=False)
class SmoothResult:
    """Outcome of :func:`smooth_report`.

    path: (N, 2) float64 smoothed path (same coordinates as the input).
    iterations: sweeps done in the final smoothing run.
    converged: whether the final run met the tolerance (False on divergence or when
        max_iterations was reached).
    final_change: summed absolute change of the last sweep (inf/nan on divergence).
    pinned: interior points held at their raw position (grid mode; 0 otherwise).
    rounds: smoothing runs done (1 without a grid).
    fixed: (N,) bool mask of points held fixed in the final run (endpoints included).
    """

    path: np.ndarray
    iterations: int
    converged: bool
    final_change: float
    pinned: int
    rounds: int
    fixed: np.ndarray

    def __repr__(self) -> str:  # arrays make the default repr unwieldy
        return (
            f"SmoothResult(n_points={len(self.path)}, iterations={self.iterations}, "
            f"converged={self.converged}, final_change={self.final_change!r}, "
            f"pinned={self.pinned}, rounds={self.rounds})"
        )


# --------------------------------------------------------------------------- kernels


@njit(cache=True)
def _smooth_sweeps(raw, new, fixed, weight_data, weight_smooth, tolerance, max_iterations, jacobi):
    """Sweeps of Eqs. 6-7 over the free interior points; ``new`` is updated in place.

    The updates read from ``src``: ``new`` itself in Gauss-Seidel order (points
    before i are already this sweep's), a copy of the previous sweep in Jacobi
    order. Returns (iterations, converged, final_change).
    """
    n = raw.shape[0]
    src = new.copy() if jacobi else new
    change = 0.0
    for it in range(1, max_iterations + 1):
        if jacobi:
            src[:, :] = new
        change = 0.0
        for i in range(1, n - 1):
            if fixed[i]:
                continue
            for j in range(2):
                old = src[i, j]
                upd = (
                    old
                    + weight_data * (raw[i, j] - old)
                    + weight_smooth * (src[i - 1, j] + src[i + 1, j] - 2.0 * old)
                )
                new[i, j] = upd
                change += abs(upd - old)
        if not math.isfinite(change):
            return it, False, change
        if change < tolerance:
            return it, True, change
    return max_iterations, False, change


@njit(cache=True)
def _blocked(occ, i, j):
    """Cells outside the grid count as blocked."""
    H, W = occ.shape
    if i < 0 or i >= H or j < 0 or j >= W:
        return True
    return occ[i, j] != 0


@njit(cache=True)
def _segment_touches_cell(r0, c0, r1, c1, i, j):
    """Whether segment (r0, c0)-(r1, c1) meets the closed square of cell (i, j).

    Liang-Barsky clipping of the segment against the square.
    """
    t_in = 0.0
    t_out = 1.0
    for axis in range(2):
        if axis == 0:
            p, d, lo = r0, r1 - r0, i - 0.5
        else:
            p, d, lo = c0, c1 - c0, j - 0.5
        hi = lo + 1.0
        if d == 0.0:
            if p < lo or p > hi:
                return False
        else:
            ta = (lo - p) / d
            tb = (hi - p) / d
            if ta > tb:
                ta, tb = tb, ta
            if ta > t_in:
                t_in = ta
            if tb < t_out:
                t_out = tb
            if t_in > t_out:
                return False
    return True


@njit(cache=True)
def _lo_cell(x, size):
    """Lowest cell index whose closed square reaches coordinate x.

    Clipped to the ring of outside cells (-1 .. size): any outside cell is
    blocked, and a segment leaving the grid must cross that ring.
    """
    return int(min(max(math.ceil(x - 0.5), -1.0), float(size)))


@njit(cache=True)
def _hi_cell(x, size):
    """Highest cell index whose closed square reaches x (clipped like _lo_cell)."""
    return int(min(max(math.floor(x + 0.5), -1.0), float(size)))


@njit(cache=True)
def _collisions(pts, occ):
    """(point_bad (N,), segment_bad (N-1,)) as uint8 arrays; see path_collisions."""
    n = pts.shape[0]
    H, W = occ.shape
    point_bad = np.zeros(n, dtype=np.uint8)
    seg_bad = np.zeros(max(n - 1, 0), dtype=np.uint8)
    for k in range(n):
        r = pts[k, 0]
        c = pts[k, 1]
        if not (math.isfinite(r) and math.isfinite(c)):
            point_bad[k] = 1
            continue
        for i in range(_lo_cell(r, H), _hi_cell(r, H) + 1):
            for j in range(_lo_cell(c, W), _hi_cell(c, W) + 1):
                if _blocked(occ, i, j):
                    point_bad[k] = 1
    for k in range(n - 1):
        if point_bad[k] or point_bad[k + 1]:
            seg_bad[k] = 1
            continue
        r0 = pts[k, 0]
        c0 = pts[k, 1]
        r1 = pts[k + 1, 0]
        c1 = pts[k + 1, 1]
        i_lo = _lo_cell(min(r0, r1), H)
        i_hi = _hi_cell(max(r0, r1), H)
        j_lo = _lo_cell(min(c0, c1), W)
        j_hi = _hi_cell(max(c0, c1), W)
        hit = False
        for i in range(i_lo, i_hi + 1):
            for j in range(j_lo, j_hi + 1):
                if _blocked(occ, i, j) and _segment_touches_cell(r0, c0, r1, c1, i, j):
                    hit = True
                    break
            if hit:
                break
        if hit:
            seg_bad[k] = 1
    return point_bad, seg_bad


# --------------------------------------------------------------------------- checks


def _check_path(path) -> np.ndarray:
    try:
        pts = np.array(path, dtype=np.float64)  # a copy: the caller's path is never changed
    except (TypeError, ValueError):
        raise ValueError("path must be an (N, 2) array of numbers") from None
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"path must have shape (N, 2), got {pts.shape}")
    if len(pts) < 1:
        raise ValueError("path must have at least one point, got shape (0, 2)")
    if not np.isfinite(pts).all():
        raise ValueError("path must contain only finite coordinates")
    return np.ascontiguousarray(pts)


def _check_nonneg(value, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


def _check_weights(weight_data, weight_smooth) -> tuple[float, float]:
    return (
        _check_nonneg(weight_data, "weight_data"),
        _check_nonneg(weight_smooth, "weight_smooth"),
    )


def _check_order(order) -> str:
    if not isinstance(order, str) or order not in smoothing_orders:
        raise ValueError(f"order must be one of {smoothing_orders}, got {order!r}")
    return order



# --------------------------------------------------------------------------- public


def path_collisions(path, grid) -> tuple[np.ndarray, np.ndarray]:
    """Collision flags of a polyline on an occupancy grid.

    path: (N, 2) points in (row, col) cell coordinates; cell (i, j) is the closed
    square [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]. grid: 2-D, nonzero = blocked;
    cells outside the grid count as blocked.

    Returns (point_bad, segment_bad): bool arrays of shapes (N,) and (N - 1,).
    A point is bad if it touches a blocked square (a point on a cell border touches
    both cells); a segment is bad if it touches a blocked square anywhere (exact
    segment/square test, boundary contact included) or if one of its endpoints is bad.
    """
    pts = np.array(path, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"path must have shape (N, 2), got {pts.shape}")
    occ = check_grid(grid)
    point_bad, seg_bad = _collisions(np.ascontiguousarray(pts), occ)
    return point_bad.astype(bool), seg_bad.astype(bool)


def is_collision_free(path, grid) -> bool:
    """True if no point and no segment of ``path`` touches a blocked cell."""
    point_bad, seg_bad = path_collisions(path, grid)
    return not (point_bad.any() or seg_bad.any())


def smooth_report(
    path,
    weight_data: float = PAPER_WEIGHT_DATA,
    weight_smooth: float = PAPER_WEIGHT_SMOOTH,
    tolerance: float = 1e-6,
    max_iterations: int = 10_000,
    grid=None,
    order: str = "gauss-seidel",
) -> SmoothResult:
    """Smooth ``path`` (Eqs. 6-7) and report iterations and convergence.

    path: (N, 2) points (for grid mode, (row, col) cells of ``grid``).
    weight_data, weight_smooth: Eq. 6 and Eq. 7 weights (>= 0).
    tolerance: stop when a sweep's summed absolute change is below this (> 0).
    max_iterations: sweep limit (>= 1); reaching it is reported, not raised.
    grid: optional occupancy grid (nonzero = blocked); the result is then
        collision-free on it (see the module docstring). The input path itself
        must be collision-free, else ValueError.
    order: "gauss-seidel" (in place, the paper's/Thrun's) or "jacobi".

    Divergence (non-finite values) stops the sweeps with converged=False; without
    a grid the non-finite path is returned as is, with a grid the raw path is
    returned (everything pinned).
    """
    raw = _check_path(path)
    wd, ws = _check_weights(weight_data, weight_smooth)
    if isinstance(tolerance, (bool, np.bool_)) or not isinstance(tolerance, numbers.Real):
        raise ValueError(f"tolerance must be a finite number > 0, got {tolerance!r}")
    tol = float(tolerance)
    if not math.isfinite(tol) or tol <= 0.0:
        raise ValueError(f"tolerance must be a finite number > 0, got {tolerance!r}")
    if isinstance(max_iterations, (bool, np.bool_)):
        raise ValueError(f"max_iterations must be an integer >= 1, got {max_iterations!r}")
    try:
        max_it = operator.index(max_iterations)
    except TypeError:
        raise ValueError(
            f"max_iterations must be an integer >= 1, got {max_iterations!r}"
        ) from None
    if max_it < 1:
        raise ValueError(f"max_iterations must be an integer >= 1, got {max_iterations!r}")
    order = _check_order(order)
    occ = None if grid is None else check_grid(grid)

    n = len(raw)
    fixed = np.zeros(n, dtype=bool)
    fixed[0] = fixed[-1] = True
    if occ is not None:
        point_bad, seg_bad = _collisions(raw, occ)
        if point_bad.any() or seg_bad.any():
            where = np.flatnonzero(point_bad)
            what = (
                f"point {int(where[0])} {tuple(raw[where[0]])}"
                if len(where)
                else f"segment {int(np.flatnonzero(seg_bad)[0])}"
            )
            raise ValueError(f"path is not collision-free on grid to begin with ({what} collides)")
    if n <= 2:
        fixed[:] = True
        return SmoothResult(raw.copy(), 0, True, 0.0, 0, 0, fixed)

    jacobi = order == "jacobi"
    rounds = 0
    while True:
        rounds += 1
        new = raw.copy()
        iterations, converged, change = _smooth_sweeps(
            raw, new, fixed.view(np.uint8), wd, ws, tol, np.int64(max_it), jacobi
        )
        if occ is None:
            break
        if not (math.isfinite(change) and np.isfinite(new).all()):
            # Diverged: the only safe answer is the raw path, i.e. all points pinned.
            fixed[:] = True
            new = raw.copy()
            converged = False
            break
        point_bad, seg_bad = _collisions(new, occ)
        if not (point_bad.any() or seg_bad.any()):
            break
        pin = point_bad.astype(bool) & ~fixed
        moved = np.abs(new - raw).sum(axis=1)
        for k in np.flatnonzero(seg_bad):
            a, b = k, k + 1
            if fixed[a] and fixed[b]:  # cannot happen: a raw segment is free
                continue
            if fixed[a]:
                pin[b] = True
            elif fixed[b]:
                pin[a] = True
            else:
                pin[a if moved[a] >= moved[b] else b] = True
        if not pin.any():  # cannot happen (see module docstring); never loop forever
            fixed[:] = True
            new = raw.copy()
            break
        fixed |= pin
    return SmoothResult(
        path=new,
        iterations=int(iterations),
        converged=bool(converged),
        final_change=float(change),
        pinned=int(fixed[1:-1].sum()) if occ is not None else 0,
        rounds=rounds,
        fixed=fixed,
    )


def smooth(
    path,
    weight_data: float = PAPER_WEIGHT_DATA,
    weight_smooth: float = PAPER_WEIGHT_SMOOTH,
    tolerance: float = 1e-6,
    max_iterations: int = 10_000,
    grid=None,
    order: str = "gauss-seidel",
) -> np.ndarray:
    """Smoothed copy of ``path`` as an (N, 2) float64 array (see :func:`smooth_report`).

    Emits a RuntimeWarning if the smoother did not converge; use
    :func:`smooth_report` to inspect iterations and convergence.
    """
    result = smooth_report(path, weight_data, weight_smooth, tolerance, max_iterations, grid, order)
    if not result.converged:
        warnings.warn(
            f"path smoothing did not converge in {result.iterations} sweeps "
            f"(last change {result.final_change!r}, order={order!r})",
            RuntimeWarning,
            stacklevel=2,
        )
    return result.path


def smoothing_iteration_matrix(
    weight_data: float, weight_smooth: float, n_points: int, order: str = "gauss-seidel"
) -> np.ndarray:
    """Error-propagation matrix G of one sweep (per coordinate): e_next = G e.

    n_points: path length N including the two fixed endpoints; G is (N-2, N-2).
    Gauss-Seidel: G = (I - ws S)^-1 ((1 - wd - 2 ws) I + ws S^T), S the sub-diagonal
    shift; Jacobi: G = (1 - wd - 2 ws) I + ws (S + S^T).
    """
    wd, ws = _check_weights(weight_data, weight_smooth)
    order = _check_order(order)
    n_points = operator.index(n_points)
    if n_points < 1:
        raise ValueError(f"n_points must be >= 1, got {n_points}")
    m = max(n_points - 2, 0)
    eye = np.eye(m)
    shift = np.eye(m, k=-1)  # (S x)_i = x_{i-1}
    diag = (1.0 - wd - 2.0 * ws) * eye
    if order == "jacobi":
        return diag + ws * (shift + shift.T)
    return np.linalg.solve(eye - ws * shift, diag + ws * shift.T)


def smoothing_spectral_radius(
    weight_data: float, weight_smooth: float, n_points: int, order: str = "gauss-seidel"
) -> float:
    """Spectral radius of :func:`smoothing_iteration_matrix` (0 for N <= 2)."""
    G = smoothing_iteration_matrix(weight_data, weight_smooth, n_points, order)
    if G.size == 0:
        return 0.0
    # The Jacobi matrix is symmetric: eigvalsh is faster and exact enough.
    eig = np.linalg.eigvalsh(G) if order == "jacobi" else np.linalg.eigvals(G)
    return float(np.max(np.abs(eig)))


def smoothing_converges(
    weight_data: float, weight_smooth: float, n_points: int, order: str = "gauss-seidel"
) -> bool:
    """Whether the sweeps converge from any start (spectral radius < 1)."""
    return smoothing_spectral_radius(weight_data, weight_smooth, n_points, order) < 1.0


def smoothing_weight_limit(weight_data: float, order: str = "gauss-seidel") -> float:
    """Largest weight_smooth for which sweeps converge on paths of any length.

    Gauss-Seidel: (2 - wd) / 2 (SOR with omega = wd + 2 ws < 2; exact for every N).
    Jacobi: (2 - wd) / 4 (the N -> infinity limit; short paths tolerate slightly more).
    """
    wd = _check_nonneg(weight_data, "weight_data")
    order = _check_order(order)
    return (2.0 - wd) / (2.0 if order == "gauss-seidel" else 4.0)
