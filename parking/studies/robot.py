"""The robot chapter's experiments: the Pioneer 3-DX under PID control (Section 3.2 of the paper)
and Table 1's 22 parkings (Section 4).

Every parking here has every other slot occupied (the hardest case for the
manoeuvres) and is recorded as a :class:`~parking.studies.records.RunRecord`,
whose ``run`` the notebook draws.

* :func:`scenarios_table`: the slot rays and the paper's scenarios 1 and 2 (Section 4), and a full lot.
* :func:`tuning`: a sweep of the heading loop's gains on a few parkings, with
  the turn on the spot before a forward parking as a step response (:func:`turn_response`).
* :func:`parkings`: the 22 (slot, way) pairs of Table 1, repeated to check
  determinism and to time the simulation; :func:`beside_paper`,
  :func:`td_vs_paper` and :func:`td_correlation` compare their TD and TT readings with the paper's.
* :func:`car_like`: the same parkings with a minimum turning radius, :func:`radius_tables` their tables.
* :func:`timestep`: the same parkings at a finer physics step.
* :func:`speed_table`: the real-time factor of the simulation.
* :func:`headline`: the chapter's headline numbers.
"""

from __future__ import annotations

import dataclasses
import math
import os
import platform
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pymunk
from scipy.stats import spearmanr

from parking.config import MissionConfig
from parking.geometry import wrap_angle
from parking.mission.scenario import ParkingRun, park, table1_pairs
from parking.plotting import cross_track_m
from parking.sim.route import Drive, Turn
from parking.lot.model import WAYS, Lot
from parking.studies.records import RunRecord
from parking.studies.scenarios import scenario_record
from parking.studies.table1 import load_paper_table1, occupied_for


def park_others(lot: Lot, slot: int, way: str, config: MissionConfig = MissionConfig(), seed: int = 0, measure=None,
          **labels) -> RunRecord:
    """One parking with every other slot occupied, as a record (a run that raises stops the study)."""
    run = park(lot, slot, way, occupied=occupied_for(lot, slot, "others"), seed=seed, config=config)
    return RunRecord.from_run(run, measure, **labels)


def with_gains(config: MissionConfig, kp: float, kd: float) -> MissionConfig:
    """``config`` with the heading loop's kp and kd replaced."""
    heading = dataclasses.replace(config.control.heading, kp=kp, kd=kd)
    return dataclasses.replace(config, control=dataclasses.replace(config.control, heading=heading))


def with_radius(config: MissionConfig, radius_m: float) -> MissionConfig:
    """``config`` with a minimum turning radius (0: the robot turns on the spot)."""
    return dataclasses.replace(config, manoeuvre=dataclasses.replace(config.manoeuvre, min_turn_radius_m=radius_m))


def with_dt(config: MissionConfig, dt_s: float) -> MissionConfig:
    """``config`` with another physics step (the controller keeps its rate)."""
    return dataclasses.replace(config, sim=dataclasses.replace(config.sim, dt_s=dt_s))


def tracking(run: ParkingRun) -> dict:
    """How closely the robot drove its route, in metres.

    ``path_max_m`` and ``path_rms_m``: the largest and the root-mean-square
    distance of the driven positions from the smoothed plan while following it
    (NaN if the run never followed it); ``manoeuvre_max_m``: the largest
    distance from the manoeuvre's drives.
    """
    tr = run.trajectory
    on_path = tr[tr.segment == 0][["x_m", "y_m"]].to_numpy()
    d = cross_track_m(on_path, run.plan.smoothed_m) if len(on_path) else np.array([math.nan])
    manoeuvre = 0.0
    for i, seg in enumerate(run.manoeuvre.segments, start=1):
        pts = tr[tr.segment == i][["x_m", "y_m"]].to_numpy()
        if isinstance(seg, Drive) and len(pts):
            manoeuvre = max(manoeuvre, float(cross_track_m(pts, seg.points).max()))
    return {"path_max_m": float(d.max()), "path_rms_m": float(np.sqrt(np.mean(d ** 2))),
            "manoeuvre_max_m": manoeuvre}


@dataclass
class TurnResponse:
    """The first turn on the spot of a run: time since it began (s), heading error (deg), turn rate (rad/s)."""

    t_s: np.ndarray
    error_deg: np.ndarray
    omega_rad_s: np.ndarray
    name: str

    @property
    def overshoot_deg(self) -> float:
        """How far the heading went past the commanded one (0 if it never crossed it)."""
        err = self.error_deg
        return float(max(0.0, -err.min() if err[0] > 0 else err.max()))


def turn_response(run: ParkingRun) -> TurnResponse:
    """The step response of the heading loop: the run's first :class:`~parking.sim.route.Turn`."""
    found = [(i, s) for i, s in enumerate(run.manoeuvre.segments, start=1) if isinstance(s, Turn)]
    if not found:
        raise ValueError(f"slot {run.slot} {run.way}: the manoeuvre has no turn on the spot")
    k, seg = found[0]
    tr = run.trajectory[run.trajectory.segment == k]
    err = np.degrees([wrap_angle(seg.heading_rad - theta) for theta in tr.theta_rad])
    return TurnResponse((tr.t_s - tr.t_s.iloc[0]).to_numpy(), err, tr.omega_rad_s.to_numpy(), seg.name)


def damping_ratio(kp: float, kd: float, speed_m_s: float, lookahead_m: float) -> float:
    """Damping ratio of (1 + kd) y'' + (kp + kd v/L) y' + (kp v/L) y = 0, the linearised look-ahead follower."""
    a = speed_m_s / lookahead_m
    return (kp + kd * a) / (2 * math.sqrt(kp * a * (1 + kd)))


# ---------------------------------------------------------------- the slot rays and scenarios 1 and 2

def scenarios_table(lot: Lot, scenario_free: dict, config: MissionConfig = MissionConfig(),
                    seed: int = 0) -> pd.DataFrame:
    """The paper's scenarios: cars in every slot but the free ones; the mission reads the rays and parks.

    ``scenario_free`` maps a scenario's name to its free slots (an empty list: a full lot).
    """
    rows = []
    for name, free in scenario_free.items():
        rec = scenario_record(lot, free, config=config, seed=seed, name=name)
        if rec.error:
            raise RuntimeError(f"{name}: {rec.error}")
        rows.append({
            "scenario": name, "free slots": " ".join(map(str, free)) or "none",
            "rays report free": " ".join(map(str, rec.labels["sensed_free"])) or "none",
            "chosen slot": rec.slot if rec.slot is not None else "– (lot full)", "way of parking": rec.way or "–",
            "success": rec.run.success if rec.run else "–",
            "distance driven (cm)": round(rec.metrics.driven_cm, 1) if rec.run else "–",
            "TT (min)": round(rec.metrics.tt_min, 3) if rec.run else "–",
        })
    return pd.DataFrame(rows)


# ---------------------------------------------------------------- tuning the heading loop

@dataclass
class Tuning:
    """The sweep of the heading gains: one record per (kp, kd, parking), and its tables."""

    records: list
    runs: pd.DataFrame            # one row per run
    summary: pd.DataFrame         # one row per pair of gains, worst case over the parkings
    turn_parking: tuple           # the parking whose first turn is the step response

    def run(self, kp: float, kd: float, slot: int, way: str) -> ParkingRun:
        return next(r.run for r in self.records
                    if (r.labels["kp"], r.labels["kd"], r.slot, r.way) == (kp, kd, slot, way))

    def turn(self, kp: float, kd: float) -> TurnResponse:
        return turn_response(self.run(kp, kd, *self.turn_parking))


def tuning(lot: Lot, parkings, kp_values, kd_values, config: MissionConfig = MissionConfig(),
           seed: int = 0) -> Tuning:
    """Drive each of ``parkings`` ((slot, way) pairs) for every pair of heading gains (Section 3.2's PID).

    The summary marks ``config``'s own gains ("default") and the pair with the
    smallest worst-case cross-track error on the path among those that park
    every run without contact ("best tracking"); the turn columns are the first
    turn on the spot of the first forward parking.
    """
    parkings = [(int(s), str(w)) for s, w in parkings]
    forward = [p for p in parkings if p[1] == "forward"]
    if not forward:
        raise ValueError("tuning needs a forward parking among the parkings: its turn is the step response")
    if not kp_values or not kd_values:
        raise ValueError("tuning needs at least one kp and one kd")
    records = [park_others(lot, slot, way, with_gains(config, kp, kd), seed, tracking, kp=kp, kd=kd)
               for kp in kp_values for kd in kd_values for slot, way in parkings]
    runs = pd.DataFrame([{
        "kp": r.labels["kp"], "kd": r.labels["kd"], "parking": f"{r.slot} {r.way}", "success": r.success,
        "contacts": r.metrics.contacts,
        "max cross-track on the path (cm)": round(100 * r.measured["path_max_m"], 2),
        "RMS cross-track on the path (cm)": round(100 * r.measured["path_rms_m"], 2),
        "max cross-track in the manoeuvre (cm)": round(100 * r.measured["manoeuvre_max_m"], 2),
        "TT (s)": round(60 * r.metrics.tt_min, 2),
        "final position error (cm)": round(100 * r.metrics.final_position_error_m, 2),
    } for r in records])
    result = Tuning(records, runs, pd.DataFrame(), forward[0])
    heading, v, lookahead = config.control.heading, config.control.cruise_speed_m_s, config.control.lookahead_m
    rows = []
    for kp in kp_values:
        for kd in kd_values:
            part = runs[(runs.kp == kp) & (runs.kd == kd)]
            turn = result.turn(kp, kd)
            rows.append({
                "kp": kp, "kd": kd, "default": (kp, kd) == (heading.kp, heading.kd),
                "all succeed": bool(part.success.all()), "contacts": int(part.contacts.sum()),
                "worst cross-track on the path (cm)": part["max cross-track on the path (cm)"].max(),
                "worst RMS cross-track on the path (cm)": part["RMS cross-track on the path (cm)"].max(),
                "worst cross-track in the manoeuvre (cm)": part["max cross-track in the manoeuvre (cm)"].max(),
                "total TT (s)": round(part["TT (s)"].sum(), 2),
                f"turn to {abs(turn.error_deg[0]):.0f} deg: time (s)": round(float(turn.t_s[-1]), 2),
                "turn overshoot (deg)": round(turn.overshoot_deg, 2),
                "linear damping ratio": round(damping_ratio(kp, kd, v, lookahead), 2),
            })
    summary = pd.DataFrame(rows)
    worst = summary["worst cross-track on the path (cm)"]
    ok = summary[summary["all succeed"] & (summary.contacts == 0)]
    if len(ok):
        best = ok.sort_values(["worst cross-track on the path (cm)", "total TT (s)"]).iloc[0]
        summary["best tracking"] = (summary.kp == best.kp) & (summary.kd == best.kd)
        summary["worst cross-track / best"] = (worst / best["worst cross-track on the path (cm)"]).round(2)
    else:
        summary["best tracking"] = False
        summary["worst cross-track / best"] = math.nan
    result.summary = summary
    return result


# ---------------------------------------------------------------- the 22 parkings

@dataclass
class Parkings:
    """Table 1's parkings at one configuration, driven ``len(repeats)`` times."""

    repeats: list                 # one list of records per repeat, each in table1_pairs order

    @property
    def records(self) -> list:
        """The first repeat's records (the runs are identical; PGT and wall times are the first's)."""
        return self.repeats[0]

    @property
    def runs(self) -> dict:
        """(slot, way) -> the first repeat's run."""
        return {(r.slot, r.way): r.run for r in self.records}

    @property
    def real_time_factors(self) -> pd.Series:
        """Each run's real-time factor, the median over the repeats, indexed by (slot, way)."""
        return pd.Series({(r.slot, r.way): float(np.median([rep[i].real_time_factor for rep in self.repeats]))
                          for i, r in enumerate(self.records)})

    def table(self) -> pd.DataFrame:
        """One row per parking: outcome, TD in three readings, Eq. 11, TT, PGT, energy, real-time factor."""
        rtf = self.real_time_factors
        rows = []
        for r in self.records:
            m = r.metrics
            rows.append({
                "slot": r.slot, "way of parking": r.way, "success": r.success, "failure": r.failure or "–",
                "contacts": m.contacts, "line crossings": m.line_crossings,
                "final position error (cm)": round(100 * m.final_position_error_m, 2),
                "final heading error (deg)": round(m.final_heading_error_deg, 2),
                "distance driven (cm)": round(m.driven_cm, 1), "distance driven, Manhattan (cm)": round(m.driven_manhattan_cm, 1),
                "F_D, Eq. 10 driven (m)": round(m.f_d_driven_m, 1), "F_t, Eq. 11 (s)": round(m.f_t_s, 1),
                "TT (min)": round(m.tt_min, 3), "PGT (ms)": round(m.pgt_ms, 2),
                "energy (J)": round(m.energy_j, 3), "braking (J)": round(m.braking_j, 3),
                "real-time factor": round(rtf[r.slot, r.way]),
            })
        return pd.DataFrame(rows)


def _same(a: RunRecord, b: RunRecord) -> bool:
    clockless = dataclasses.replace(a.metrics, pgt_ms=0) == dataclasses.replace(b.metrics, pgt_ms=0)
    return clockless and a.run.trajectory.equals(b.run.trajectory)


def parkings(lot: Lot, config: MissionConfig = MissionConfig(), seed: int = 0, repeats: int = 1,
             pairs=None) -> Parkings:
    """Every (slot, way) pair of Table 1 (or ``pairs``), ``repeats`` times; RuntimeError if a repeat differs.

    Only PGT and the wall times may differ between repeats: they time the computer.
    """
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"repeats must be a positive integer; got {repeats!r}")
    pairs = table1_pairs(lot) if pairs is None else [(int(s), str(w)) for s, w in pairs]
    found = Parkings([[park_others(lot, slot, way, config, seed) for slot, way in pairs] for _ in range(repeats)])
    for again in found.repeats[1:]:
        for a, b in zip(found.records, again):
            if not _same(a, b):
                raise RuntimeError(f"run {a.slot} {a.way} is not deterministic: a repeat drove differently")
    return found


def beside_paper(records) -> pd.DataFrame:
    """Our distance driven (Euclidean and Manhattan), F_D, F_t and TT of each parking beside the paper's TD and TT."""
    ours = pd.DataFrame([{"slot": r.slot, "way": r.way, "driven_cm": r.metrics.driven_cm,
                          "driven_manhattan_cm": r.metrics.driven_manhattan_cm, "f_d_driven_m": r.metrics.f_d_driven_m, "f_t_s": r.metrics.f_t_s,
                          "tt_min": r.metrics.tt_min} for r in records])
    return ours.merge(load_paper_table1(), on=["slot", "way"], validate="one_to_one")


def td_vs_paper(both: pd.DataFrame) -> pd.DataFrame:
    """The readings of :func:`beside_paper`, rounded as the book shows them."""
    return pd.DataFrame({
        "slot": both.slot, "way of parking": both.way, "paper TD (cm)": both.paper_td_cm,
        "ours: distance driven (cm)": both.driven_cm.round(1), "ours: distance driven, Manhattan (cm)": both.driven_manhattan_cm.round(1),
        "ours: F_D, Eq. 10 driven (m)": both.f_d_driven_m.round(1),
        "paper TT (min)": both.paper_tt_min, "ours: TT (min)": both.tt_min.round(3),
    })


def td_correlation(both: pd.DataFrame) -> pd.DataFrame:
    """Spearman's rank correlation of each of our readings with the paper's TD or TT, and the median ratio."""
    readings = [("distance driven (driven_cm)", "driven_cm", "paper_td_cm", "TD (cm)"),
                ("distance driven, Manhattan (driven_manhattan_cm)", "driven_manhattan_cm", "paper_td_cm", "TD (cm)"),
                ("F_D, Eq. 10 driven (f_d_driven_m)", "f_d_driven_m", "paper_td_cm", "TD (cm)"),
                ("TT (tt_min)", "tt_min", "paper_tt_min", "TT (min)"),
                ("F_t, Eq. 11 (f_t_s)", "f_t_s", "paper_tt_min", "TT (min)")]
    rows = []
    for label, ours, theirs, column in readings:
        rho, p = spearmanr(both[ours], both[theirs])
        rows.append({"our reading": label, "paper column": column, "Spearman rho": round(float(rho), 3),
                     "p-value": f"{p:.1e}",
                     "median paper / ours": float(f"{np.median(both[theirs] / both[ours]):.3g}")})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------- car-like turning radii

def final_heading_offset_deg(run: ParkingRun, last_m: float = 0.10) -> float:
    """Angle (deg) between the last ``last_m`` of the planned path and the manoeuvre's heading at its entry."""
    pts = np.asarray(run.plan.smoothed_m)
    gone = np.hypot(*(pts - pts[-1]).T)
    i = int(np.flatnonzero(gone >= last_m)[-1]) if (gone >= last_m).any() else 0
    d = pts[-1] - pts[i]
    return abs(math.degrees(wrap_angle(math.atan2(d[1], d[0]) - run.manoeuvre.entry.heading_rad)))


def car_like(lot: Lot, radii_m, config: MissionConfig = MissionConfig(), seed: int = 0,
             base: list | None = None, pairs=None) -> dict:
    """Table 1's parkings (or ``pairs``) at ``config``'s own radius and at each of ``radii_m``: radius -> records.

    ``base``: records already driven at ``config`` (not driven again; their pairs are the ones driven).
    """
    for radius in radii_m:
        if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not radius >= 0:
            raise ValueError(f"a turning radius must be a number >= 0; got {radius!r}")
    own = float(config.manoeuvre.min_turn_radius_m)
    out = {own: list(base) if base is not None else parkings(lot, config, seed, pairs=pairs).records}
    pairs = [(r.slot, r.way) for r in out[own]]
    for radius in radii_m:
        if float(radius) not in out:
            out[float(radius)] = parkings(lot, with_radius(config, radius), seed, pairs=pairs).records
    return out


def radius_tables(by_radius: dict) -> dict:
    """The car-like comparison's tables: ``all`` (one row per run and radius), ``summary`` (per radius),
    ``failures`` (every failed run and why) and ``wide`` (success, TD and TT of each parking at each radius)."""
    rows = []
    for radius, records in by_radius.items():
        for r in records:
            t = tracking(r.run)
            rows.append({"R (m)": radius, "slot": r.slot, "way of parking": r.way, "success": r.success,
                         "failure": r.failure or "–", "contacts": r.metrics.contacts,
                         "distance driven (cm)": round(r.metrics.driven_cm, 1), "TT (min)": round(r.metrics.tt_min, 3),
                         "path's final heading (deg)": round(final_heading_offset_deg(r.run), 1),
                         "max cross-track on the path (cm)": round(100 * t["path_max_m"], 1),
                         "max cross-track in the manoeuvre (cm)": round(100 * t["manoeuvre_max_m"], 1)})
    every = pd.DataFrame(rows)
    summary = every.groupby("R (m)").agg(
        parkings=("success", "size"), succeed=("success", "sum"), contacts=("contacts", "sum"),
        **{"median distance driven (cm)": ("distance driven (cm)", "median"),
           "total distance driven (m)": ("distance driven (cm)", lambda s: round(s.sum() / 100, 2)),
           "median TT (min)": ("TT (min)", "median"), "total TT (min)": ("TT (min)", lambda s: round(s.sum(), 2)),
           "worst cross-track on the path (cm)": ("max cross-track on the path (cm)", "max"),
           "worst cross-track in the manoeuvre (cm)": ("max cross-track in the manoeuvre (cm)", "max")})
    summary = summary.reset_index().round(3)
    failures = every[~every.success][["R (m)", "slot", "way of parking", "failure", "path's final heading (deg)",
                                      "max cross-track in the manoeuvre (cm)"]]
    if failures.empty:
        failures = pd.DataFrame([{"R (m)": "–", "slot": "–", "way of parking": "–", "failure": "no run failed",
                                  "path's final heading (deg)": "–", "max cross-track in the manoeuvre (cm)": "–"}])
    wide = every.pivot_table(index=["slot", "way of parking"], columns="R (m)",
                             values=["success", "distance driven (cm)", "TT (min)"], aggfunc="first", sort=False)
    wide.columns = [f"{what}, R = {radius:g} m" for what, radius in wide.columns]
    return {"all": every, "summary": summary, "failures": failures, "wide": wide.reset_index()}


def failed_examples(records, fallback) -> list[tuple[int, str]]:
    """The first failed parking of each way that has one, in the order of :data:`parking.WAYS`; else ``[fallback]``."""
    failed = [(r.slot, r.way) for r in records if not r.success]
    shown = [next(k for k in failed if k[1] == w) for w in WAYS if any(k[1] == w for k in failed)]
    return shown or [tuple(fallback)]


# ---------------------------------------------------------------- the time step

def timestep(lot: Lot, fine_dt_s: float, config: MissionConfig = MissionConfig(), seed: int = 0,
             base: list | None = None) -> dict:
    """Table 1's parkings at ``config``'s step and at ``fine_dt_s``: ``runs`` (the differences of each
    parking's final pose, TD and TT), ``summary`` (their largest values) and ``fine`` (the fine step's records).

    ``base``: records already driven at ``config`` (not driven again).
    """
    base = list(base) if base is not None else parkings(lot, config, seed).records
    fine = parkings(lot, with_dt(config, fine_dt_s), seed, pairs=[(r.slot, r.way) for r in base]).records
    rows = []
    for a, b in zip(base, fine):
        pa, pb = a.run.trajectory.iloc[-1], b.run.trajectory.iloc[-1]
        rows.append({"slot": a.slot, "way of parking": a.way, "success (default)": a.success,
                     "success (fine)": b.success,
                     "final position difference (mm)": 1000 * math.hypot(pa.x_m - pb.x_m, pa.y_m - pb.y_m),
                     "final heading difference (deg)": abs(math.degrees(wrap_angle(pa.theta_rad - pb.theta_rad))),
                     "distance driven, difference (cm)": abs(a.metrics.driven_cm - b.metrics.driven_cm),
                     "TT difference (s)": abs(60 * (a.metrics.tt_min - b.metrics.tt_min))})
    runs = pd.DataFrame(rows)
    td_shown = pd.Series([round(r.metrics.driven_cm, 1) for r in base])   # the TD of the 22-parkings table
    summary = pd.DataFrame([{
        "default step (s)": f"1/{round(1 / config.sim.dt_s)}", "fine step (s)": f"1/{round(1 / fine_dt_s)}",
        "succeed (default)": int(runs["success (default)"].sum()), "succeed (fine)": int(runs["success (fine)"].sum()),
        "max final position difference (mm)": round(runs["final position difference (mm)"].max(), 2),
        "max final heading difference (deg)": round(runs["final heading difference (deg)"].max(), 3),
        "max distance driven, difference (cm)": round(runs["distance driven, difference (cm)"].max(), 2),
        "max distance driven, difference (%)": round(100 * (runs["distance driven, difference (cm)"] / td_shown).max(), 3),
        "max TT difference (s)": round(runs["TT difference (s)"].max(), 3),
    }])
    return {"runs": runs, "summary": summary, "fine": fine}


# ---------------------------------------------------------------- speed

def cpu_name() -> str:
    """The processor's model name (Linux), else what :func:`platform.processor` says."""
    cpu = platform.processor() or "unknown"
    if os.path.exists("/proc/cpuinfo"):
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    return cpu


def speed_table(found: Parkings, config: MissionConfig = MissionConfig(), target: float = 100.0) -> pd.DataFrame:
    """The real-time factor of the parkings (simulated time over the wall time of the simulation loop)."""
    factors = found.real_time_factors
    sim_total = sum(r.sim_time_s for r in found.records)
    wall_total = sum(r.wall_time_s for rep in found.repeats for r in rep) / len(found.repeats)
    return pd.DataFrame([{
        "runs": len(factors), "repeats": len(found.repeats),
        "median real-time factor": round(float(factors.median())), "min real-time factor": round(float(factors.min())),
        "max real-time factor": round(float(factors.max())),
        f"simulated time, {len(factors)} runs (s)": round(sim_total, 1),
        f"wall time, {len(factors)} runs (s)": round(wall_total, 3),
        "physics steps per second": round(sim_total / config.sim.dt_s / wall_total),
        f"min reaches {target:g}x": bool(factors.min() >= target),
        "CPU": cpu_name(), "Python": platform.python_version(), "pymunk": pymunk.version,
        "Chipmunk2D": pymunk.chipmunk_version.split("-")[0],
    }])


# ---------------------------------------------------------------- summary

def headline(table: pd.DataFrame, radius_summary: pd.DataFrame, correlation: pd.DataFrame, both: pd.DataFrame,
             lot: Lot, timestep_summary: pd.DataFrame, speed: pd.DataFrame, fine_dt_s: float) -> pd.DataFrame:
    """The chapter's headline numbers, from the tables above (``table``: :meth:`Parkings.table`)."""
    n = len(table)
    lot_width_m = lot.interior_m[2] - lot.interior_m[0]
    f_d_driven_m = correlation[correlation["our reading"].str.startswith("F_D")].iloc[0]
    rows = [
        {"quantity": "default parkings that succeed", "value": f"{int(table.success.sum())} of {n}"},
        {"quantity": "contacts in the default parkings", "value": int(table.contacts.sum())},
        {"quantity": "largest final position error, default (cm)", "value": table["final position error (cm)"].max()},
        {"quantity": "largest final heading error, default (deg)", "value": table["final heading error (deg)"].max()},
        *[{"quantity": f"parkings that succeed at R = {float(row['R (m)']):g} m", "value": f"{int(row.succeed)} of {n}"}
          for _, row in radius_summary.iterrows()],
        {"quantity": "Spearman rho with the paper's TD: F_D (Eq. 10)", "value": float(f_d_driven_m["Spearman rho"])},
        {"quantity": "median paper TD / our F_D", "value": float(f_d_driven_m["median paper / ours"])},
        {"quantity": "paper's largest TD / lot width", "value": round(both.paper_td_cm.max() / 100 / lot_width_m, 1)},
        {"quantity": "our longest drive / lot width", "value": round(both.driven_cm.max() / 100 / lot_width_m, 1)},
        {"quantity": f"max final position difference, dt 1/{round(1 / fine_dt_s)} s vs default (mm)",
         "value": timestep_summary["max final position difference (mm)"].iloc[0]},
        {"quantity": "median real-time factor", "value": speed["median real-time factor"].iloc[0]},
        {"quantity": "min real-time factor", "value": speed["min real-time factor"].iloc[0]},
    ]
    return pd.DataFrame(rows)
