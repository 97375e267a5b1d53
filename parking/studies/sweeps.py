"""Beyond the paper: sweeps over the choices the paper fixes (book chapter "Beyond the paper").

The paper (Section 2) plans with one A* heuristic on 8-connectivity and smooths
with Eq. 6-7's weights 0.1 and 0.65; Section 4 parks each slot one or two ways
with a robot that turns on the spot, and Eq. 10-11 score the parkings. Each
sweep here varies one of those choices and drives every variant:

* :func:`heuristics_records`: heuristic x connectivity (Eq. 3-5, Section 2);
* :func:`smoothing_records`: weight_smooth x weight_data (Eq. 6-7);
* :func:`ways_records`: every (slot, way) pair of Table 1 x minimum turning
  radius, scored by Eq. 10, Eq. 11 and the mechanical energy delivered.

Every row comes from :func:`parking.studies.table1.park_record`, with the
sweep's parameters as labels; a run that raises is an error row and the sweep
carries on. :func:`summary` condenses a sweep's table into one row per
parameter setting, and :func:`claims` checks what the chapter says about it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import pandas as pd

import parking.mission.metrics as metrics
from parking.config import MissionConfig
from parking.errors import SmoothingWarning
from parking.lot.gridmap import PAPER_M_PER_PX
from parking.mission.scenario import table1_pairs
from parking.lot.model import Lot
from parking.lot.topview import render_topview, threshold
from parking.studies.records import RunRecord, to_frame
from parking.studies.table1 import occupied_for, park_record

SWEEPS = ("heuristics", "smoothing", "ways")
#: The slots the book's heuristic and smoothing sweeps drive to: two before the island, one on it, three behind.
BOOK_SLOTS = (1, 4, 7, 8, 11, 14)
#: Columns a run measures whose means the summaries take over the runs that parked only.
PARKED_COLUMNS = ("driven_cm", "tt_min", "f_d_driven_m", "f_t_s", "energy_j")


def _check_sweep(sweep: str) -> None:
    if sweep not in SWEEPS:
        raise ValueError(f"unknown sweep {sweep!r}: choose {', '.join(SWEEPS)}")


def _values(name: str, values) -> list:
    values = list(values)
    if not values:
        raise ValueError(f"{name}: give at least one value")
    return values


def way_of(lot: Lot, number: int) -> str:
    """The way the heuristic and smoothing sweeps park ``number``: forward when perpendicular, else parallel."""
    return "forward" if lot.slot(number).kind == "perpendicular" else "parallel"


def _slot_list(lot: Lot, slots) -> list[int]:
    slots = list(_values("slots", slots))
    lot.slot_numbers(slots, "slots")
    return [int(n) for n in slots]


def heuristics_records(lot: Lot, slots=BOOK_SLOTS, heuristics=("manhattan", "diagonal", "euclidean", "chebyshev",
                       "zero"), connectivities=(4, 8), seed: int = 0,
                       base: MissionConfig = MissionConfig()) -> list[RunRecord]:
    """Every heuristic on every connectivity (Section 2, Eq. 3-5), each slot parked from the entrance.

    The lot fills up as in Table 1 (slots below the target hold cars).
    Labels: ``heuristic``, ``connectivity``.
    """
    slots = _slot_list(lot, slots)
    records = []
    for h in _values("heuristics", heuristics):
        for c in _values("connectivities", connectivities):
            config = replace(base, planner=replace(base.planner, heuristic=h, connectivity=int(c)))
            for n in slots:
                records.append(park_record(lot, n, way_of(lot, n), occupied_for(lot, n, "filling"), config, seed,
                                           heuristic=h, connectivity=c))
    return records


def geometry(lot: Lot):
    """A ``measure(run)``: the smoothed path's shape and its clearance from the camera's (not inflated) obstacles."""
    grids = {}

    def measure(run) -> dict:
        key = tuple(run.occupied)
        if key not in grids:
            grids[key] = threshold(render_topview(lot, occupied=list(key)), m_per_px=lot.camera.m_per_px,
                                   offset_m=lot.camera.offset_m)
        grid = grids[key]
        path = run.plan.smoothed_m
        kappa = metrics.curvature_per_m(path)
        report = run.plan.smoothed
        return dict(smoothed_length_cm=100 * metrics.path_length_m(path),
                    mean_curvature_per_m=float(kappa.mean()) if len(kappa) else 0.0,
                    max_curvature_per_m=float(kappa.max()) if len(kappa) else 0.0,
                    min_clearance_cm=100 * float(grid.clearance_m(grid.to_pixel(path)).min()),
                    smoother_converged=bool(report.converged),
                    pinned_share=report.pinned / max(len(report.path) - 2, 1))

    return measure


def smoothing_records(lot: Lot, slots=BOOK_SLOTS, weight_smooth_values=(0.0, 0.1, 0.3, 0.5, 0.65, 0.8, 0.9),
                      weight_data_values=(0.05, 0.1, 0.3, 0.5), seed: int = 0,
                      base: MissionConfig = MissionConfig()) -> list[RunRecord]:
    """Every pair of Eq. 6-7 weights, each slot parked from the entrance, with the path's :func:`geometry`.

    Labels: ``weight_smooth``, ``weight_data``.
    """
    slots = _slot_list(lot, slots)
    measure = geometry(lot)
    records = []
    with warnings.catch_warnings():
        # The sweep goes past the weights at which the smoother diverges on purpose and records it
        # (``smoother_converged``): the planner's warning would only repeat that column.
        warnings.simplefilter("ignore", SmoothingWarning)
        for ws in _values("weight_smooth_values", weight_smooth_values):
            for wd in _values("weight_data_values", weight_data_values):
                config = replace(base, planner=replace(base.planner, weight_smooth=ws, weight_data=wd))
                for n in slots:
                    records.append(park_record(lot, n, way_of(lot, n), occupied_for(lot, n, "filling"), config,
                                               seed, measure=measure, weight_smooth=ws, weight_data=wd))
    return records


def ways_records(lot: Lot, turn_radii_m=(0.0, 0.5), seed: int = 0, base: MissionConfig = MissionConfig(),
                 slots=None) -> list[RunRecord]:
    """Every (slot, way) pair of Table 1 (Section 4) for each minimum turning radius; label ``min_turn_radius_m``."""
    pairs = [(n, w) for n, w in table1_pairs(lot) if slots is None or n in set(_slot_list(lot, slots))]
    records = []
    for radius in _values("turn_radii_m", turn_radii_m):
        config = replace(base, manoeuvre=replace(base.manoeuvre, min_turn_radius_m=radius))
        for n, way in pairs:
            records.append(park_record(lot, n, way, occupied_for(lot, n, "filling"), config, seed,
                                       min_turn_radius_m=radius))
    return records


def sweep_frame(sweep: str, lot: Lot, slots=BOOK_SLOTS, heuristics=None, connectivities=None,
                weight_smooth_values=None, weight_data_values=None, turn_radii_m=None, seed: int = 0,
                records: list | None = None) -> pd.DataFrame:
    """The raw table of one sweep (one row per run); pass ``records`` (a list) to also receive the records."""
    _check_sweep(sweep)
    given = lambda **kw: {k: v for k, v in kw.items() if v is not None}  # noqa: E731
    if sweep == "heuristics":
        found = heuristics_records(lot, slots, seed=seed, **given(heuristics=heuristics,
                                                                   connectivities=connectivities))
    elif sweep == "smoothing":
        found = smoothing_records(lot, slots, seed=seed, **given(weight_smooth_values=weight_smooth_values,
                                                                  weight_data_values=weight_data_values))
    else:
        found = ways_records(lot, seed=seed, **given(turn_radii_m=turn_radii_m))
    if records is not None:
        records.extend(found)
    return to_frame(found)


def parked(table: pd.DataFrame) -> pd.Series:
    """Which runs parked (a run that raised did not)."""
    return table.success.fillna(False).astype(bool)


def with_parked_columns(table: pd.DataFrame) -> pd.DataFrame:
    """The table with ``<column>_parked`` copies that are NaN where the run did not park (a partial drive)."""
    table = table.copy()
    ok = parked(table)
    for column in PARKED_COLUMNS:
        if column in table:
            table[column + "_parked"] = table[column].where(ok)
    return table


def failed_slots(table: pd.DataFrame, summary: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """The summary with a column naming, per row, the slots whose run did not park (the reasons are in ``table``)."""
    names = {k: ",".join(str(int(n)) for n in g.slot[~parked(g)]) for k, g in table.groupby(keys)}
    summary = summary.copy()
    summary["failed_slots"] = [names[k if len(keys) > 1 else k[0]] for k in summary[keys].itertuples(index=False)]
    return summary


def excess_path_pct(table: pd.DataFrame) -> pd.Series:
    """Each run's A* path length over Dijkstra's (heuristic "zero") on the same connectivity and slot, in per cent."""
    optimal = table[table.heuristic == "zero"].set_index(["connectivity", "slot"]).astar_length_cm.to_dict()
    return pd.Series([100 * (r.astar_length_cm / optimal[(r.connectivity, r.slot)] - 1)
                      if (r.connectivity, r.slot) in optimal else math.nan for r in table.itertuples()],
                     index=table.index, dtype=float)


def heuristics_summary(table: pd.DataFrame) -> pd.DataFrame:
    """One row per heuristic and connectivity: runs, successes, median PGT, mean effort, path, TD, TT, excess."""
    table = with_parked_columns(table)
    keys = ["heuristic", "connectivity"]
    summary = (table.groupby(keys, sort=False)
               .agg(runs=("slot", "size"), succeeded=("success", "sum"), median_pgt_ms=("pgt_ms", "median"),
                    mean_expanded=("expanded", "mean"), mean_path_cm=("astar_length_cm", "mean"),
                    mean_driven_cm=("driven_cm_parked", "mean"), mean_tt_min=("tt_min_parked", "mean"))
               .reset_index())
    table["excess_path_pct"] = excess_path_pct(table)
    summary["max_excess_path_pct"] = table.groupby(keys, sort=False).excess_path_pct.max().values
    return failed_slots(table, summary, keys)


def smoothing_summary(table: pd.DataFrame) -> pd.DataFrame:
    """One row per pair of weights: successes, contacts, divergence (omega = w_data + 2 w_smooth), shape, TT."""
    table = with_parked_columns(table)
    keys = ["weight_smooth", "weight_data"]
    summary = (table.groupby(keys)
               .agg(runs=("slot", "size"), succeeded=("success", "sum"), contacts=("contacts", "sum"),
                    runs_diverged=("smoother_converged", lambda ok: int((~ok.astype(bool)).sum())),
                    max_pinned_share=("pinned_share", "max"),
                    mean_smoothed_length_cm=("smoothed_length_cm", "mean"),
                    mean_astar_length_cm=("astar_length_cm", "mean"),
                    max_curvature_per_m=("max_curvature_per_m", "max"),
                    min_clearance_cm=("min_clearance_cm", "min"), mean_tt_min=("tt_min_parked", "mean"))
               .reset_index())
    # Gauss-Seidel sweeps are SOR with relaxation factor weight_data + 2 weight_smooth: they converge below 2.
    summary.insert(2, "omega", summary.weight_data + 2 * summary.weight_smooth)
    return failed_slots(table, summary, keys)


def ways_summary(table: pd.DataFrame) -> pd.DataFrame:
    """One row per turning radius and way: successes, contacts, and over the parked runs TD, F_D, F_t, TT, energy."""
    table = with_parked_columns(table)
    keys = ["min_turn_radius_m", "way"]
    summary = (table.groupby(keys)
               .agg(runs=("slot", "size"), succeeded=("success", "sum"), contacts=("contacts", "sum"),
                    mean_driven_cm=("driven_cm_parked", "mean"), mean_f_d_driven_m=("f_d_driven_m_parked", "mean"),
                    mean_f_t_s=("f_t_s_parked", "mean"), mean_tt_min=("tt_min_parked", "mean"),
                    mean_energy_j=("energy_j_parked", "mean"))
               .reset_index())
    return failed_slots(table, summary, keys)


def summary(sweep: str, table: pd.DataFrame) -> pd.DataFrame:
    """The sweep's summary table (see :func:`heuristics_summary`, :func:`smoothing_summary`, :func:`ways_summary`)."""
    _check_sweep(sweep)
    return {"heuristics": heuristics_summary, "smoothing": smoothing_summary, "ways": ways_summary}[sweep](table)


# --- what the chapter says -------------------------------------------------------------------------------------

def _claims(rows) -> pd.DataFrame:
    return pd.DataFrame([dict(claim=c, holds=bool(h)) for c, h in rows])


def _only_sonar_failures(table: pd.DataFrame) -> bool:
    causes = table.failure[~parked(table)].fillna("")
    return bool(causes.str.startswith("emergency stop").all())


def heuristics_claims(table: pd.DataFrame, summary: pd.DataFrame) -> pd.DataFrame:
    """What "Beyond the paper" says about the heuristic sweep, each claim checked on these tables."""
    rows = [("every run of this sweep that fails was stopped by the sonar", _only_sonar_failures(table)),
            ("every heuristic finds an optimal path on these queries, Manhattan on 8 included",
             (summary.max_excess_path_pct.abs() < 1e-9).all())]
    for c, sub in summary.groupby("connectivity"):
        ok = table[(table.connectivity == c) & parked(table)]
        spread = ok.groupby("slot").driven_cm.agg(lambda td: td.max() - td.min())
        by = sub.set_index("heuristic").mean_expanded
        rows += [(f"{c}-connected: equal path lengths", sub.mean_path_cm.max() - sub.mean_path_cm.min() < 1e-6),
                 (f"{c}-connected: the driven distance still differs between heuristics", (spread > 1).any()),
                 (f"{c}-connected: Dijkstra expands the most and Manhattan the fewest",
                  by.idxmax() == "zero" and by.idxmin() == "manhattan"),
                 (f"{c}-connected: Eq. 4 as printed expands more than octile", by["chebyshev"] > by["diagonal"])]
    lengths = summary.groupby("connectivity").mean_path_cm.mean()
    rows.append(("the 4-connected paths are longer", lengths[4] > lengths[8]))
    return _claims(rows)


def smoothing_claims(table: pd.DataFrame, summary: pd.DataFrame, inflation_cm: float,
                     cell_cm: float = 100 * PAPER_M_PER_PX) -> pd.DataFrame:
    """What "Beyond the paper" says about the smoothing sweep, each claim checked on these tables."""
    smoothing_on = summary.weight_smooth > 0
    diverging = summary.omega >= 2
    unsmoothed = (summary.mean_smoothed_length_cm - summary.mean_astar_length_cm).abs() < 1e-6
    # The forward paths end inside the slot, so even those to slots 1 and 4 bend and none escapes divergence.
    none_escapes = all(not table.smoother_converged[(table.weight_smooth == p.weight_smooth)
                                                    & (table.weight_data == p.weight_data)].astype(bool).any()
                       for p in summary[diverging & smoothing_on].itertuples())
    raw_kappa = summary[~smoothing_on].max_curvature_per_m.max()
    first = summary[summary.weight_smooth == summary.weight_smooth[smoothing_on].min()]
    complete = summary[summary.succeeded == summary.runs]
    corner = summary[(summary.weight_smooth == summary.weight_smooth.max())
                     & (summary.weight_data == summary.weight_data.min())].iloc[0]
    paper = summary[(summary.weight_smooth == 0.65) & (summary.weight_data == 0.1)].max_pinned_share.iloc[0]
    return _claims([
        ("every run of this sweep that fails was stopped by the sonar", _only_sonar_failures(table)),
        ("no run of this sweep touches a wall or a car", table.contacts.sum() == 0),
        ("the smoother diverges exactly when weight_data + 2 weight_smooth >= 2",
         ((summary.runs_diverged > 0) == (diverging & smoothing_on)).all()),
        ("those pairs (and weight_smooth 0) keep the A* path, and every other pair shortens it",
         (unsmoothed == (diverging | ~smoothing_on)).all()),
        ("no path comes closer to paint or walls than the inflation radius, to within a cell",
         (summary.min_clearance_cm >= inflation_cm - cell_cm).all()),
        ("every run of those pairs diverges, the paths to slots 1 and 4 included (they bend into the slot)",
         none_escapes),
        ("the sharpest turn first falls", (first.max_curvature_per_m < raw_kappa).all()),
        ("the mean TT hardly changes among the pairs whose runs all park",
         complete.mean_tt_min.max() - complete.mean_tt_min.min() < 0.02 * complete.mean_tt_min.mean()),
        ("the strongest converging pair still leaves the A* path's sharpest turn",
         corner.omega < 2 and corner.runs_diverged == 0 and abs(corner.max_curvature_per_m - raw_kappa) < 1e-6),
        ("that pair pins more points than the paper's", corner.max_pinned_share > paper),
    ])


def ways_claims(table: pd.DataFrame) -> pd.DataFrame:
    """What "Beyond the paper" says about the ways sweep, each claim checked on this table."""
    at = {(r.min_turn_radius_m, r.slot, r.way): r for r in table.itertuples()}
    spot = table[table.min_turn_radius_m == 0]
    ok = table[parked(table)]
    perpendicular = sorted(table[table.way == "backward"].slot.unique())
    north = [n for n in perpendicular if n <= 4]
    south = [n for n in perpendicular if n >= 11]
    # On the spot the forward path ends inside the slot (ManoeuvreConfig.forward_path = "into_slot"): forward
    # parking cuts the corner into the slot and turns while it drives; backward drives to the mouth, turns there
    # and reverses straight in.
    shorter = all(getattr(at[0.0, n, "forward"], c) < getattr(at[0.0, n, "backward"], c)
                  for n in perpendicular for c in ("driven_cm", "f_d_driven_m", "f_t_s"))
    energy_north = [at[0.0, n, "backward"].energy_j for n in north]
    f_d_north = [at[0.0, n, "backward"].f_d_driven_m for n in north]
    rows = [
        ("every parking succeeds at R = 0", spot.success.all() and spot.contacts.sum() == 0),
        ("a run that parks gives back about all the energy it was given",
         ((ok.energy_j - ok.braking_j).abs() < 0.05 * ok.energy_j).all()),
        ("on the spot forward parking drives less than backward, with the smaller F_D and F_t, at every slot",
         shorter),
        ("along the north row forward parking takes more energy than backward",
         all(at[0.0, n, "forward"].energy_j > at[0.0, n, "backward"].energy_j for n in north)),
        ("along the north row backward parking's F_D rises while its energy stays the same",
         max(energy_north) - min(energy_north) < 0.05 * min(energy_north)
         and all(b > a for a, b in zip(f_d_north, f_d_north[1:]))),
        ("the parkings behind the island take more energy than those of the north row, either way",
         all(min(at[0.0, n, w].energy_j for n in south) > max(at[0.0, n, w].energy_j for n in north)
             for w in ("forward", "backward"))),
    ]
    car = sorted(r for r in table.min_turn_radius_m.unique() if r > 0)
    if car:
        R = car[0]
        both = [n for n in perpendicular if at[R, n, "backward"].success and at[R, n, "forward"].success]
        rows += [
            ("a car-like radius costs some parkings",
             not table[table.min_turn_radius_m == R].success.astype(bool).all()),
            ("with a radius backward parking drives further",
             bool(both) and all(at[R, n, "backward"].driven_cm > at[R, n, "forward"].driven_cm for n in both)),
            ("with a radius backward's F_D and F_t are the larger",
             all(at[R, n, "backward"].f_d_driven_m > at[R, n, "forward"].f_d_driven_m
                 and at[R, n, "backward"].f_t_s > at[R, n, "forward"].f_t_s for n in both)),
            ("with a radius the north-row parkings park with less energy than on the spot",
             all(at[R, n, w].success and at[R, n, w].energy_j < at[0.0, n, w].energy_j
                 for n in north for w in ("forward", "backward"))),
        ]
    return _claims(rows)


def claims(sweep: str, table: pd.DataFrame, summary: pd.DataFrame,
           config: MissionConfig = MissionConfig()) -> pd.DataFrame:
    """What the chapter says about ``sweep``'s book run: one row per claim, ``holds`` True or False."""
    _check_sweep(sweep)
    if sweep == "heuristics":
        return heuristics_claims(table, summary)
    if sweep == "smoothing":
        return smoothing_claims(table, summary, 100 * config.planner.inflation_radius_m(config.robot))
    return ways_claims(table)


__all__ = ["BOOK_SLOTS", "SWEEPS", "claims", "excess_path_pct", "failed_slots", "geometry", "heuristics_claims",
           "heuristics_records", "heuristics_summary", "parked", "smoothing_claims",
           "smoothing_records", "smoothing_summary", "summary", "sweep_frame", "way_of", "ways_claims",
           "ways_records", "ways_summary", "with_parked_columns"]
