"""The lot's layout inferred from part of Table 1 and tested on the rest (Section 3.2 and Table 1).

Our copy of the paper has no image of its lot, so any layout is a
reconstruction. What the text fixes: fourteen slots, 1-4 and 11-14
perpendicular and 5-10 parallel (Section 3.2), numbered from the entrance
(one entrance), a 512 px top view at Eq. 8's scale (so a lot about 5.5 m
across). What it leaves open is the rest of the geometry. This module

* :func:`family`: a small family of such layouts, each a member of
  :func:`parking.generate_lot`'s family with those facts fixed (14 slots in
  rows 1-4 | 5-7 | 8-10 | 11-14 round one island, numbered row by row, 512 px
  at Eq. 8's scale) and two open lengths varied: the margin at the rows' ends
  (which is also the island's gap) and the perpendicular slots' width;
* :func:`planned_td`: Table 1's TD of one (slot, way) pair as Eq. 10 on the
  planned, smoothed path (planning only, no driving: the fit is cheap);
* :func:`fit`: choose a member using only the eight backward TDs (Spearman's
  rank correlation with the paper's, ties broken by the median ratio closest
  to 1); robot, controller and planner parameters are not touched;
* :func:`held_out`: Spearman's rank correlation of the rows the fit did not
  see (forward TDs, parallel TDs, all TTs) with a percentile bootstrap interval;
* :func:`fit_and_test`: the whole procedure, as notebook 04 runs it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from parking.config import MissionConfig
from parking.lot.generate import generate_lot_dict
from parking.mission.metrics import eq10_path
from parking.mission.scenario import table1_pairs
from parking.mission.planner import cspace, plan_route, route_goal
from parking.lot.model import Lot, lot_from_dict
from parking.studies.table1 import load_paper_table1, occupied_for, table1, td_reading_column

#: What the paper's text fixes, as generate_lot parameters: one island, rows 1-4 | 5-7 | 8-10 | 11-14, 512 px.
FIXED = dict(size_m=5.37, islands=1, north_row="perpendicular", south_row="perpendicular",
             island_faces=(("parallel", "parallel"),), slots=14, numbering="rows", entrance="west")
#: The open lengths the family varies (m).
MARGINS_M = (0.9, 1.05, 1.27, 1.4)
PERPENDICULAR_WIDTHS_M = (0.62, 0.65, 0.7)
#: The paper's kinds of slot (Section 3.2).
KINDS = {n: ("parallel" if 5 <= n <= 10 else "perpendicular") for n in range(1, 15)}


#: How the island meets the walls: joined to the entrance wall (a one-way U, generate_lot's serpentine) or
#: free at both ends (a ring: both aisles reachable from the entrance); and which way the south aisle's
#: rows (8-10 and 11-14) are numbered: "west" (the U's direction of travel) or "east" (from the entrance end).
ISLANDS = ("joined", "free")
SOUTH_TRAVEL = ("west", "east")


#: The parameters of :func:`layout`, in its order: what names one member of the family.
LAYOUT_PARAMETERS = ("margin_m", "perpendicular_width_m", "island", "south_travel")


@dataclass(frozen=True)
class Member:
    name: str
    margin_m: float
    perpendicular_width_m: float
    island: str
    south_travel: str
    lot: Lot


def layout(margin_m: float = 1.27, perpendicular_width_m: float = 0.65, island: str = "joined",
           south_travel: str = "west") -> Lot:
    """One layout of the family: generate_lot with what the text fixes, then the island and numbering options.

    ``island = "free"`` opens a gap of ``margin_m`` between the island and the
    entrance wall too; ``south_travel = "east"`` numbers slots 8-10 and 11-14
    from the west, the robot driving east along the south aisle.
    """
    if island not in ISLANDS:
        raise ValueError(f"island must be one of {', '.join(ISLANDS)}; got {island!r}")
    if south_travel not in SOUTH_TRAVEL:
        raise ValueError(f"south_travel must be one of {', '.join(SOUTH_TRAVEL)}; got {south_travel!r}")
    raw = generate_lot_dict(0, **FIXED, gap_m=margin_m, end_margin_m=margin_m,
                            perpendicular_width_m=perpendicular_width_m)
    raw["name"] = f"layout_{island}_{south_travel}_{margin_m:g}_{perpendicular_width_m:g}"
    raw["description"] = (f"Table 1 layout family (parking.studies.layouts.layout): island {island}, south aisle "
                          f"numbered {south_travel}ward, margin {margin_m:g} m, slot width {perpendicular_width_m:g} m")
    if island == "free":
        half = raw["boundary"]["half_size_m"] - raw["boundary"]["wall_thickness_m"]
        for wall in raw.get("walls", []):
            x0, y0, x1, y1 = wall["rect_m"]
            if x0 <= -half + 1e-9:
                wall["rect_m"] = [round(-half + margin_m, 6), y0, x1, y1]
    if south_travel == "east":
        by_number = {s["number"]: s for s in raw["slots"]}
        for group in ((8, 9, 10), (11, 12, 13, 14)):
            rects = [by_number[n]["rect_m"] for n in group]
            for n, rect in zip(group, reversed(rects)):
                by_number[n]["rect_m"] = rect
                by_number[n]["travel"] = "east"
    return lot_from_dict(raw)


def family(margins=MARGINS_M, widths=PERPENDICULAR_WIDTHS_M, islands=ISLANDS, south=SOUTH_TRAVEL) -> list[Member]:
    """The layouts of the family that satisfy what the text fixes (checked, not assumed)."""
    out = []
    for island in islands:
        for travel in south:
            for margin in margins:
                for width in widths:
                    try:
                        lot = layout(margin, width, island, travel)
                    except ValueError:      # the rows do not fit 14 slots at this margin and width
                        continue
                    kinds = {s.number: s.kind for s in lot.slots}
                    if kinds != KINDS or lot.camera.resolution_px != 512 or \
                            not math.isclose(lot.camera.m_per_px, 0.01075269):
                        continue
                    name = f"island {island}, south {travel}, margin {margin:g} m, width {width:g} m"
                    out.append(Member(name, margin, width, island, travel, lot))
    if not out:
        raise ValueError("no member of the family satisfies what the paper's text fixes")
    return out


def planned_td(lot: Lot, slot: int, way: str, config: MissionConfig = MissionConfig(),
               occupancy: str = "filling") -> float:
    """Eq. 10 (m) on the planned, smoothed path from the entrance for one pair; NaN when no path is found."""
    grid = cspace(lot, occupied_for(lot, slot, occupancy), config)
    start = lot.start_pose.as_tuple()
    route = plan_route(grid, start, route_goal(lot.slot(slot), way, config.manoeuvre).as_tuple(), config.planner)
    if not route.found:
        return math.nan
    path = np.vstack([np.array(start[:2]), route.smoothed_m[1:]])
    return eq10_path(path, lot.camera.m_per_px)


def planned_tds(lot: Lot, config: MissionConfig = MissionConfig(), ways=("backward", "forward", "parallel")):
    """:func:`planned_td` of every Table 1 pair of the given ways, beside the paper's TD."""
    paper = load_paper_table1().set_index(["slot", "way"]).paper_td_cm
    rows = [dict(slot=n, way=w, f_d_path_m=planned_td(lot, n, w, config), paper_td_cm=float(paper[(n, w)]))
            for n, w in table1_pairs(lot) if w in ways]
    return pd.DataFrame(rows)


def spearman(a, b) -> float:
    a, b = pd.Series(np.asarray(a, float)), pd.Series(np.asarray(b, float))
    keep = a.notna() & b.notna()
    return float(a[keep].rank().corr(b[keep].rank())) if keep.sum() > 2 else math.nan


def fit(members: list[Member], config: MissionConfig = MissionConfig()) -> pd.DataFrame:
    """Score each member on the eight backward TDs only; the first row is the chosen one.

    Score: Spearman's rho of our planned-path TD with the paper's backward TD;
    ties broken by |log(median paper/ours)|, the closeness of the magnitudes.
    """
    rows = []
    for m in members:
        b = planned_tds(m.lot, config, ways=("backward",))
        rows.append(dict(layout=m.name, island=m.island, south_travel=m.south_travel, margin_m=m.margin_m,
                         perpendicular_width_m=m.perpendicular_width_m,
                         backward_rho=spearman(b.f_d_path_m, b.paper_td_cm),
                         median_ratio=float((b.paper_td_cm / b.f_d_path_m).median())))
    scores = pd.DataFrame(rows)
    scores["_tie"] = np.abs(np.log(scores.median_ratio))
    scores = scores.sort_values(["backward_rho", "_tie"], ascending=[False, True], kind="stable")
    return scores.drop(columns="_tie").reset_index(drop=True)


def bootstrap_spearman(a, b, n: int = 2000, seed: int = 0, level: float = 0.95) -> tuple[float, float, float]:
    """Spearman's rho of paired samples and a percentile bootstrap interval (rows resampled with replacement)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) != len(b) or len(a) < 3:
        raise ValueError(f"need at least 3 paired values; got {len(a)} and {len(b)}")
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(n):
        k = rng.integers(0, len(a), len(a))
        r = spearman(a[k], b[k])
        if not math.isnan(r):
            draws.append(r)
    lo, hi = np.quantile(draws, [(1 - level) / 2, (1 + level) / 2])
    return spearman(a, b), float(lo), float(hi)


def held_out(table: pd.DataFrame, layout: str, n: int = 2000, seed: int = 0, td_column: str = "f_d_path_m") -> pd.DataFrame:
    """Rank agreement on the rows a fit on the backward TDs did not see, with 95 % bootstrap intervals.

    ``table`` is :func:`parking.studies.table1.table1`'s output (``td_column``, the
    reading of TD compared, ``tt_min`` and the paper's columns).
    """
    sets = [("TD, forward and parallel (held out)", td_column, "paper_td_cm", table.way != "backward"),
            ("TD, forward (held out)", td_column, "paper_td_cm", table.way == "forward"),
            ("TD, parallel (held out)", td_column, "paper_td_cm", table.way == "parallel"),
            ("TT, all 22 (held out)", "tt_min", "paper_tt_min", table.way.notna()),
            ("TD, backward (fitted on)", td_column, "paper_td_cm", table.way == "backward")]
    rows = []
    for what, ours, theirs, keep in sets:
        sub = table[keep]
        rho, lo, hi = bootstrap_spearman(sub[ours], sub[theirs], n, seed)
        rows.append(dict(layout=layout, rows=what, n=len(sub), spearman_rho=rho, ci_low=lo, ci_high=hi))
    return pd.DataFrame(rows)


def fit_and_test(u_table: pd.DataFrame, config: MissionConfig = MissionConfig(), occupancy: str = "filling",
                 seed: int = 0, td_reading: str = "path", bootstrap: int = 2000, records: list | None = None):
    """The whole procedure: fit the family on the backward TDs, run Table 1 on the chosen layout, test both.

    ``u_table`` is Table 1 on the U (:func:`parking.studies.table1.table1`).
    Returns (the fit's scores, best first; Table 1 on the chosen layout; the
    held-out correlations of both layouts, ``layout`` "u_lot" and "fitted"). Pass ``records`` (a list) to
    also receive the fitted layout's records, with their runs.
    """
    scores = fit(family(), config)
    chosen = scores.iloc[0]
    lot = layout(chosen.margin_m, chosen.perpendicular_width_m, chosen.island, chosen.south_travel)
    column = td_reading_column(td_reading)
    fitted = table1(lot, config, occupancy=occupancy, seed=seed, paper=True,  # a layout fitted to the paper's Table 1
                    records=records)
    held = pd.concat([held_out(u_table, "u_lot", bootstrap, seed, column),
                      held_out(fitted, "fitted", bootstrap, seed, column)], ignore_index=True)
    return scores, fitted, held
