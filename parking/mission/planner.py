"""The planner's one face: configuration space from a lot, and a route through it (Sections 2-3.1).

Section 3.1 photographs the lot from above and thresholds the image into an
occupancy grid (1 obstacle, 0 floor); we grow its obstacles by the robot's
swing radius plus a margin, so that the planner may treat the robot as a
point (:func:`cspace`). Section 2 searches that grid with A* (or, here also,
jump point search, which finds the same optimal cost) and smooths the path with
Eq. 6-7 (:func:`plan_route`). Start and goal are given in metres and mapped to
cells with the lot camera's Eq. 9; the path comes back in metres by Eq. 8.

Every caller plans through these two functions: the mission, the command line,
the notebooks and the benchmark, so the queries that are timed are the queries
the robot makes. The goal of a parking is always the manoeuvre's entry pose
(:func:`route_goal`): where the planned path ends and the manoeuvre begins.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from parking.grid.astar import plan as plan_cells
from parking.errors import SmoothingWarning
from parking.config import ALGORITHMS, ManoeuvreConfig, MissionConfig, PlannerConfig
from parking.lot.gridmap import GridMap
from parking.grid.context import Plan, SearchContext, path_length
from parking.mission.manoeuvres import plan_manoeuvre
from parking.lot.model import Lot, Pose, Slot
from parking.grid.smoothing import SmoothResult, smooth_report
from parking.lot.topview import render_topview, threshold


@dataclass(frozen=True, eq=False)
class WorldPlan:
    """A route planned between two points in metres (see :func:`plan_route`).

    ``cells`` is the grid search's :class:`~parking.grid.astar.Plan`; ``path_m`` its
    cells' centres as (x, y) metres and ``astar_length_m`` their length;
    ``smoothed`` the smoother's report (in cells) and ``smoothed_m`` the
    smoothed path in metres, when asked for; ``pgt_s`` the CPU time of the
    search plus the smoothing (the paper's PGT; see :func:`plan_route`).
    ``length_m`` and ``route_m`` are those of the path the robot is given: the
    smoothed one when the route was smoothed, the A* path otherwise.
    """

    cells: Plan
    path_m: np.ndarray
    astar_length_m: float
    smoothed: SmoothResult | None = None
    smoothed_m: np.ndarray | None = None
    pgt_s: float = 0.0

    @property
    def found(self) -> bool:
        return self.cells.found

    @property
    def route_m(self) -> np.ndarray:
        """The path the robot is given, (x, y) metres: the smoothed path when there is one."""
        return self.smoothed_m if self.smoothed_m is not None else self.path_m

    @property
    def length_m(self) -> float:
        """The length of :attr:`route_m` (m); infinite when no path was found."""
        if not self.found:
            return float("inf")
        if self.smoothed_m is None:
            return self.astar_length_m
        d = np.diff(self.smoothed_m, axis=0)
        return float(np.hypot(d[:, 0], d[:, 1]).sum())

    @property
    def pgt_ms(self) -> float:
        """:attr:`pgt_s` in milliseconds, the unit of the ``pgt_ms`` column and ``--json`` key."""
        return 1e3 * self.pgt_s

    @property
    def smoother_converged(self) -> bool | None:
        """Whether the Eq. 6-7 smoother converged (None when the route was not smoothed)."""
        return None if self.smoothed is None else bool(self.smoothed.converged)


def cspace(lot: Lot, occupied=(), config: MissionConfig = MissionConfig()) -> GridMap:
    """The configuration space the robot plans in: the lot's top view, thresholded and inflated.

    The image is rendered and thresholded with the lot's own camera
    (resolution, scale and offset), so every lot, not only the paper's, maps
    pixels to metres by its own Eq. 8-9.
    """
    grid = threshold(render_topview(lot, occupied=list(occupied)), camera=lot.camera)
    return grid.inflate(config.planner.inflation_radius_m(config.robot))


def _cell(grid: GridMap, name: str, point) -> tuple[int, int]:
    try:
        xy = np.asarray(point, dtype=float).ravel()
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be (x, y) or (x, y, heading) in metres; got {point!r}") from None
    if xy.size not in (2, 3) or not np.all(np.isfinite(xy)):
        raise ValueError(f"{name} must be (x, y) or (x, y, heading) in metres; got {point!r}")
    try:
        cell = grid.cell(xy[:2])
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
    if grid.occupancy[cell]:
        raise ValueError(f"{name} ({xy[0]:g}, {xy[1]:g}) m lies on an obstacle (cell {cell}) of the grid")
    return cell


def plan_route(grid: GridMap, start, goal, config: PlannerConfig = PlannerConfig(), smooth: bool = True) -> WorldPlan:
    """Search ``grid`` from ``start`` to ``goal`` (metres: (x, y) or poses) and smooth the path.

    ``config`` names the algorithm, heuristic, connectivity and the Eq. 6-7
    weights. The smoothed path stays collision-free on ``grid``. A start or
    goal off the view or on an obstacle raises ``ValueError`` naming it; an
    unreachable goal gives ``found == False``. ``start`` and ``goal`` may be
    poses (:class:`~parking.lot.model.Pose`). The PGT (``pgt_s``) is the CPU time of the
    search and the smoothing; numba's kernels are loaded (:func:`warm_kernels`)
    before the clock starts, so the first route's PGT is no different. A smoother
    that does not converge gives a :class:`~parking.errors.SmoothingWarning`.
    """
    if not isinstance(config, PlannerConfig):
        raise ValueError(f"config must be a PlannerConfig; got {config!r}")
    start_cell, goal_cell = _cell(grid, "start", start), _cell(grid, "goal", goal)
    # numba loads (or compiles) a kernel on its first call, 0.9 s here: done before the clock starts, so that
    # the first route's PGT measures planning like every other's.
    warm_kernels()
    # PGT is the planning thread's CPU time, not the wall clock: on a shared machine the wall clock also
    # counts the time the process waited for a core (a loaded two-core run measured 4x on single rows),
    # and the planner, single-threaded numba, does its work in this thread. On a quiet machine they agree.
    t0 = time.thread_time()
    result = plan_cells(search_context(grid), start_cell, goal_cell, heuristic=config.heuristic,
                        connectivity=config.connectivity, algorithm=config.algorithm)
    report = None
    if smooth and result.found:
        report = smooth_report(result.path, weight_data=config.weight_data, weight_smooth=config.weight_smooth,
                               grid=grid.occupancy)
    pgt_s = time.thread_time() - t0
    path_m = grid.to_world(result.path) if result.found else np.zeros((0, 2))
    length_m = path_length(result.path) * grid.m_per_px if result.found else float("inf")
    if report is None:
        return WorldPlan(result, path_m, length_m, pgt_s=pgt_s)
    if not report.converged:
        omega = config.weight_data + 2 * config.weight_smooth
        warnings.warn(
            f"the Eq. 6-7 smoother did not converge (weight_data = {config.weight_data:g}, weight_smooth = "
            f"{config.weight_smooth:g}: Gauss-Seidel sweeps converge only while weight_data + 2 weight_smooth = "
            f"{omega:g} is below 2); the route carries the path it returned"
            + (" (the A* path, every point pinned)" if report.pinned == len(report.path) - 2 else "")
            + "; WorldPlan.smoother_converged is False", SmoothingWarning, stacklevel=2)
    return WorldPlan(result, path_m, length_m, report, grid.to_world(report.path), pgt_s)


def search_context(grid: GridMap) -> SearchContext:
    """The grid's :class:`~parking.grid.context.SearchContext`, built on first use and kept with the grid.

    Cached behind :func:`plan_route` because a GridMap cannot change: its
    occupancy is its own read-only copy, so the context can never be stale, and
    the mission's several plans on one configuration space (and the benchmark's
    repeats) pay the grid's set-up once.
    """
    ctx = grid.__dict__.get("_search_context")
    if ctx is None:
        ctx = SearchContext(grid.occupancy)
        object.__setattr__(grid, "_search_context", ctx)
    return ctx


def route_goal(slot: Slot, way: str, config: ManoeuvreConfig = ManoeuvreConfig(), facing: Slot | None = None) -> Pose:
    """Where the planned path to ``slot`` ends when it is parked ``way``: the manoeuvre's entry pose
    (``facing``: see :func:`parking.plan_manoeuvre`)."""
    return plan_manoeuvre(slot, way, config, facing).entry


_WARM = False


def warm_kernels() -> None:
    """Load (or compile) the numba kernels once, so that PGT measures planning, not compilation."""
    global _WARM
    if not _WARM:
        _WARM = True  # first: plan_route below calls back here
        tiny = GridMap(np.zeros((8, 8), dtype=np.uint8))
        for algorithm in ALGORITHMS:
            plan_route(tiny, tiny.to_world((1, 1)), tiny.to_world((6, 5)), PlannerConfig(algorithm=algorithm))
