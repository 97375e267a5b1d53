"""Randomised parking trials that survive being killed: the robustness study.

Each trial is drawn from its own seed (``[seed, trial]``), so a trial's
parameters and result never depend on which other trials ran, in which
order, or on which worker:

* a random occupancy pattern (each slot taken with probability
  ``p_occupied``);
* a start pose jittered around the entrance (``jitter_m`` along and across
  the entrance, ``jitter_deg`` in heading), redrawn until the robot stands
  clear of the walls;
* GPS, gyroscope and wheel-speed noise (the defaults times ``noise_scale``);
* optionally, with probability ``lying_rate``, one taken slot whose ray
  wrongly reports it free.

The mission then reads the rays, chooses, plans, drives and parks
(:func:`parking.mission.run_scenario`). Every finished trial is written at
once to its own small JSON file, atomically (temporary file, then rename), in
the output directory; a rerun skips the trials already there, so a run killed
halfway resumes where it stopped, and no trial is lost or counted twice.
:func:`collect` gathers the files into one table.

    python -m parking.montecarlo --trials 1000 --out data/results/montecarlo
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from .config import MissionConfig
from .mission import run_scenario
from .robot import footprint_world
from .scene import Lot, Pose, load_lot
from .workflow.results import write_text

# Noise at noise_scale = 1: a decimetre-class indoor positioning system and a MEMS gyro.
GPS_SIGMA_M = 0.005
GYRO_SIGMA_DEG = 0.3
WHEEL_SPEED_SIGMA = 0.02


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


def _clear_of_walls(lot: Lot, pose) -> bool:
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
                variant: str = "") -> list[TrialSpec]:
    """``n`` trial specifications, numbered from ``first``, each drawn from the seed ``[seed, trial]``."""
    if n < 0 or not (0 <= p_occupied <= 1) or not (0 <= lying_rate <= 1) or noise_scale < 0:
        raise ValueError("n >= 0, 0 <= p_occupied <= 1, 0 <= lying_rate <= 1 and noise_scale >= 0 are required")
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
            if _clear_of_walls(lot, (x, y, math.radians(heading))):
                break
        else:  # pragma: no cover - the jitter is far smaller than the entrance
            x, y, heading = base.x_m, base.y_m, math.degrees(base.heading_rad)
        lying = ()
        if occupied and rng.random() < lying_rate:
            lying = (int(rng.choice(occupied)),)
        specs.append(TrialSpec(trial, seed, occupied, float(x), float(y), float(heading),
                               GPS_SIGMA_M * noise_scale, GYRO_SIGMA_DEG * noise_scale,
                               WHEEL_SPEED_SIGMA * noise_scale, lying, float(noise_scale), variant))
    return specs


def run_trial(spec: TrialSpec, lot: Lot | str = "paper", config: MissionConfig = MissionConfig()) -> dict:
    """One trial as a flat row; never raises (an error is recorded in the row)."""
    lot = load_lot(lot) if not isinstance(lot, Lot) else lot
    row = asdict(spec)
    row["occupied"] = ",".join(map(str, spec.occupied))
    row["lying"] = ",".join(map(str, spec.lying))
    t0 = time.perf_counter()
    try:
        unknown = sorted(set(spec.occupied) - {s.number for s in lot.slots})
        if unknown:
            raise ValueError(f"trial {spec.trial}: occupied slots {unknown} are not in lot {lot.name!r}")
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
            found_occupied=",".join(map(str, result.found_occupied)), attempts=len(attempts),
            emergency_stops=sum(1 for a in attempts if a.emergency_stop),
            success=bool(result.slot is not None and last is not None and last.success),
            failure="" if last is None else last.failure,
            contacts=sum(a.metrics.contacts for a in attempts),
            line_crossings=sum(a.metrics.line_crossings for a in attempts),
            final_position_error_m=math.nan if result.slot is None else last.metrics.final_position_error_m,
            final_heading_error_deg=math.nan if result.slot is None else last.metrics.final_heading_error_deg,
            td_cm=sum(a.metrics.td_cm for a in attempts), tt_min=sum(a.metrics.tt_min for a in attempts),
            pgt_ms=sum(a.metrics.pgt_ms for a in attempts), error="")
    except Exception as exc:  # noqa: BLE001 - a failed trial is a row, the others carry on
        row.update(lot_full=False, slot=None, way=None, found_occupied="", attempts=0, emergency_stops=0,
                   success=False, failure="", contacts=0, line_crossings=0, final_position_error_m=math.nan,
                   final_heading_error_deg=math.nan, td_cm=math.nan, tt_min=math.nan, pgt_ms=math.nan,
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


def run_trials(specs, out_dir, lot_name="paper", client=None, progress=None) -> int:
    """Run every pending trial (on a Dask ``client`` if given) and save each as it finishes; returns how many ran."""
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

    futures = client.map(_run_and_save, todo, out_dir=str(out_dir), lot_name=lot_name, pure=False)
    for future in as_completed(futures):
        future.result()
        if progress:
            progress(1)
    return len(todo)


def collect(out_dir, specs=None) -> pd.DataFrame:
    """Every saved trial (or only those of ``specs``), one row each, in trial order."""
    out_dir = Path(out_dir)
    files = ([_path(out_dir, s) for s in specs] if specs is not None
             else sorted(p for p in out_dir.glob("*.json") if not p.name.startswith(".")))
    rows = [json.loads(p.read_text(encoding="utf-8")) for p in files if p.is_file()]
    table = pd.DataFrame(rows)
    if len(table):
        table = table.sort_values(["variant", "trial"], kind="stable").reset_index(drop=True)
    return table


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking.montecarlo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True, help="directory for the per-trial result files")
    parser.add_argument("--noise-scale", type=float, default=1.0)
    parser.add_argument("--lying-rate", type=float, default=0.0)
    args = parser.parse_args(argv)
    lot = load_lot("paper")
    specs = make_trials(lot, args.trials, args.seed, args.noise_scale, lying_rate=args.lying_rate)
    ran = run_trials(specs, args.out)
    table = collect(args.out, specs)
    print(f"{len(table)} trials in {args.out} ({ran} run now); success {table.success.mean():.1%}, "
          f"contacts {int(table.contacts.sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
