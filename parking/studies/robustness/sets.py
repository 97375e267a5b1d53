"""The notebook's sets of trials, each run (or resumed) in its own directory under a stamp that invalidates stale results."""

from __future__ import annotations


import hashlib
import json
import math
import time
from dataclasses import asdict, replace
from pathlib import Path

import pandas as pd

from parking.lot.model import Lot
from parking.io import write_text
from parking.studies.robustness.cache import collect, run_trials
from parking.studies.robustness.trials import TrialNoise, TrialSpec, make_trials



# ----------- sets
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
    ``source`` :func:`parking.io.source_hash` by default): when either has changed,
    the old files are removed first, so a table never mixes results of two versions.
    """
    if source is None:
        from parking.io import source_hash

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
    from parking.io import source_hash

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
