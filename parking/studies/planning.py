"""Path planning on the lot (Section 2, Eq. 1-7; book chapter "Path planning").

The paper plans with A* (Eq. 1-5) on its thresholded top-view grid and smooths
the path with Eq. 6-7. This study takes one query, from the entrance to the
goal of a parking (:func:`parking.route_goal`: the manoeuvre's entry pose), on
the configuration space of :func:`parking.cspace`, and

* compares every heuristic on 4- and 8-connectivity (:func:`heuristics`);
* measures Manhattan on 8-connectivity against the octile heuristic on every
  slot of the lot and on Moving AI maps (:func:`manhattan8`);
* smooths the A* path for a range of ``weight_smooth``, with and without the
  grid constraint (:func:`smoothing`);
* plans as the paper does, on the camera grid itself, and measures how deep the
  paper's smoother cuts into paint and curb (:func:`into_wall`);
* compares the spectral radius of one smoothing sweep, in place and
  all-from-the-previous-sweep (:func:`convergence`, :func:`convergence_limits`).

The heuristic comparisons call the grid kernel :func:`parking.plan` (they count
expansions); their start and goal cells are those of :func:`query`, the cells
:func:`parking.plan_route` plans between.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np
import pandas as pd

import parking.grid.smoothing as smoothing_
from parking import heuristic_admissible, heuristic_names, plan
from parking.config import ManoeuvreConfig, MissionConfig, PlannerConfig
from parking.lot.gridmap import GridMap
from parking import read_map, read_scenarios
from parking.mission.planner import cspace, plan_route, route_goal
from parking.lot.model import Lot, Pose
from parking.studies.verdicts import judge
from parking.lot.topview import render_topview, threshold
from parking.studies.sweeps import way_of

#: Equation of each of the paper's heuristics.
EQUATION = {"manhattan": 3, "diagonal": 4, "euclidean": 5}


@dataclass(frozen=True, eq=False)
class Query:
    """One planning query on the lot: the camera grid, configuration space, and start and goal in both."""

    lot: Lot
    occupied: tuple
    slot: int
    way: str
    grid: GridMap            # the thresholded camera image (the paper plans on this)
    cspace: GridMap          # grown by the inflation radius (we plan on this)
    start_pose: Pose
    goal_pose: Pose          # parking.route_goal: the manoeuvre's entry pose
    start: tuple             # cells of cspace (and of grid: same camera)
    goal: tuple
    inflation_radius_m: float
    manoeuvre: object = None  # the ManoeuvreConfig the goals come from

    def goal_cell(self, slot: int, way: str | None = None) -> tuple[int, int]:
        """The cell :func:`parking.plan_route` ends in when planning to ``slot`` (its way by default)."""
        s = self.lot.slot(slot)
        return self.cspace.cell(route_goal(s, way or way_of(self.lot, slot), self.manoeuvre).as_tuple()[:2])


def query(lot: Lot, free_slots, slot: int, way: str | None = None, config: MissionConfig = MissionConfig()) -> Query:
    """The query from the entrance to ``slot``'s route goal with cars in every slot but ``free_slots``."""
    free_slots = lot.slot_numbers(free_slots, "free_slots")
    slot = lot.slot(slot).number
    occupied = tuple(s.number for s in lot.slots if s.number not in free_slots)
    way = way or way_of(lot, slot)
    camera = lot.camera
    grid = threshold(render_topview(lot, occupied=list(occupied)), m_per_px=camera.m_per_px, offset_m=camera.offset_m)
    space = cspace(lot, occupied, config)
    goal_pose = route_goal(lot.slot(slot), way, config.manoeuvre)
    start_pose = lot.start_pose
    return Query(lot, occupied, slot, way, grid, space, start_pose, goal_pose,
                 space.cell(start_pose.as_tuple()[:2]), space.cell(goal_pose.as_tuple()[:2]),
                 config.planner.inflation_radius_m(config.robot), config.manoeuvre)


def astar_path(q: Query, on: GridMap | None = None, config: PlannerConfig = PlannerConfig()) -> np.ndarray:
    """The A* path (cells, float) of :func:`parking.plan_route` on ``on`` (configuration space by default)."""
    route = plan_route(q.cspace if on is None else on, q.start_pose.as_tuple(), q.goal_pose.as_tuple(), config,
                       smooth=False)
    if not route.found:
        raise ValueError(f"no path from the start to slot {q.slot}'s goal on the grid")
    return route.cells.path.astype(float)


def heuristics(q: Query, connectivities=(8, 4)) -> tuple[pd.DataFrame, dict]:
    """Every heuristic on each connectivity (Eq. 3-5): length, excess over Dijkstra's, expansions.

    Returns the table and the plans, keyed (heuristic, connectivity), with their closed sets.
    """
    runs, rows = {}, []
    m_per_px = q.cspace.m_per_px
    for connectivity in connectivities:
        optimum = plan(q.cspace.occupancy, q.start, q.goal, heuristic="zero", connectivity=connectivity).cost
        for h in heuristic_names:
            p = plan(q.cspace.occupancy, q.start, q.goal, heuristic=h, connectivity=connectivity, keep_closed=True)
            runs[h, connectivity] = p
            rows.append({
                "heuristic": h, "connectivity": connectivity,
                "admissible": heuristic_admissible(h, connectivity),
                "path length (m)": round(p.cost * m_per_px, 4),
                "excess over optimum": f"{p.cost / optimum - 1:+.2%}",
                "expanded nodes": p.expanded,
                "expanded vs Dijkstra": f"{p.expanded / runs['zero', connectivity].expanded:.1%}",
            })
    return pd.DataFrame(rows), runs


def _compare(grid_array, queries, source) -> list[dict]:
    out = []
    for s, g in queries:
        octile = plan(grid_array, s, g, heuristic="diagonal", connectivity=8)
        manhattan = plan(grid_array, s, g, heuristic="manhattan", connectivity=8)
        if not octile.found:
            continue
        out.append({"source": source, "optimal": octile.cost, "manhattan": manhattan.cost,
                    "expanded_octile": octile.expanded, "expanded_manhattan": manhattan.expanded})
    return out


def manhattan8(q: Query, map_paths=(), rows_per_map: int = 100) -> pd.DataFrame:
    """Manhattan against octile on 8-connectivity (Eq. 3 is inadmissible there): every slot, and Moving AI rows.

    The lot's queries go from the entrance to the goal in front of each slot (its first way of parking,
    ``forward_path = "to_mouth"``: the other slots hold cars on the query's grid).
    """
    if int(rows_per_map) < 1:
        raise ValueError(f"rows_per_map must be at least 1; got {rows_per_map!r}")
    numbers = [s.number for s in q.lot.slots]
    # Every other slot holds a car on this query's grid, so a forward goal inside a slot (forward_path
    # "into_slot") lies on an obstacle: plan to the goal in front of each slot instead.
    mouth = replace(q.manoeuvre or ManoeuvreConfig(), forward_path="to_mouth")
    goals = [q.cspace.cell(route_goal(q.lot.slot(n), way_of(q.lot, n), mouth).as_tuple()[:2]) for n in numbers]
    records = _compare(q.cspace.occupancy, [(q.start, g) for g in goals], f"paper lot ({len(numbers)} slots)")
    for map_path in sorted(map_paths):
        grid = read_map(map_path)
        scen = read_scenarios(map_path.with_name(map_path.name + ".scen"))
        step = max(1, len(scen) // rows_per_map)
        records += _compare(grid, [(r.start, r.goal) for r in scen[::step][:rows_per_map]], map_path.stem)
    cmp = pd.DataFrame(records)
    cmp["excess"] = cmp.manhattan / cmp.optimal - 1
    summary = cmp.groupby("source", sort=False).agg(
        queries=("excess", "size"),
        longer=("excess", lambda e: int((e > 1e-9).sum())),
        mean_excess=("excess", "mean"), max_excess=("excess", "max"),
        expanded_octile=("expanded_octile", "median"), expanded_manhattan=("expanded_manhattan", "median"),
    ).reset_index()
    ratio = summary.expanded_manhattan / summary.expanded_octile
    summary["expansions manhattan / octile"] = ratio.map("{:.2f}".format)
    summary["mean_excess"] = summary.mean_excess.map("{:.2%}".format)
    summary["max_excess"] = summary.max_excess.map("{:.2%}".format)
    return summary.rename(columns={"longer": "paths longer than optimal", "mean_excess": "mean excess length",
                                   "max_excess": "max excess length", "expanded_octile": "median expanded (octile)",
                                   "expanded_manhattan": "median expanded (manhattan)"})


def dense(path_rc, step: float = 0.25) -> np.ndarray:
    """The polyline sampled every ``step`` cells, end points included."""
    path_rc = np.asarray(path_rc, dtype=float)
    steps = np.diff(path_rc, axis=0)
    n = np.maximum(1, np.ceil(np.hypot(*steps.T) / step)).astype(int)
    return np.vstack([path_rc[i] + np.outer(np.arange(k) / k, steps[i]) for i, k in enumerate(n)] + [path_rc[-1:]])


def min_clearance_m(grid: GridMap, path_rc) -> float:
    """Smallest distance from the path (sampled densely) to an obstacle of ``grid``."""
    return float(grid.clearance_m(dense(path_rc)).min())


def max_turn_deg(path_rc) -> float:
    """The sharpest turn between consecutive steps of a path, in degrees."""
    turn = np.diff(np.unwrap(np.arctan2(*np.diff(np.asarray(path_rc, float), axis=0).T[::-1])))
    return float(np.degrees(np.abs(turn)).max()) if len(turn) else 0.0


def smoothing(q: Query, raw, weight_smooth_values=(0.0, 0.1, 0.3, 0.65, 0.9), weight_data: float = 0.1):
    """Eq. 6-7 on the A* path ``raw`` for each weight_smooth, without and with the grid constraint.

    Returns the table and the smoothed paths without the constraint, keyed by weight_smooth.
    """
    rows, paths = [], {}
    for constrained in (False, True):
        for ws in weight_smooth_values:
            rep = smoothing_.smooth_report(raw, weight_data=weight_data, weight_smooth=ws,
                                           grid=q.cspace.occupancy if constrained else None)
            _, hits_segments = smoothing_.path_collisions(rep.path, q.cspace.occupancy)
            rows.append({
                "grid constraint": constrained, "weight_smooth": ws, "sweeps": rep.iterations,
                "converged": rep.converged, "pinned": rep.pinned,
                "length (m)": round(float(np.sum(np.hypot(*np.diff(rep.path, axis=0).T))) * q.cspace.m_per_px, 4),
                "max turn (deg)": round(max_turn_deg(rep.path), 2),
                "segments touching inflated cells": int(hits_segments.sum()),
                "clearance (m)": round(min_clearance_m(q.grid, rep.path), 4),
            })
            if not constrained:
                paths[ws] = rep.path
    return pd.DataFrame(rows), paths


def close_ups(raw) -> dict:
    """Where the A* path bends: the U-turn round the island's east end, and the last bend before the goal."""
    raw = np.asarray(raw, dtype=float)
    steps = np.diff(raw, axis=0)
    turns = np.flatnonzero(np.any(steps[1:] != steps[:-1], axis=1)) + 1   # points where the step changes
    last = raw[turns[-1]] if len(turns) else raw[len(raw) // 2]
    return {"U-turn round the island": (raw[np.argmin(raw[:, 0] - raw[:, 1])], 22),
            "last bend before the goal": (last, 22)}


def intrusion(path_rc, on: GridMap) -> tuple[float, int]:
    """Depth (m) of the path's deepest point inside an obstacle of ``on``, and its segments touching obstacles."""
    pts = np.rint(dense(path_rc)).astype(int)
    depth_px = cv2.distanceTransform(on.occupancy, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)  # obstacle cell -> nearest free
    depth = float(depth_px[pts[:, 0], pts[:, 1]].max()) * on.m_per_px
    return depth, int(smoothing_.path_collisions(path_rc, on.occupancy)[1].sum())


CAMERA, CSPACE = "camera grid (as in the paper)", "configuration space (inflated)"


def into_wall(q: Query, weight_data: float = 0.1, weight_smooth: float = 0.65) -> tuple[pd.DataFrame, dict]:
    """The query planned on the camera grid (as the paper does) and on configuration space, smoothed by Eq. 6-7
    with and without the grid constraint: how deep each path goes into obstacles.

    Returns the table and, per grid, (A* path, paper's smoother report, constrained report).
    """
    rows, paths = [], {}
    for name, on in ((CAMERA, q.grid), (CSPACE, q.cspace)):
        raw = astar_path(q, on)
        paper = smoothing_.smooth_report(raw, weight_data=weight_data, weight_smooth=weight_smooth)
        ours = smoothing_.smooth_report(raw, weight_data=weight_data, weight_smooth=weight_smooth, grid=on.occupancy)
        paths[name] = (raw, paper, ours)
        for label, path in (("A* path", raw), ("paper's smoother", paper.path), ("with grid constraint", ours.path)):
            depth_m, touching = intrusion(path, on)
            rows.append({"grid": name, "path": label, "segments touching obstacles": touching,
                         "deepest point inside an obstacle (cm)": round(100 * depth_m, 2),
                         "pinned points": ours.pinned if label == "with grid constraint" else 0})
    return pd.DataFrame(rows), paths


def convergence(raw, weight_data: float = 0.1, weight_smooth_values=None, max_iterations: int = 5000) -> pd.DataFrame:
    """Spectral radius of one sweep (in place and from the previous sweep) for a path as long as ``raw``, and the
    sweeps each order needs on ``raw`` itself."""
    if weight_smooth_values is None:
        weight_smooth_values = np.round(np.arange(0.05, 1.01, 0.05), 2)
    rows = []
    for ws in weight_smooth_values:
        for order in smoothing_.smoothing_orders:
            rho = smoothing_.smoothing_spectral_radius(weight_data, ws, len(raw), order)
            rep = smoothing_.smooth_report(raw, weight_data=weight_data, weight_smooth=ws, order=order,
                                           max_iterations=max_iterations)
            rows.append({"weight_smooth": ws, "order": order, "spectral radius": rho,
                         "converged": rep.converged, "sweeps": rep.iterations})
    return pd.DataFrame(rows)


def convergence_limits(n_points: int, weight_data: float = 0.1) -> pd.DataFrame:
    """The largest converging weight_smooth of each order, and whether the paper's 0.65 converges on the path."""
    limit, converges, paper = (smoothing_.smoothing_weight_limit, smoothing_.smoothing_converges,
                               smoothing_.PAPER_WEIGHT_SMOOTH)
    return pd.DataFrame([{"order": o, "largest converging weight_smooth": round(limit(weight_data, o), 4),
                          "paper's 0.65 converges": bool(converges(weight_data, paper, n_points, o))}
                         for o in smoothing_.smoothing_orders])


# --- drawing ---------------------------------------------------------------------------------------------------

def draw_search(ax, q: Query, p, title: str) -> None:
    """The cells a search expanded (orange), its path (blue), start (square) and goal (star)."""
    ax.imshow(np.where(q.cspace.occupancy > 0, 0.15, 1.0), cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    ax.imshow(np.ma.masked_where(~p.closed, p.closed.astype(float)), cmap="autumn", alpha=0.55, vmin=0, vmax=1,
              interpolation="nearest")
    ax.plot(p.path[:, 1], p.path[:, 0], color="tab:blue", lw=1.8)
    ax.plot(q.start[1], q.start[0], "s", color="black", ms=5)
    ax.plot(q.goal[1], q.goal[0], "*", color="black", ms=9)
    ax.set_title(f"{title}\n{p.cost * q.cspace.m_per_px:.2f} m, {p.expanded} expanded", fontsize=9)
    ax.set_xticks([]), ax.set_yticks([])


def zoom(ax, centre, half: float) -> None:
    """Show the square of half-width ``half`` cells about ``centre`` (row, col), north up."""
    ax.set_xlim(centre[1] - half, centre[1] + half)
    ax.set_ylim(centre[0] + half, centre[0] - half)
    ax.set_xlabel("column (px)")
    ax.set_ylabel("row (px)")


def draw_close_ups(q: Query, raw, smoothed: dict):
    """Two close-ups (:func:`close_ups`) of the A* path and its smoothed versions (weight_smooth > 0)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 5.2))
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(smoothed)))
    for ax, (title, (centre, half)) in zip(axes, close_ups(raw).items()):
        ax.imshow(np.where(q.cspace.occupancy > 0, 0.35, 1.0), cmap="gray", vmin=0, vmax=1, interpolation="nearest")
        ax.plot(raw[:, 1], raw[:, 0], color="black", lw=1, ls="--", marker=".", ms=3, label="A* (raw)")
        for (ws, path), colour in zip(smoothed.items(), colours):
            if ws > 0:
                ax.plot(path[:, 1], path[:, 0], color=colour, lw=1.6, label=f"weight_smooth = {ws}")
        zoom(ax, centre, half)
        ax.set_title(title, fontsize=10)
    axes[1].legend(fontsize=7, loc="best")
    return fig


def draw_into_wall(q: Query, raw, paper, ours):
    """The paper's smoother against ours on the camera grid, zoomed on its first and last segment that cuts in."""
    import matplotlib.pyplot as plt

    bad = np.flatnonzero(smoothing_.path_collisions(paper.path, q.grid.occupancy)[1])
    centres = [paper.path[bad[0]], paper.path[bad[-1]]] if len(bad) else [raw[len(raw) // 2]] * 2
    fig, axes = plt.subplots(1, 2, figsize=(10, 5))
    for ax, centre in zip(axes, centres):
        ax.imshow(np.where(q.grid.occupancy > 0, 0.25, 1.0), cmap="gray", vmin=0, vmax=1, interpolation="nearest")
        ax.plot(raw[:, 1], raw[:, 0], "k--", lw=1, marker=".", ms=3, label="A* on the camera grid")
        ax.plot(ours.path[:, 1], ours.path[:, 0], color="tab:green", lw=2.5, label="with grid constraint")
        ax.plot(paper.path[:, 1], paper.path[:, 0], color="tab:red", lw=1.3, label="paper's smoother")
        pinned = np.flatnonzero(ours.fixed[1:-1]) + 1
        ax.plot(raw[pinned, 1], raw[pinned, 0], "o", mfc="none", color="tab:green", ms=6, label="pinned points")
        zoom(ax, centre, 10)
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle(f"Planning on the camera grid: {len(bad)} segments of the paper's smoothed path cut into obstacles",
                 fontsize=10)
    return fig


def draw_convergence(conv: pd.DataFrame, weight_data: float = 0.1):
    """Spectral radius of one sweep against weight_smooth, per order, with each order's limit (dotted)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for order, marker in zip(smoothing_.smoothing_orders, "os"):
        part = conv[conv.order == order]
        ax.plot(part.weight_smooth, part["spectral radius"], marker=marker, label=order)
        ax.axvline(smoothing_.smoothing_weight_limit(weight_data, order), color="grey", ls=":", lw=0.8)
    ax.axhline(1, color="grey", lw=0.8)
    ax.axvline(0.65, color="tab:red", lw=0.8, ls="--", label="paper: 0.65")
    ax.set(xlabel="weight_smooth (weight_data = %.2g)" % weight_data, ylabel="spectral radius of one sweep",
           ylim=(0.4, 2.0))
    ax.legend(fontsize=8)
    return fig


def facts(smoothing_table: pd.DataFrame, slot: int, weight_smooth: float = PlannerConfig().weight_smooth,
          where: str = "planning.md#smoothing-eq-6-7") -> dict:
    """The paper's claim about its smoother, checked on :func:`smoothing`'s table of the path to ``slot``.

    The claim (Section 3.1, Conclusion): smoothing eases the A* path's sharp turns and shortens it. It holds
    when the paper's smoother (no grid constraint) at ``weight_smooth`` turns less sharply and is shorter
    than the A* path (``weight_smooth`` 0). ``claims``: its row for the book's findings table.
    """
    free = smoothing_table[~smoothing_table["grid constraint"].astype(bool)].set_index("weight_smooth")
    if 0.0 not in free.index or weight_smooth not in free.index:
        raise ValueError(f"the smoothing table needs weight_smooth 0 and {weight_smooth}; it has {list(free.index)}")
    raw, ours = free.loc[0.0], free.loc[weight_smooth]
    ok = bool(ours["max turn (deg)"] < raw["max turn (deg)"] and ours["length (m)"] < raw["length (m)"])
    cut = int(ours["segments touching inflated cells"])
    numbers = (f"on the path to slot {slot}, at the paper's weights: sharpest turn {raw['max turn (deg)']:g}° → "
               f"{ours['max turn (deg)']:g}°, length {raw['length (m)']:.2f} → {ours['length (m)']:.2f} m")
    if cut:
        numbers += f"; but {cut} of its segments cut into the grown obstacles"
    return {"claims": [dict(
        claim="Path smoothing (Eq. 6-7) eases the sharp turns of the A* path and shortens it (Section 3.1, Conclusion)",
        verdict=judge({f"path to slot {slot}": ok}).word, where=where, numbers=numbers)]}
