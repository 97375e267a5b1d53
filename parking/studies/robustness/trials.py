"""One robustness trial: its random conditions (:class:`TrialSpec`, drawn from ``[seed, trial]``) and its run over every attempt."""

from __future__ import annotations


import math
import time
from dataclasses import asdict, dataclass, replace

import numpy as np

from parking.config import MissionConfig, NonNegative, _p, _record
from parking.mission.scenario import run_scenario
from parking.vehicle import footprint_world
from parking.lot.model import Lot, Pose, load_lot



# ----------- trials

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
