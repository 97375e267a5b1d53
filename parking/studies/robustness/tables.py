"""The chapter's tables: summaries with Wilson's interval, the noise sweep, failure reasons, the hardest slots, lying sensors, faults, the sonar."""

from __future__ import annotations


import dataclasses
import math
import re

import pandas as pd

from parking.config import MissionConfig
from parking.mission.scenario import choose_slot, run_scenario
from parking.lot.model import Lot
from parking.studies.robustness.sets import SINGLE_SOURCES, lowest_free, scale_name



# ----------- summaries
# Summaries.

def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson's score interval of a success rate (Wilson 1927), as ``scipy.stats.binomtest(...).proportion_ci``."""
    from scipy.special import ndtri

    if isinstance(n, bool) or int(n) != n or n < 1 or int(successes) != successes or not 0 <= successes <= n:
        raise ValueError(f"a Wilson interval needs 0 <= successes <= n and n >= 1 whole numbers; "
                         f"got successes={successes!r}, n={n!r}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be between 0 and 1; got {confidence!r}")
    # Newcombe's (1998) form of the score interval, as scipy computes it, so the two agree to the last bit.
    p = successes / n
    z = ndtri(0.5 + 0.5 * confidence)
    denom = 2 * (n + z ** 2)
    centre = (2 * n * p + z ** 2) / denom
    half = z / denom * math.sqrt(4 * n * p * (1 - p) + z ** 2)
    low = 0.0 if successes == 0 else float(centre - half)
    high = 1.0 if successes == n else float(centre + half)
    return low, high


def false_alarms(df: pd.DataFrame) -> int:
    """Slots the mission marked taken after a sonar stop although they were free (no car, no lie)."""
    return int(sum(len(set(f) - set(o)) for f, o in zip(df.found_occupied, df.occupied)))


def summarise(df: pd.DataFrame, label: str) -> dict:
    """One row of the summary table: success over the trials with a free slot (Wilson 95 %), contacts, errors."""
    parked = df[~df.lot_full.astype(bool)]
    ok = int(parked.success.sum())
    ci = wilson_interval(ok, len(parked)) if len(parked) else None
    pos, head = 100 * parked.final_position_error_m, parked.final_heading_error_deg
    return {
        "set": label, "trials": len(df), "lot full": int(df.lot_full.sum()), "parked": ok,
        "failed": len(parked) - ok, "success rate (%)": round(100 * ok / len(parked), 2) if len(parked) else math.nan,
        "95 % interval (%)": f"{100 * ci[0]:.1f}–{100 * ci[1]:.1f}" if ci else "–",
        "contacts": int(df.contacts.sum()), "emergency stops": int(df.emergency_stops.sum()),
        "free slots the sonar called taken": false_alarms(df), "errors": int((df.error.fillna("") != "").sum()),
        "line crossings": int(df.line_crossings.sum()),
        "median position error (cm)": round(pos.median(), 2), "95th pct position error (cm)": round(pos.quantile(0.95), 2),
        "max position error (cm)": round(pos.max(), 2), "median heading error (deg)": round(head.median(), 2),
        "95th pct heading error (deg)": round(head.quantile(0.95), 2), "max heading error (deg)": round(head.max(), 2),
        "median TT (min)": round(parked.tt_min.median(), 3), "95th pct TT (min)": round(parked.tt_min.quantile(0.95), 3),
    }


def summary_table(tables: dict, noise_scales, slot_noise_scale) -> pd.DataFrame:
    """The summary of every set (:func:`summarise`), in the chapter's order."""
    largest = max(noise_scales)
    default = tables["default"]
    rows = [summarise(default, f"default noise ({len(default)} trials)")]
    rows += [summarise(tables[f"noise_{scale_name(s)}"], f"noise {scale_name(s)}") for s in noise_scales]
    rows += [summarise(tables[f"{v}_{scale_name(largest)}"], f"{v.replace('_', ' ')}, {scale_name(largest)}")
             for v in SINGLE_SOURCES]
    rows += [summarise(tables["lying"], "lying ray"),
             summarise(tables["lying_first"], "lying rays below the first free slot"),
             summarise(tables[f"slots_{scale_name(slot_noise_scale)}"], f"every slot, {scale_name(slot_noise_scale)}")]
    return pd.DataFrame(rows)


def default_failures(default: pd.DataFrame) -> pd.DataFrame:
    """The default trials that failed with a free slot in the lot, with their conditions; one placeholder row if none."""
    failed = default[~default.success & ~default.lot_full.astype(bool)]
    listed = failed[["trial", "occupied", "slot", "way", "start_x_m", "start_y_m", "start_heading_deg",
                     "final_position_error_m", "final_heading_error_deg", "failure"]]
    if listed.empty:
        return pd.DataFrame([{"trial": "–", "failure": "no trial failed"}])
    return listed


def way_metrics(default: pd.DataFrame) -> pd.DataFrame:
    """TD, TT and PGT of the successful trials per way of parking (the paper's Table 1 measures)."""
    parked = default[default.success]
    metrics = parked.groupby("way").agg(
        trials=("trial", "size"), **{"median distance driven (cm)": ("driven_cm", "median"), "max distance driven (cm)": ("driven_cm", "max"),
                                     "median TT (min)": ("tt_min", "median"), "max TT (min)": ("tt_min", "max"),
                                     "median PGT (ms)": ("pgt_ms", "median"), "max PGT (ms)": ("pgt_ms", "max")})
    return metrics.round(3).reset_index()


REASONS = [("contact", r"contact"), ("sonar emergency stop", r"emergency stop"),
           ("route not finished in time", r"did not finish"), ("no path", r"no path"),
           ("footprint outside the slot", r"footprint is not inside"),
           ("position error over tolerance", r"position error"), ("heading error over tolerance", r"heading error")]


def reasons(df: pd.DataFrame) -> dict:
    """How often each failure reason occurs among the failed trials (a trial can have several)."""
    failed = df[~df.success & ~df.lot_full.astype(bool)]
    row = {"trials": len(df), "failed": len(failed)}
    for label, pattern in REASONS:
        row[label] = int(failed.failure.fillna("").str.contains(pattern, regex=True).sum())
    row["the mission raised an error"] = int((failed.error.fillna("") != "").sum())
    row["only the position tolerance"] = sum(
        bool(f) and all(part.startswith("position error") for part in f.split("; ")) for f in failed.failure.fillna(""))
    return row


def noise_table(noise_sets: dict) -> pd.DataFrame:
    """One row per noise scale: the sigmas, the summary, and the Wilson interval as ``ci_low``/``ci_high`` (%)."""
    rows = []
    for scale, df in noise_sets.items():
        s = summarise(df, scale_name(scale))
        parked = df[~df.lot_full.astype(bool)]
        low, high = wilson_interval(int(parked.success.sum()), len(parked))
        rows.append({"noise scale": scale, "GPS sigma (mm)": round(1000 * df.gps_sigma_m.iloc[0], 2),
                     "gyro sigma (deg)": round(df.gyro_sigma_deg.iloc[0], 3),
                     "wheel-speed sigma (%)": round(100 * df.wheel_speed_sigma.iloc[0], 2),
                     **{k: v for k, v in s.items() if k not in ("set", "95 % interval (%)")},
                     "ci_low": 100 * low, "ci_high": 100 * high})
    return pd.DataFrame(rows)


def failure_table(noise_sets: dict) -> pd.DataFrame:
    """:func:`reasons` per noise scale."""
    return pd.DataFrame([{"noise scale": scale, **reasons(df)} for scale, df in noise_sets.items()])


SINGLE_COLUMNS = ("success rate (%)", "median position error (cm)", "95th pct position error (cm)",
                  "max position error (cm)", "max heading error (deg)", "median TT (min)")


def single_source_table(loudest: pd.DataFrame, single: dict, n: int) -> pd.DataFrame:
    """All three noises (the first ``n`` trials of the loudest noise set) against each noise alone, same trials."""
    paired = {"all three": loudest.head(n), **{v.replace("_", " "): t for v, t in single.items()}}
    return pd.DataFrame([{"noise": name, **{k: summarise(t, name)[k] for k in SINGLE_COLUMNS}, **reasons(t)}
                         for name, t in paired.items()])


def touched(frames) -> pd.DataFrame:
    """Every trial of the given tables that touched a wall or a car."""
    every = pd.concat(list(frames), ignore_index=True)
    return every[every.contacts > 0]


def contacts_table(touched_trials: pd.DataFrame) -> pd.DataFrame:
    """The trials that touched anything, one row each; one placeholder row if none did."""
    t = touched_trials
    table = pd.DataFrame({
        "set": t.variant, "noise scale": t.noise_scale, "trial": t.trial, "occupied": t.occupied,
        "slot": t.slot.astype("Int64"), "way": t.way, "emergency stops": t.emergency_stops,
        "contacts": t.contacts, "final position error (cm)": (100 * t.final_position_error_m).round(2),
        "failure": t.failure})
    if table.empty:
        return pd.DataFrame([{"set": "–", "failure": "no trial touched anything"}])
    return table


# ----------- slots
# The hardest slots.

def per_slot(df: pd.DataFrame, by) -> pd.DataFrame:
    """Success and final errors grouped by ``by`` (a slot number per row)."""
    g = df.assign(target=by, pos=100 * df.final_position_error_m)
    return g.groupby("target").agg(trials=("trial", "size"), success=("success", "mean"),
                                   median_pos=("pos", "median"), p95_pos=("pos", lambda v: v.quantile(0.95)),
                                   max_pos=("pos", "max"), max_head=("final_heading_error_deg", "max"),
                                   median_tt=("tt_min", "median"))


def chosen_slot(df: pd.DataFrame) -> pd.Series:
    """The slot each trial's mission chose (trials that chose one)."""
    return df.slot[df.slot.notna()].astype(int)


def sent_to(df: pd.DataFrame, numbers) -> pd.Series:
    """The slot each trial sent the robot to: its lowest free slot."""
    return df.occupied.map(lambda o: lowest_free(o, numbers))


def slot_table(lot: Lot, default: pd.DataFrame, slot_set: pd.DataFrame, slot_noise_scale,
               way: str = "forward") -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """The slots, hardest first (by success in ``slot_set``, then by its 95th percentile position error).

    Returns the table and the two :func:`per_slot` frames behind it: the default trials by the slot chosen,
    and the slots set by the slot sent to.
    """
    numbers = [s.number for s in lot.slots]
    chosen = per_slot(default[default.slot.notna()], chosen_slot(default))
    hard = per_slot(slot_set, sent_to(slot_set, numbers))
    order = list(hard.sort_values(["success", "p95_pos"], ascending=[True, False]).index)
    loud = scale_name(slot_noise_scale)
    table = pd.DataFrame({
        "slot": numbers, "kind": [lot.slot(n).kind for n in numbers],
        "way": [choose_slot(lot, {m: m != n for m in numbers}, way)[1] for n in numbers],
        "difficulty rank": [order.index(n) + 1 for n in numbers],
        f"trials at {loud}": hard.trials.reindex(numbers).to_numpy(),
        f"success at {loud} (%)": (100 * hard.success).reindex(numbers).round(1).to_numpy(),
        f"median position error at {loud} (cm)": hard.median_pos.reindex(numbers).round(2).to_numpy(),
        f"95th pct position error at {loud} (cm)": hard.p95_pos.reindex(numbers).round(2).to_numpy(),
        f"max heading error at {loud} (deg)": hard.max_head.reindex(numbers).round(2).to_numpy(),
        f"median TT at {loud} (min)": hard.median_tt.reindex(numbers).round(3).to_numpy(),
        "default trials": chosen.trials.reindex(numbers).fillna(0).astype(int).to_numpy(),
        "default success (%)": (100 * chosen.success).reindex(numbers).round(1).to_numpy(),
        "default 95th pct position error (cm)": chosen.p95_pos.reindex(numbers).round(2).to_numpy(),
        "default max position error (cm)": chosen.max_pos.reindex(numbers).round(2).to_numpy(),
    })
    return table.sort_values("difficulty rank"), chosen, hard


# ----------- faults
# Lying slot sensors, fault injection, the sonar.

def lying_row(df: pd.DataFrame, label: str) -> dict:
    """Lies, cars found by the sonar, attempts, stops and contacts of a lying-sensor set."""
    parked = df[~df.lot_full.astype(bool)]
    found = df.found_occupied.map(len)
    lies = df.lying.map(len)
    return {"set": label, "trials": len(df), "trials with a lying ray": int((lies > 0).sum()),
            "lying rays": int(lies.sum()), "trials sent into a car": int((found > 0).sum()),
            "cars found by the sonar": int(found.sum()), "attempts": int(df.attempts.sum()),
            "most attempts in a trial": int(df.attempts.max()), "emergency stops": int(df.emergency_stops.sum()),
            "contacts": int(df.contacts.sum()), "lot found full": int(df.lot_full.sum()),
            "success rate (%)": round(100 * parked.success.mean(), 2)}


def lying_table(lying: pd.DataFrame, lying_first: pd.DataFrame, lying_rate: float) -> pd.DataFrame:
    return pd.DataFrame([lying_row(lying, f"lying (rate {lying_rate:g})"), lying_row(lying_first, "lying_first")])


def acted_lies(df: pd.DataFrame, numbers) -> list[list[int]]:
    """Per trial, the lying slots below its lowest truly free slot: the cars the mission is sent into, in order."""
    return [[n for n in lies if n < (lowest_free(occ, numbers) or math.inf)]
            for lies, occ in zip(df.lying, df.occupied)]


def fault_runs(lot: Lot, cases, seed: int = 0, config: MissionConfig = MissionConfig()):
    """The fault-injection runs: ``cases`` of ``[free slots, lying slots, way]``; their table and results."""
    rows, results = [], []
    for free, lies, way in cases:
        result = run_scenario(lot, free, way=way, seed=seed, config=config, ray_faults={int(n): False for n in lies})
        results.append(result)
        for k, attempt in enumerate(result.attempts):
            echo = re.search(r"obstacle ([0-9.]+) m (ahead|behind)", attempt.emergency_stop)
            rows.append({
                "case": f"free {' '.join(map(str, free))}; lying {' '.join(map(str, lies))}; {way}",
                "attempt": k + 1, "slot": attempt.slot, "way": attempt.way,
                "outcome": ("stopped by the sonar" if attempt.emergency_stop
                            else ("parked" if attempt.success else "failed")),
                "echo at the stop (m)": float(echo.group(1)) if echo else "–", "sonar": echo.group(2) if echo else "–",
                "contacts": attempt.metrics.contacts, "distance driven (cm)": round(attempt.metrics.driven_cm, 1),
                "TT (min)": round(attempt.metrics.tt_min, 3)})
    return pd.DataFrame(rows), results


def sonar_table(config: MissionConfig = MissionConfig()) -> pd.DataFrame:
    """The emergency stop's settings and the distance at which it fires at the mission's two speeds."""
    safety = config.safety
    rows = [{"parameter": f.name, "value": getattr(safety, f.name)} for f in dataclasses.fields(safety)]
    for label, v in (("cruise", config.control.cruise_speed_m_s), ("manoeuvre", config.control.manoeuvre_speed_m_s)):
        rows.append({"parameter": f"stop distance at the {label} speed, {v:g} m/s (m)",
                     "value": round(v * v / (2 * safety.brake_decel_m_s2) + safety.margin_m, 4)})
    return pd.DataFrame(rows)
