"""The robustness study: randomised parking trials that survive being killed, and their summaries.

The paper runs each of its scenarios (Section 4) once, with sensors that are
never wrong; this study repeats the whole mission of Section 3 (read the slot
rays, choose the lowest free slot, plan with A*, drive and park) over random
conditions. Each trial is drawn from its own seed (``[seed, trial]``), so a
trial's parameters and result never depend on which other trials ran, in
which order, or on which worker:

* a random occupancy pattern (each slot taken with probability
  ``p_occupied``);
* a start pose jittered around the entrance (``jitter_m`` along and across
  the entrance, ``jitter_deg`` in heading), redrawn until the robot stands
  clear of the walls;
* GPS, gyroscope and wheel-speed noise (:class:`TrialNoise` times
  ``noise_scale``);
* optionally, with probability ``lying_rate``, one taken slot whose ray
  wrongly reports it free.

The mission then reads the rays, chooses, plans, drives and parks
(:func:`parking.mission.scenario.run_scenario`). Every finished trial is written at
once to its own small JSON file, atomically (temporary file, then rename), in
the output directory; a rerun skips the trials already there, so a run killed
halfway resumes where it stopped, and no trial is lost or counted twice.
:func:`collect` gathers the files into one table.

A trial's row is built here rather than by :class:`parking.studies.records.RunRecord`:
a trial is judged over *all* its attempts (TD, TT, PGT, contacts and line
crossings are sums over the attempts the sonar stopped and the last one, and
the row has ``attempts``, ``emergency_stops`` and ``found_occupied``), while a
record holds the last attempt only; the columns of ``data/results/montecarlo*.csv``
are those of this row. The list columns (``occupied``, ``lying``,
``found_occupied``) are lists in the frames, as in records, and the CSVs are
written with :func:`parking.studies.records.write_frame`.

The rest of the module builds the notebook's sets of trials
(:func:`trial_sets`), runs them with a stamp that invalidates stale results
(:func:`run_set`), and turns them into the chapter's tables: summaries with
Wilson's interval (:func:`summarise`, :func:`wilson_interval`), the noise
sweep, the failure reasons, the per-slot table (:func:`slot_table`), the
lying-sensor sets (:func:`lying_table`), the fault-injection runs and the
sonar's stopping rule; and the chapter's figures.

    python -m parking.studies.robustness --trials 1000 --out data/results/montecarlo
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import re
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from parking.config import MissionConfig, NonNegative, _p, _record
from parking.mission.scenario import choose_slot, run_scenario
from parking.vehicle import footprint_world
from parking.lot.model import Lot, Pose, load_lot
from parking.io import write_text


@_record
class TrialNoise:
    """The sensor and actuator noise of a trial at ``noise_scale = 1`` (the *default noise*)."""

    gps_sigma_m: NonNegative = _p(0.005, "m", "ours: a positioning system good to a few millimetres (per axis)")
    gyro_sigma_deg: NonNegative = _p(0.3, "deg", "ours: a MEMS-class gyroscope")
    # Relative Gaussian error on each wheel's speed command (0.02: 2 %), fresh every control step.
    wheel_speed_sigma: NonNegative = _p(0.02, "–", "ours: a few per cent of wheel-speed error")


@dataclass(frozen=True)
class TrialSpec:
    trial: int
    seed: int
    occupied: tuple[int, ...]
    start_x_m: float
    start_y_m: float
    start_heading_deg: float
    gps_sigma_m: float
    gyro_sigma_deg: float
    wheel_speed_sigma: float
    lying: tuple[int, ...]
    noise_scale: float
    variant: str = ""


def clear_of_walls(lot: Lot, pose) -> bool:
    """The footprint at ``pose`` overlaps no wall (corner points and edge midpoints tested against rectangles)."""
    pts = footprint_world(pose)
    pts = np.vstack([pts, (pts + np.roll(pts, -1, axis=0)) / 2])
    for wall in lot.walls:
        (x0, y0), (x1, y1) = wall.min(axis=0), wall.max(axis=0)
        if np.any((pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1)):
            return False
    return True


def make_trials(lot: Lot, n: int, seed: int = 0, noise_scale: float = 1.0, p_occupied: float = 0.5,
                jitter_m: float = 0.2, jitter_deg: float = 15.0, lying_rate: float = 0.0, first: int = 0,
                variant: str = "", noise: TrialNoise = TrialNoise()) -> list[TrialSpec]:
    """``n`` trial specifications, numbered from ``first``, each drawn from the seed ``[seed, trial]``."""
    if n < 0 or not (0 <= p_occupied <= 1) or not (0 <= lying_rate <= 1) or noise_scale < 0:
        raise ValueError("n >= 0, 0 <= p_occupied <= 1, 0 <= lying_rate <= 1 and noise_scale >= 0 are required; "
                         f"got n={n}, p_occupied={p_occupied}, lying_rate={lying_rate}, noise_scale={noise_scale}")
    numbers = [s.number for s in lot.slots]
    base = lot.start_pose
    specs = []
    for trial in range(first, first + n):
        rng = np.random.default_rng([seed, trial])
        occupied = tuple(int(k) for k in np.array(numbers)[rng.random(len(numbers)) < p_occupied])
        for _ in range(100):
            # Along the entrance only inwards: behind the start pose the robot would stand in the wall's gap.
            x = base.x_m + 0.05 + rng.uniform(0, jitter_m)
            y = base.y_m + rng.uniform(-jitter_m, jitter_m)
            heading = math.degrees(base.heading_rad) + rng.uniform(-jitter_deg, jitter_deg)
            if clear_of_walls(lot, (x, y, math.radians(heading))):
                break
        else:  # pragma: no cover - the jitter is far smaller than the entrance
            x, y, heading = base.x_m, base.y_m, math.degrees(base.heading_rad)
        lying = ()
        if occupied and rng.random() < lying_rate:
            lying = (int(rng.choice(occupied)),)
        specs.append(TrialSpec(trial, seed, occupied, float(x), float(y), float(heading),
                               noise.gps_sigma_m * noise_scale, noise.gyro_sigma_deg * noise_scale,
                               noise.wheel_speed_sigma * noise_scale, lying, float(noise_scale), variant))
    return specs


def run_trial(spec: TrialSpec, lot: Lot | str = "paper", config: MissionConfig = MissionConfig()) -> dict:
    """One trial as a flat row (lists for the slot-list columns); never raises (an error is recorded in the row)."""
    lot = load_lot(lot) if not isinstance(lot, Lot) else lot
    row = asdict(spec)
    row["occupied"] = list(spec.occupied)
    row["lying"] = list(spec.lying)
    t0 = time.perf_counter()
    try:
        lot.slot_numbers(spec.occupied, f"trial {spec.trial}: occupied")
        cfg = replace(config, gps_sigma_m=spec.gps_sigma_m, gyro_sigma_rad=math.radians(spec.gyro_sigma_deg),
                      wheel_speed_sigma=spec.wheel_speed_sigma)
        free = [s.number for s in lot.slots if s.number not in spec.occupied]
        result = run_scenario(lot, free, seed=[spec.seed, spec.trial], config=cfg,
                              ray_faults={n: False for n in spec.lying},
                              start_pose=Pose(spec.start_x_m, spec.start_y_m, math.radians(spec.start_heading_deg)))
        attempts = result.attempts
        last = result.run
        row.update(
            lot_full=result.slot is None, slot=result.slot, way=result.way,
            found_occupied=[int(n) for n in result.found_occupied], attempts=len(attempts),
            emergency_stops=sum(1 for a in attempts if a.emergency_stop),
            success=bool(result.slot is not None and last is not None and last.success),
            failure="" if last is None else last.failure,
            contacts=sum(a.metrics.contacts for a in attempts),
            line_crossings=sum(a.metrics.line_crossings for a in attempts),
            final_position_error_m=math.nan if result.slot is None else last.metrics.final_position_error_m,
            final_heading_error_deg=math.nan if result.slot is None else last.metrics.final_heading_error_deg,
            driven_cm=sum(a.metrics.driven_cm for a in attempts), tt_min=sum(a.metrics.tt_min for a in attempts),
            pgt_ms=sum(a.metrics.pgt_ms for a in attempts), error="")
    except Exception as exc:  # noqa: BLE001 - a failed trial is a row, the others carry on
        row.update(lot_full=False, slot=None, way=None, found_occupied=[], attempts=0, emergency_stops=0,
                   success=False, failure="", contacts=0, line_crossings=0, final_position_error_m=math.nan,
                   final_heading_error_deg=math.nan, driven_cm=math.nan, tt_min=math.nan, pgt_ms=math.nan,
                   error=f"{type(exc).__name__}: {exc}")
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def _path(out_dir: Path, spec: TrialSpec) -> Path:
    return out_dir / f"{spec.variant or 'trial'}_{spec.trial:05d}.json"


def _run_and_save(spec: TrialSpec, out_dir: str, lot_name) -> int:
    row = run_trial(spec, lot_name)
    write_text(json.dumps(row, sort_keys=True, allow_nan=True), _path(Path(out_dir), spec))
    return spec.trial


def pending(specs, out_dir) -> list[TrialSpec]:
    """The trials that have no result file yet."""
    out_dir = Path(out_dir)
    return [s for s in specs if not _path(out_dir, s).is_file()]


def _trial_row(spec: TrialSpec, lot: Lot) -> tuple[TrialSpec, dict]:
    """One trial on a Dask worker: the spec and its row, sent back; the worker reads and writes no file."""
    return spec, run_trial(spec, lot)


def run_trials(specs, out_dir, lot_name="paper", client=None, progress=None) -> int:
    """Run every pending trial (on a Dask ``client`` if given) and save each as it finishes; returns how many ran.

    On Dask the workers get the lot itself (loaded here, from a name or a path) and send each trial's row
    back; only this process writes ``out_dir``. The workers need the package, not this machine's files.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    todo = pending(specs, out_dir)
    if client is None:
        for spec in todo:
            _run_and_save(spec, str(out_dir), lot_name)
            if progress:
                progress(1)
        return len(todo)
    from distributed import as_completed

    lot = lot_name if isinstance(lot_name, Lot) else load_lot(lot_name)
    futures = client.map(_trial_row, todo, lot=lot, pure=False)
    for future in as_completed(futures):
        spec, row = future.result()
        write_text(json.dumps(row, sort_keys=True, allow_nan=True), _path(out_dir, spec))
        if progress:
            progress(1)
    return len(todo)


def collect(out_dir, specs=None) -> pd.DataFrame:
    """Every saved trial (or only those of ``specs``), one row each, in trial order; slot lists as lists."""
    out_dir = Path(out_dir)
    files = ([_path(out_dir, s) for s in specs] if specs is not None
             else sorted(p for p in out_dir.glob("*.json") if not p.name.startswith(".")))
    rows = [json.loads(p.read_text(encoding="utf-8")) for p in files if p.is_file()]
    table = pd.DataFrame(rows)
    if len(table):
        table = table.sort_values(["variant", "trial"], kind="stable").reset_index(drop=True)
    return table


# ---------------------------------------------------------------------------------------------------------------
# The notebook's sets of trials, each run (or resumed) in its own directory.

#: At the largest noise scale, each noise source alone: the variant and the spec fields set to zero.
SINGLE_SOURCES = {"gps_only": ("gyro_sigma_deg", "wheel_speed_sigma"),
                  "gyro_only": ("gps_sigma_m", "wheel_speed_sigma"),
                  "wheel_only": ("gps_sigma_m", "gyro_sigma_deg")}


def scale_name(scale) -> str:
    """``x8`` for the noise scale 8."""
    return f"x{scale:g}"


def lowest_free(occupied, numbers):
    """The lowest slot of ``numbers`` not in ``occupied`` (None if every one is)."""
    return next((n for n in numbers if n not in occupied), None)


def lie_below_first_free(spec: TrialSpec, numbers) -> TrialSpec:
    """The spec with every taken slot below its lowest free slot lying (none if the lowest slot is free)."""
    free = [n for n in numbers if n not in spec.occupied]
    below = tuple(n for n in spec.occupied if not free or n < free[0])
    return replace(spec, lying=below)


def trial_sets(lot: Lot, n_trials: int = 1000, noise_scales=(0, 1, 2, 4, 8), trials_per_noise_level: int = 40,
               single_source_trials: int = 20, n_lying: int = 100, lying_rate: float = 1.0, n_lying_first: int = 40,
               per_slot_trials: int = 8, slot_noise_scale: float = 8, seed: int = 0, p_occupied: float = 0.5,
               jitter_m: float = 0.2, jitter_deg: float = 15.0,
               noise: TrialNoise = TrialNoise()) -> dict[str, list[TrialSpec]]:
    """The study's sets of trials by directory name, in the order they run; disjoint trial numbers.

    ``default`` (numbered from 0), ``noise_x<s>`` for each scale (the same numbers at every scale: paired
    trials), ``<source>_only_x<largest>`` (the first ``single_source_trials`` noise trials with the other
    sources zeroed), ``lying``, ``lying_first`` (every taken slot below the first free one lies) and
    ``slots_x<slot_noise_scale>`` (``per_slot_trials`` per slot, every lower slot taken).
    """
    if not len(noise_scales):
        raise ValueError("noise_scales must list at least one noise scale")
    if single_source_trials > trials_per_noise_level:
        raise ValueError(f"single_source_trials ({single_source_trials}) must not exceed trials_per_noise_level "
                         f"({trials_per_noise_level}): they are the first noise trials")

    def draw(n, scale=1.0, first=0, variant="", lying=0.0):
        return make_trials(lot, n, seed=seed, noise_scale=scale, p_occupied=p_occupied, jitter_m=jitter_m,
                           jitter_deg=jitter_deg, lying_rate=lying, first=first, variant=variant, noise=noise)

    numbers = [s.number for s in lot.slots]
    first_noise = n_trials
    first_lying = first_noise + trials_per_noise_level
    first_lying_first = first_lying + n_lying
    first_slots = first_lying_first + 4 * n_lying_first
    largest = max(noise_scales)
    sets = {"default": draw(n_trials, 1.0, 0, "default")}
    for scale in noise_scales:
        sets[f"noise_{scale_name(scale)}"] = draw(trials_per_noise_level, scale, first_noise, "noise")
    for variant, zeroed in SINGLE_SOURCES.items():
        sets[f"{variant}_{scale_name(largest)}"] = [
            replace(s, variant=variant, **{f: 0.0 for f in zeroed})
            for s in draw(single_source_trials, largest, first_noise, "noise")]
    sets["lying"] = draw(n_lying, 1.0, first_lying, "lying", lying=lying_rate)
    candidates = (lie_below_first_free(s, numbers) for s in draw(4 * n_lying_first, 1.0, first_lying_first,
                                                                 "lying_first"))
    sets["lying_first"] = [s for s in candidates if s.lying][:n_lying_first]
    if len(sets["lying_first"]) < n_lying_first:  # pragma: no cover - with p_occupied = 0.5, half the draws lie
        raise ValueError(f"only {len(sets['lying_first'])} of {4 * n_lying_first} draws have a taken slot below "
                         f"the first free one; raise p_occupied or lower n_lying_first ({n_lying_first})")
    slots = []
    for i, number in enumerate(numbers):
        for spec in draw(per_slot_trials, slot_noise_scale, first_slots + i * per_slot_trials, "slots"):
            taken = (set(spec.occupied) | set(numbers[:i])) - {number}
            slots.append(replace(spec, occupied=tuple(sorted(taken))))
    sets[f"slots_{scale_name(slot_noise_scale)}"] = slots
    return sets


def set_key(specs, lot_name: str, source: str) -> str:
    """What a set's saved results belong to: the package and data (``source``), the lot and the trials."""
    return hashlib.sha256(json.dumps([source, lot_name, [asdict(s) for s in specs]]).encode()).hexdigest()


def run_set(name: str, specs, trials_root, lot_name: str = "paper", client=None,
            source: str | None = None) -> tuple[pd.DataFrame, dict]:
    """Run (or resume) one set of trials in ``trials_root/name``; its table (one row a trial) and timing row.

    The directory's ``inputs.sha256`` names the code and the trials its files belong to (:func:`set_key`, with
    ``source`` the runner's :func:`parking.workflow.runner.source_hash` by default): when either has changed,
    the old files are removed first, so a table never mixes results of two versions.
    """
    if source is None:
        from parking.workflow.runner import source_hash

        source = source_hash()
    out = Path(trials_root) / name
    key = set_key(specs, lot_name, source)
    stamp = out / "inputs.sha256"
    if not (stamp.is_file() and stamp.read_text(encoding="utf-8").strip() == key):
        for old in out.glob("*.json"):
            old.unlink()
        write_text(key, stamp)
    t0, c0 = time.perf_counter(), time.process_time()
    ran = run_trials(specs, out, lot_name=lot_name, client=client)
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    table = collect(out, specs)
    if len(table) != len(specs) or not table.trial.is_unique:
        raise RuntimeError(f"{name}: {len(table)} results for {len(specs)} trials; every trial must appear once")
    timing = {"set": name, "trials": len(specs), "run now": ran, "wall time now (s)": round(elapsed, 1),
              "CPU time now (s)": round(cpu, 1) if client is None else math.nan,
              "sum of per-trial times (s)": round(float(table.wall_time_s.sum()), 1),
              "mean per trial (s)": round(float(table.wall_time_s.mean()), 3),
              "slowest trial (s)": round(float(table.wall_time_s.max()), 3)}
    return table, timing


def run_sets(sets: dict, trials_root, lot_name: str = "paper", client=None) -> tuple[dict, pd.DataFrame]:
    """:func:`run_set` for every set of :func:`trial_sets`: the tables by name and the timing table."""
    from parking.workflow.runner import source_hash

    source = source_hash()
    tables, timing = {}, []
    for name, specs in sets.items():
        tables[name], row = run_set(name, specs, trials_root, lot_name, client, source)
        timing.append(row)
    return tables, pd.DataFrame(timing)


def with_total(timing: pd.DataFrame, wall_s: float, cpu_s: float) -> pd.DataFrame:
    """The timing table with a last row for the whole notebook."""
    total = {"set": "whole notebook", "trials": int(timing.trials.sum()), "run now": int(timing["run now"].sum()),
             "wall time now (s)": round(wall_s, 1), "CPU time now (s)": round(cpu_s, 1)}
    return pd.concat([timing, pd.DataFrame([total])], ignore_index=True)


# ---------------------------------------------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------------------------------------------
# The numbers the chapter's text quotes.

def _num(x, digits: int = 2) -> str:
    """A number as the chapter prints it: at most ``digits`` decimals, no trailing zeros."""
    text = f"{float(x):.{digits}f}"
    return text.rstrip("0").rstrip(".") if "." in text else text


def _plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


def contacts_sentence(touched_trials: pd.DataFrame, where: str = "in any set or at any noise scale") -> str:
    """What the chapter says of the trials that touched a wall or a car (:func:`touched`), from the trials."""
    if touched_trials.empty:
        return " ".join(filter(None, ("no trial", where, "touched a wall or a car")))
    t = touched_trials
    scales = ", ".join(scale_name(v) for v in sorted(set(t.noise_scale)))
    sets = ", ".join(sorted(set(t.variant.fillna("default").replace("", "default"))))
    return (f"{_plural(len(t), 'trial')} touched a wall or a car ({_plural(int(t.contacts.sum()), 'contact')}; "
            f"set {sets}; noise scale {scales})")


def facts(tables: dict, lot: Lot, noise_scales, slot_noise_scale, config: MissionConfig = MissionConfig(),
          single_source_trials: int | None = None) -> dict:
    """The numbers and generated sentences of the Robustness chapter, from the trials themselves.

    ``tables`` is :func:`run_sets`'s. Every value is a string, as the chapter prints it; the book puts
    them into its text as ``{{ robustness_<key> }}`` (``parking.io.write_facts``).
    """
    largest, loud = max(noise_scales), scale_name(slot_noise_scale)
    numbers = [s.number for s in lot.slots]
    default = tables["default"]
    d = summarise(default, "default")
    noise_sets = {s: tables[f"noise_{scale_name(s)}"] for s in noise_scales}
    every = [default, *noise_sets.values(), *(tables[f"{v}_{scale_name(largest)}"] for v in SINGLE_SOURCES),
             tables["lying"], tables["lying_first"], tables[f"slots_{loud}"]]
    hit = touched(every)
    out = {
        "default_trials": f"{len(default):,}", "default_with_free": f"{d['trials'] - d['lot full']:,}",
        "default_parked": f"{d['parked']:,}", "default_rate": _num(d["success rate (%)"], 1),
        "default_interval": d["95 % interval (%)"].replace("–", " to "),
        "default_contacts_sentence": contacts_sentence(touched([default]), ""),  # "In the default set ..."
        "default_max_position_cm": _num(d["max position error (cm)"]),
        "default_max_heading_deg": _num(d["max heading error (deg)"]),
        "tolerance_position_cm": _num(100 * config.max_position_error_m),
        "tolerance_heading_deg": _num(config.max_heading_error_deg),
        "contacts_all": str(int(hit.contacts.sum())), "touched_trials": str(len(hit)),
        "contacts_sentence": contacts_sentence(hit),
        "trials_all": f"{sum(len(t) for t in every):,}",
        "largest_scale": scale_name(largest),
    }
    failing = [(s, reasons(df)) for s, df in noise_sets.items() if reasons(df)["failed"] > 0]
    if failing:
        scale, row = failing[0]
        out.update(first_failing_scale=scale_name(scale), first_failing_failed=str(row["failed"]),
                   first_failing_position_only=str(row["only the position tolerance"]))
    clean = noise_sets[min(noise_scales)]
    n = single_source_trials or min(len(tables[f"{v}_{scale_name(largest)}"]) for v in SINGLE_SOURCES)
    out["clean_position_cm"] = _num(summarise(clean.head(n), "")["median position error (cm)"])
    out["clean_tt_min"] = _num(summarise(clean.head(n), "")["median TT (min)"])
    for v in SINGLE_SOURCES:
        one = summarise(tables[f"{v}_{scale_name(largest)}"], v)
        key = v.split("_")[0]
        out[f"{key}_only_position_cm"] = _num(one["median position error (cm)"])
        out[f"{key}_only_tt_min"] = _num(one["median TT (min)"])
    chosen = chosen_slot(default).value_counts()
    out["slot1_pct"] = _num(100 * chosen.get(numbers[0], 0) / len(default), 0)
    out["slot2_pct"] = _num(100 * chosen.get(numbers[1], 0) / len(default), 0)
    slot_set = tables[f"slots_{loud}"]
    hard = per_slot(slot_set, sent_to(slot_set, numbers))
    by_kind = (100 * hard.success).groupby([lot.slot(int(n)).kind for n in hard.index]).mean()
    for kind, rate in by_kind.items():
        out[f"{kind}_success_pct"] = _num(rate, 0)
    for name, key in (("lying", "lying"), ("lying_first", "lying_first")):
        row = lying_row(tables[name], name)
        out[f"{key}_sent"] = str(row["trials sent into a car"])
        out[f"{key}_found"] = str(row["cars found by the sonar"])
        out[f"{key}_trials"] = str(row["trials"])
    return out


# ---------------------------------------------------------------------------------------------------------------
# The chapter's figures.

def noise_figure(noise: pd.DataFrame, min_success: float, config: MissionConfig = MissionConfig()):
    """Success (with its interval), final position and heading errors and travel time against the noise scale."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(9, 6.4))  # two by two: legible at the width of the book's page
    axes = axes.ravel()
    x = noise["noise scale"].to_numpy(dtype=float)
    rate = noise["success rate (%)"].to_numpy()
    axes[0].errorbar(x, rate, yerr=[rate - noise.ci_low, noise.ci_high - rate], fmt="o-", capsize=3,
                     color="tab:blue")
    axes[0].axhline(100 * min_success, color="tab:red", ls="--", lw=1, label=f"{min_success:.0%}")
    axes[0].set_ylabel("success rate (%), 95 % interval")
    axes[0].legend(fontsize=8)
    for ax, col, unit, tol in ((axes[1], "position error", "cm", 100 * config.max_position_error_m),
                               (axes[2], "heading error", "deg", config.max_heading_error_deg)):
        for stat, style in (("median", "o-"), ("95th pct", "s--"), ("max", "^:")):
            ax.plot(x, noise[f"{stat} {col} ({unit})"], style, label=stat)
        ax.axhline(tol, color="tab:red", ls="--", lw=1, label="success tolerance")
        ax.set_ylabel(f"final {col} ({unit})")
        ax.legend(fontsize=8)
    axes[3].plot(x, noise["median TT (min)"], "o-", label="median")
    axes[3].plot(x, noise["95th pct TT (min)"], "s--", label="95th pct")
    axes[3].set_ylabel("travel time TT (min)")
    axes[3].legend(fontsize=8)
    for ax in axes:
        ax.set_xlabel("noise scale (x default noise)")
        ax.set_xticks(x)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def slots_figure(lot: Lot, default: pd.DataFrame, slot_set: pd.DataFrame, slot_noise_scale,
                 config: MissionConfig = MissionConfig()):
    """Final position error per slot: the default trials by the slot chosen, the slots set by the slot sent to."""
    import matplotlib.pyplot as plt

    numbers = [s.number for s in lot.slots]
    chosen = default[default.slot.notna()]
    panels = (("default noise: the slot chosen", chosen, chosen_slot(default)),
              (f"noise {scale_name(slot_noise_scale)}: the slot sent to", slot_set, sent_to(slot_set, numbers)))
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8),
                             gridspec_kw={"width_ratios": [chosen_slot(default).nunique(), len(numbers)]})
    for ax, (label, df, by) in zip(axes, panels):
        present = sorted(set(by))
        data = [100 * df[by == n].final_position_error_m.to_numpy() for n in present]
        ax.boxplot(data, positions=range(len(present)), widths=0.6, whis=(5, 95), flierprops=dict(ms=3))
        ax.set_xticks(range(len(present)), [f"{n}\n({len(v)})" for n, v in zip(present, data)], fontsize=8)
        ax.axhline(100 * config.max_position_error_m, color="tab:red", ls="--", lw=1, label="success tolerance")
        ax.set_xlabel("slot (trials)")
        ax.set_ylabel("final position error (cm)")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def faults_figure(lot: Lot, cases, results):
    """Each fault-injection run over the lot, attempt by attempt; the attempts the sonar stopped in red."""
    import matplotlib.pyplot as plt

    from parking.plotting import draw_run

    fig, axes = plt.subplots(1, len(cases), figsize=(3.6 * len(cases), 4.6), squeeze=False)
    for ax, (free, lies, _), result in zip(axes[0], cases, results):
        for k, attempt in enumerate(result.attempts):
            draw_run(attempt, lot, ax=ax, every_s=0, numbers=(k == 0), legend=False)
            tr = attempt.trajectory
            if attempt.emergency_stop:
                ax.plot(tr.x_m, tr.y_m, color="tab:red", lw=1.6, zorder=4.5)
                ax.plot(tr.x_m.iloc[-1], tr.y_m.iloc[-1], "x", color="tab:red", ms=10, mew=2.5, zorder=7)
        ax.set_title(f"free {', '.join(map(str, free))}; rays of {', '.join(map(str, lies))} lie\n"
                     f"parked in {result.slot} after {len(result.attempts)} attempts", fontsize=9)
    handles = [plt.Line2D([], [], color="black", ls="--", lw=1), plt.Line2D([], [], color="tab:blue", lw=1.4),
               plt.Line2D([], [], color="tab:orange", lw=1.6), plt.Line2D([], [], color="tab:red", lw=1.6),
               plt.Line2D([], [], color="tab:red", marker="x", ls="none", ms=9, mew=2.5)]
    fig.legend(handles, ["planned (smoothed)", "driven", "driven in reverse", "attempt stopped by the sonar",
                         "sonar emergency stop"], loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking.studies.robustness",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True, help="directory for the per-trial result files")
    parser.add_argument("--noise-scale", type=float, default=1.0)
    parser.add_argument("--lying-rate", type=float, default=0.0)
    args = parser.parse_args(argv)
    lot = load_lot("paper")
    try:
        specs = make_trials(lot, args.trials, args.seed, args.noise_scale, lying_rate=args.lying_rate)
    except ValueError as exc:
        parser.error(str(exc))
    ran = run_trials(specs, args.out)
    table = collect(args.out, specs)
    print(f"{len(table)} trials in {args.out} ({ran} run now); success {table.success.mean():.1%}, "
          f"contacts {int(table.contacts.sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
