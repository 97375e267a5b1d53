"""Beyond the paper: other lots. The mission of Section 3.2 on lots from :mod:`parking.lot.generate`.

The paper parks in one lot. This study parks on many generated lots of the
same kind (perpendicular and parallel slots, walls, islands, one entrance;
4 to 12 m across, 6 to 40 slots, each with its own camera at Eq. 8's scale)
and measures what Table 1 measures (Section 3.3): success, contacts, slot-line
crossings, final errors, TD and TT, here per metre of the planned path so that
lots of different sizes compare, and PGT.

Each parking starts at the lot's entrance with a car in every other slot (the
lot full but for the target, the hardest case for contacts), unless
``occupied="none"``. :func:`failure_mode` names why a run failed, from what the
mission reported.

The planner's clearance (``PlannerConfig.clearance_m``, the margin added to the
swing radius when obstacles are grown) is a column of every row: the paper's
lot is parked with 3 cm, and the book compares that with :data:`SONAR_CLEARANCE_M`
on the generated lots, where paths can run onto a bare wall at an angle and the
sonar's hold (Section 3.2's Pioneer has sonars; :class:`parking.config.SafetyConfig`)
stops a robot that the 3 cm margin leaves too close.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from parking.config import SONAR_CLEARANCE_M, MissionConfig  # noqa: F401 - SONAR_CLEARANCE_M: the book names it here
from parking.lot.generate import describe, generate_lot
from parking.mission.scenario import park
from parking.studies.records import RunRecord, to_frame

OCCUPANCY = ("others", "none")
# SONAR_CLEARANCE_M, the planner clearance that keeps a robot on its path out of the sonar's stopping reach
# (measured in the book), is declared in parking.config, where the mission's sonar-stop message finds it too.
#: Failure modes, in the order a run is tested for them (the first that applies names it).
FAILURE_MODES = ("raised", "no path", "sonar stop on the route", "sonar stop in the manoeuvre", "contact",
                 "timed out", "not in the slot")


def lot_pairs(lot) -> list[tuple[int, str]]:
    """Every (slot, way) the lot allows, in slot order: forward and backward, or parallel."""
    return [(s.number, way) for s in lot.slots for way in s.ways_of_parking]


def sample_pairs(lot, count: int | None, seed: int) -> list[tuple[int, str]]:
    """``count`` of the lot's (slot, way) pairs drawn without replacement (all of them for ``None``), in slot order."""
    pairs = lot_pairs(lot)
    if count is None or count >= len(pairs):
        return pairs
    rng = np.random.default_rng([int(seed), 11])
    keep = sorted(rng.choice(len(pairs), size=count, replace=False))
    return [pairs[i] for i in keep]


def lot_labels(seed: int, lot) -> dict:
    """The lot's columns in every row: its seed and what it is (size, slots, density, camera)."""
    d = describe(lot)
    return {"lot_seed": int(seed), "size_m": d["size_m"], "n_slots": d["slots"], "islands": d["islands"],
            "slots_per_10m2": d["slots_per_10m2"], "resolution_px": d["resolution_px"]}


def _per_metre(run) -> dict:
    path_m = run.plan.astar_length_m
    ok = np.isfinite(path_m) and path_m > 0
    return {"driven_per_astar_length": (run.metrics.driven_cm / 100 / path_m) if ok else np.nan,
            "tt_s_per_path_m": (run.metrics.tt_min * 60 / path_m) if ok else np.nan}


def generated_lot_record(lot, seed: int, slot: int, way: str, occupied: str = "others",
                config: MissionConfig = MissionConfig()) -> RunRecord:
    """Park ``slot`` ``way`` on generated lot ``seed``; a run that raises is recorded, never raised."""
    labels = lot_labels(seed, lot)
    labels["kind"] = lot.slot(slot).kind
    labels["clearance_m"] = config.planner.clearance_m
    cars = [s.number for s in lot.slots if s.number != slot] if occupied == "others" else []
    try:
        run = park(lot, slot, way, occupied=cars, config=config)
    except (ValueError, RuntimeError) as exc:
        return RunRecord.from_error(slot, way, exc, **labels)
    return RunRecord.from_run(run, measure=_per_metre, **labels)


def generalisation_records(seeds, pairs_per_lot: int | None = None, occupied: str = "others",
                           config: MissionConfig = MissionConfig(), keep_runs: bool = False) -> list[RunRecord]:
    """Park on every lot of ``seeds``: every (slot, way) pair, or ``pairs_per_lot`` of them drawn per lot.

    A record keeps its run (trajectory and all, for drawing) only when the run
    failed, unless ``keep_runs``: the full study has thousands of runs.
    """
    if occupied not in OCCUPANCY:
        raise ValueError(f"occupied must be one of {', '.join(OCCUPANCY)}; got {occupied!r}")
    if pairs_per_lot is not None and (isinstance(pairs_per_lot, bool) or int(pairs_per_lot) < 1):
        raise ValueError(f"pairs_per_lot must be a whole number >= 1 or None (every pair); got {pairs_per_lot!r}")
    records = []
    for seed in seeds:
        lot = generate_lot(int(seed))
        for slot, way in sample_pairs(lot, pairs_per_lot, seed):
            record = generated_lot_record(lot, seed, slot, way, occupied, config)
            if record.success and not keep_runs:
                record.run = None
            records.append(record)
    return records


def failure_mode(row) -> str:
    """Why a run failed, one of :data:`FAILURE_MODES` ("" when it parked), from its failure text and counts."""
    if row.get("success") is True or row.get("success") == 1:
        return ""
    failure, error = str(row.get("failure") or ""), str(row.get("error") or "")
    if error and error != "nan":
        return "raised"
    if failure.startswith("no path"):
        return "no path"
    if "emergency stop in segment 0" in failure:
        return "sonar stop on the route"
    if "emergency stop" in failure:
        return "sonar stop in the manoeuvre"
    if "contact" in failure:
        return "contact"
    if "did not finish" in failure:
        return "timed out"
    return "not in the slot"


def stopped_near(lot, failure: str) -> str:
    """For a sonar stop, the kind of wall nearest the robot where it stopped: "island" or "outer" ("" otherwise)."""
    import re

    m = re.search(r"sonar: .* at \((-?[\d.]+), (-?[\d.]+)\) m", failure or "")
    if not m:
        return ""
    x, y = float(m.group(1)), float(m.group(2))
    gaps = []
    for w in lot.walls:
        (x0, y0), (x1, y1) = w.min(axis=0), w.max(axis=0)
        gaps.append(np.hypot(max(x0 - x, 0.0, x - x1), max(y0 - y, 0.0, y - y1)))
    return "island" if int(np.argmin(gaps)) >= 5 else "outer"  # the outer walls are lot.walls[:5]


def frame(records) -> pd.DataFrame:
    """The records as a table, with ``failure_mode`` and, for sonar stops, ``stopped_near`` columns."""
    out = to_frame(records)
    out["failure_mode"] = [failure_mode(r) for r in out.to_dict("records")]
    lots = {}
    near = []
    for row in out.to_dict("records"):
        if "sonar" in row["failure_mode"]:
            seed = int(row["lot_seed"])
            lot = lots.setdefault(seed, generate_lot(seed))
            near.append(stopped_near(lot, row["failure"]))
        else:
            near.append("")
    out["stopped_near"] = near
    return out


def summary(table: pd.DataFrame, by=None) -> pd.DataFrame:
    """Success and what Table 1 measures, per group of ``by`` (column name(s); None: one row for all).

    Means are over the runs that parked (TD and TT per metre of planned path,
    final errors); contacts and line crossings are totals over every run.
    """
    groups = [("all", table)] if by is None else list(table.groupby(by, observed=True))
    rows = []
    for key, g in groups:
        ok = g[g["success"] == True]  # noqa: E712 - a boolean column, possibly object-typed
        row = {} if by is None else dict(zip([by] if isinstance(by, str) else by,
                                              key if isinstance(key, tuple) else (key,)))
        row.update({
            "lots": int(g["lot_seed"].nunique()), "runs": len(g), "parked": len(ok),
            "success_pct": round(100 * len(ok) / len(g), 2) if len(g) else np.nan,
            "contacts": int(g.get("contacts", pd.Series(dtype=float)).fillna(0).sum()),
            "line_crossings": int(g.get("line_crossings", pd.Series(dtype=float)).fillna(0).sum()),
            "position_error_cm": round(100 * ok["final_position_error_m"].mean(), 2) if len(ok) else np.nan,
            "heading_error_deg": round(ok["final_heading_error_deg"].mean(), 2) if len(ok) else np.nan,
            "driven_per_astar_length": round(ok["driven_per_astar_length"].mean(), 3) if len(ok) else np.nan,
            "tt_s_per_path_m": round(ok["tt_s_per_path_m"].mean(), 2) if len(ok) else np.nan,
            "pgt_ms_median": round(ok["pgt_ms"].median(), 1) if len(ok) else np.nan,
        })
        rows.append(row)
    return pd.DataFrame(rows)


def failures(table: pd.DataFrame) -> pd.DataFrame:
    """One row per failure mode: how many runs, on how many lots, and an example (lot seed, slot, way)."""
    bad = table[table["failure_mode"] != ""]
    rows = []
    for mode in FAILURE_MODES:
        g = bad[bad["failure_mode"] == mode]
        if len(g):
            first = g.iloc[0]
            rows.append({"failure_mode": mode, "runs": len(g), "lots": int(g["lot_seed"].nunique()),
                         "example": f"lot {int(first.lot_seed)}, slot {int(first.slot)} {first.way}",
                         "first_reason": str(first.failure or first.get("error", ""))[:120]})
    return pd.DataFrame(rows, columns=["failure_mode", "runs", "lots", "example", "first_reason"])


def bins(table: pd.DataFrame) -> pd.DataFrame:
    """The table with size and density bins, for the success-against plots."""
    out = table.copy()
    out["size_bin"] = pd.cut(out["size_m"], [3.9, 6, 8, 10, 12.1], labels=["4-6 m", "6-8 m", "8-10 m", "10-12 m"])
    out["density_bin"] = pd.cut(out["slots_per_10m2"], [0, 1.5, 3, 4.5, 10],
                                labels=["< 1.5", "1.5-3", "3-4.5", "> 4.5"])
    return out
