"""The parking mission of Section 3.2: find a free slot, plan, smooth, drive, park.

1. Read the IR ray of every slot (:class:`parking.sensors.SlotRays`); the
   mission learns occupancy from the rays alone.
2. Choose the free slot with the lowest number, "closer to the entrance", and
   the way of parking its kind allows: forward or backward (the caller's
   choice) for a perpendicular slot, parallel otherwise. A full lot is reported.
3. Plan from the robot's pose to the manoeuvre's entry pose in configuration
   space and smooth the path (:mod:`parking.planner`); the CPU time of A*
   plus smoothing is the PGT.
4. Drive the path and the manoeuvre in the physics world (:mod:`parking.closedloop`),
   reading the pose from GPS and gyroscope, until the route is done or time
   runs out, and judge the result (:func:`judge`).

This module only wires those pieces together. :func:`park` does steps 3-4 for
a given slot; :func:`run_scenario` does all of them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import pandas as pd

from . import metrics as metrics_
from .closedloop import Leg, back_out, drive_route
from .config import FACING_PAIRINGS, SONAR_CLEARANCE_M, ManoeuvreConfig, MissionConfig
from .control import Follower
from .manoeuvres import Manoeuvre, plan_manoeuvre
from .planner import WorldPlan, cspace, plan_route, warm_kernels
from .robot import footprint_world
from .route import Drive
from .scene import WAYS, Lot, Pose, Slot, load_lot
from .sensors import PoseSensor, SlotRays, SonarRing
from .sim import Contact, World

PERPENDICULAR_WAYS = ("forward", "backward")


class LotFull(Exception):
    """Every slot's ray reports a car: there is nowhere to park."""


@dataclass
class ParkingRun:
    """One parking: what was asked, what happened and what it measured."""

    slot: int
    way: str
    success: bool
    failure: str                      # "" on success, otherwise why not
    metrics: metrics_.Metrics
    trajectory: pd.DataFrame = field(repr=False)
    plan: WorldPlan = field(repr=False)
    manoeuvre: Manoeuvre = field(repr=False)
    contacts: list[Contact] = field(repr=False)
    lines_crossed: tuple[int, ...] = field(repr=False)
    occupied: tuple[int, ...] = ()
    seed: int = 0
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0          # simulation loop only, after planning
    config: MissionConfig = field(default_factory=MissionConfig, repr=False)
    emergency_stop: str = ""          # why the sonar stopped the robot, if it did
    stopped_in_segment: int = -1      # the route segment it was stopped in (0: the planned path)

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def summary(self) -> dict:
        """The run as one flat dict: what the command line's --json prints."""
        out = {"slot": self.slot, "way": self.way, "success": self.success, "failure": self.failure,
               "occupied": list(self.occupied), "seed": self.seed}
        out.update(asdict(self.metrics))
        out["emergency_stop"] = self.emergency_stop
        out["real_time_factor"] = self.real_time_factor
        return out


@dataclass
class ScenarioResult:
    free: tuple[int, ...]
    readings: dict[int, bool]             # what the rays reported (after any injected fault)
    slot: int | None
    way: str | None
    run: ParkingRun | None                # the last attempt
    attempts: list = field(default_factory=list)       # every attempt, in order
    found_occupied: list = field(default_factory=list) # slots the rays called free but the sonar found taken
    full: str = ""                        # why there was nowhere to park, when there was not


def choose_slot(lot: Lot, readings: dict[int, bool], way: str = "forward") -> tuple[int, str]:
    """The free slot with the lowest number and its way of parking; :class:`LotFull` if none is free.

    ``way`` is how to park a perpendicular slot (forward or backward); a parallel slot is parked parallel.
    """
    if way not in PERPENDICULAR_WAYS:
        raise ValueError(f"way must be forward or backward; got {way!r}")
    free = sorted(n for n, taken in readings.items() if not taken)
    if not free:
        raise LotFull(f"lot {lot.name!r} is full: all {len(readings)} slot sensors report a car")
    slot = lot.slot(free[0])
    return slot.number, (way if slot.kind == "perpendicular" else "parallel")


def _slot(lot: Lot, number) -> Slot:
    numbers = [s.number for s in lot.slots]
    if isinstance(number, bool) or not isinstance(number, (int, np.integer)) or int(number) not in numbers:
        raise ValueError(f"slot {number!r}: lot {lot.name!r} has slots {min(numbers)} to {max(numbers)}")
    return lot.slot(int(number))


def slot_numbers(lot: Lot, values, what: str) -> tuple[int, ...]:
    """Validated, sorted, distinct slot numbers; ValueError naming ``what`` and the bad entry otherwise."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ValueError(f"{what} must be a list of slot numbers; got {values!r}")
    numbers = {s.number for s in lot.slots}
    out = set()
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ValueError(f"{what}: {v!r} is not a slot number")
        if int(v) not in numbers:
            raise ValueError(f"{what}: slot {int(v)} is not in lot {lot.name!r} (slots {min(numbers)} to {max(numbers)})")
        out.add(int(v))
    return tuple(sorted(out))


def facing_slot(lot: Lot, number: int, way: str, config: ManoeuvreConfig) -> Slot | None:
    """The perpendicular slot facing parallel slot ``number`` under ``config.facing_pairing``, when
    ``config.parallel_path`` is "facing_slot" (None otherwise, or for a perpendicular parking)."""
    if way != "parallel" or config.parallel_path != "facing_slot":
        return None
    pairs = dict(FACING_PAIRINGS[config.facing_pairing])
    if number not in pairs:
        raise ValueError(f"slot {number} has no facing slot in the pairing {config.facing_pairing!r} "
                         f"(it pairs slots {', '.join(map(str, sorted(pairs)))})")
    return lot.slot(pairs[number])


def park(lot: Lot | str, slot: int, way: str, occupied=(), seed: int = 0,
         config: MissionConfig = MissionConfig(), start_pose: Pose | None = None) -> ParkingRun:
    """Plan from the entrance (or ``start_pose``) and park in ``slot`` the way ``way`` says.

    ``occupied`` slots hold parked cars; the target slot must not be one of
    them. ``seed`` drives the sensor noise, if the configuration has any.
    """
    lot = load_lot(lot) if not isinstance(lot, Lot) else lot
    target_slot = _slot(lot, slot)
    occupied = slot_numbers(lot, occupied, "occupied")
    if target_slot.number in occupied:
        raise ValueError(f"slot {target_slot.number} is occupied; it cannot be parked in")
    facing = facing_slot(lot, target_slot.number, way, config.manoeuvre)
    manoeuvre = plan_manoeuvre(target_slot, way, config.manoeuvre, facing)
    world = World(lot, occupied, start_pose, config.robot, config.dynamics, config.sim)
    return _drive(world, target_slot, manoeuvre, seed, config)


def run_scenario(lot: Lot | str, free, way: str = "forward", seed: int = 0,
                 config: MissionConfig = MissionConfig(), ray_faults: dict | None = None,
                 start_pose: Pose | None = None) -> ScenarioResult:
    """The paper's scenarios: cars in every slot but ``free``; the mission chooses where to park.

    ``way`` is how a perpendicular slot is parked (forward or backward).
    ``ray_faults`` maps slot numbers to what their ray wrongly reports
    (``{5: False}``: slot 5's ray says free whatever stands there). When the
    robot then finds a car in the slot it chose, the sonar stops it; it backs
    out, marks the slot taken and plans to the next free slot. A full lot
    gives a result with ``slot = None`` and no run.
    """
    lot = load_lot(lot) if not isinstance(lot, Lot) else lot
    free = slot_numbers(lot, free, "free")
    ray_faults = dict(ray_faults or {})
    slot_numbers(lot, ray_faults, "ray_faults")
    faults = {int(n): bool(v) for n, v in ray_faults.items()}
    occupied = [s.number for s in lot.slots if s.number not in free]
    world = World(lot, occupied, start_pose, config.robot, config.dynamics, config.sim)
    readings = SlotRays(world).read()
    readings.update(faults)
    attempts, found = [], []
    base_seed = [int(v) for v in seed] if isinstance(seed, (list, tuple)) else [int(seed)]
    while True:
        known = {n: (taken or n in found) for n, taken in readings.items()}
        try:
            number, chosen_way = choose_slot(lot, known, way)
        except LotFull as exc:
            last = attempts[-1] if attempts else None
            return ScenarioResult(free, readings, None, None, last, attempts, found, str(exc))
        manoeuvre = plan_manoeuvre(lot.slot(number), chosen_way, config.manoeuvre,
                                   facing_slot(lot, number, chosen_way, config.manoeuvre))
        run = _drive(world, lot.slot(number), manoeuvre, base_seed + [len(attempts)], config)
        attempts.append(run)
        if not (run.emergency_stop and run.stopped_in_segment >= 1):
            return ScenarioResult(free, readings, number, chosen_way, run, attempts, found)
        # Stopped inside the manoeuvre: something stands in the slot the rays called free.
        found.append(number)
        back_out(world, run, config, base_seed + [len(attempts), 1])


def footprint_inside(slot: Slot, pose, config: MissionConfig = MissionConfig()) -> bool:
    """Whether the robot's whole footprint at ``pose`` lies inside the slot's rectangle."""
    pts = footprint_world(pose, config.robot)
    (x0, y0), (x1, y1) = slot.polygon_m.min(axis=0), slot.polygon_m.max(axis=0)
    return bool(np.all((pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)))


def judge(slot: Slot, final_pose, metrics: metrics_.Metrics, leg: Leg, follower: Follower,
          contacts: list[Contact], config: MissionConfig) -> list[str]:
    """Why a parking failed, one reason an entry; empty when it succeeded.

    A parking succeeds when the route was driven to its end without an
    emergency stop or a contact, the whole footprint ends inside the slot, and
    the final pose is within ``max_position_error_m`` and ``max_heading_error_deg``
    of the slot's target pose.
    """
    failures = []
    if leg.emergency_stop:
        failures.append(f"emergency stop in segment {follower.index} ({follower.segment.name}): {leg.emergency_stop}")
    elif not follower.done:
        failures.append(f"did not finish the route within {config.sim.max_time_s:g} s "
                        f"(stuck in segment {follower.index}: {follower.segment.name})")
    if contacts:
        failures.append(f"{len(contacts)} contact(s), first with {contacts[0].what} {contacts[0].index} "
                        f"at t = {contacts[0].time_s:.2f} s")
    if not footprint_inside(slot, final_pose, config):
        failures.append("the footprint is not inside the slot")
    if metrics.final_position_error_m > config.max_position_error_m:
        failures.append(f"position error {metrics.final_position_error_m * 100:.1f} cm")
    if metrics.final_heading_error_deg > config.max_heading_error_deg:
        failures.append(f"heading error {metrics.final_heading_error_deg:.1f} deg")
    return failures


def _blocked(grid, pose: Pose) -> bool:
    """Whether ``pose`` lies on an obstacle cell of ``grid`` (False when it is off the grid)."""
    try:
        return bool(grid.occupancy[grid.cell((pose.x_m, pose.y_m))])
    except ValueError:
        return False


def _drive(world: World, slot: Slot, manoeuvre: Manoeuvre, seed, config: MissionConfig) -> ParkingRun:
    warm_kernels()
    lot, robot = world.lot, world.robot
    grid = cspace(lot, world.occupied, config)
    start = robot.pose
    contacts_before, crossings_before = len(world.log.contacts), world.log.line_crossings
    energy_before, braking_before = robot.wheels.energy_j, robot.wheels.braking_j
    if _blocked(grid, manoeuvre.entry) and manoeuvre.way == "forward" and config.manoeuvre.forward_path == "into_slot":
        # The camera sees something in the slot the rays called free: the path cannot end inside it. Plan to
        # the slot's mouth instead (the earlier reading), so that the sonar finds what stands there, as before.
        manoeuvre = plan_manoeuvre(slot, "forward", replace(config.manoeuvre, forward_path="to_mouth"))
    route = plan_route(grid, start, manoeuvre.entry.as_tuple(), config.planner)
    target = manoeuvre.target
    if not route.found:
        empty = pd.DataFrame({c: [] for c in metrics_.TRAJECTORY_COLUMNS})
        m = metrics_.Metrics(0.0, 0.0, 0.0, 0.0, 0.0, 1e3 * route.pgt_s, 0.0, 0.0, math.nan, math.nan, 0, 0)
        return ParkingRun(slot.number, manoeuvre.way, False, "no path from the start to the slot on the grid", m,
                          empty, route, manoeuvre, [], (), world.occupied, seed, 0.0, 0.0, config)

    path = np.vstack([np.array(start[:2]), route.smoothed_m[1:]]) if len(route.smoothed_m) > 1 else route.smoothed_m
    if len(path) < 2:
        path = np.vstack([start[:2], manoeuvre.entry.as_tuple()[:2]])
    segments = [Drive(path, 1, config.control.cruise_speed_m_s, "path")] + list(manoeuvre.segments)
    follower = Follower(segments, config.control, config.manoeuvre.min_turn_radius_m)
    seeds = np.random.SeedSequence(seed if isinstance(seed, (list, tuple)) else [int(seed)]).spawn(2)
    sensor = PoseSensor(robot, config.gps_sigma_m, config.gyro_sigma_rad, seeds[0])
    sonar = SonarRing(world, config.safety.max_range_m) if config.safety.sonar else None
    sim_start = world.time_s
    leg = drive_route(world, follower, sensor, config, target, np.random.default_rng(seeds[1]), sonar)
    trajectory = pd.DataFrame(leg.rows, columns=list(metrics_.TRAJECTORY_COLUMNS))
    contacts = list(world.log.contacts[contacts_before:])
    m = metrics_.compute(trajectory, target, route.pgt_s, robot.wheels.energy_j - energy_before,
                         robot.wheels.braking_j - braking_before, len(contacts),
                         world.log.line_crossings - crossings_before, step_m=lot.camera.m_per_px, path_xy=path)
    failures = judge(slot, robot.pose, m, leg, follower, contacts, config)
    if leg.emergency_stop and follower.index == 0 and failures:
        failures[0] += sonar_stop_hint(world, robot.pose, config)
    return ParkingRun(slot.number, manoeuvre.way, not failures, "; ".join(failures), m, trajectory, route,
                      manoeuvre, contacts, tuple(sorted(world.log.lines_crossed)), world.occupied, seed,
                      world.time_s - sim_start, leg.wall_s, config, leg.emergency_stop,
                      follower.index if leg.emergency_stop else -1)


def sonar_stop_hint(world: World, pose, config: MissionConfig) -> str:
    """What to say after a sonar stop on the planned path, when the lot's geometry says why; "" otherwise.

    The stop the book's Other lots chapter found on generated lots: the path
    runs onto a bare wall at an angle and the planner's clearance leaves the
    front sonars inside their stopping reach. The hint names the nearest wall
    and the clearance that removed every such stop there
    (:data:`~parking.config.SONAR_CLEARANCE_M`). A parked car nearer than any
    wall, or a clearance already that large, gets no hint: the geometry does
    not show this cause.
    """
    clearance = config.planner.clearance_m
    if clearance >= SONAR_CLEARANCE_M:
        return ""
    x, y = pose[0], pose[1]

    def distance_m(poly) -> float:
        (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
        return math.hypot(max(x0 - x, 0.0, x - x1), max(y0 - y, 0.0, y - y1))

    walls = [(distance_m(w), i) for i, w in enumerate(world.lot.walls)]
    cars = [distance_m(world.lot.car_polygon(n)) for n in world.occupied]
    nearest_wall, i = min(walls)
    if cars and min(cars) <= nearest_wall:
        return ""
    names = world.lot.wall_names
    wall = names[i] if i < len(names) else f"wall {i + 1}"
    return (f"; the planned path runs onto {wall} ({nearest_wall:.2f} m from the robot's centre), closer than "
            f"the sonar's stopping reach with a planner clearance of {clearance:g} m: a clearance of "
            f"{SONAR_CLEARANCE_M:g} m (--clearance-m {SONAR_CLEARANCE_M:g}, PlannerConfig.clearance_m) removed "
            f"every such stop on the book's generated lots")


def table1_pairs(lot: Lot) -> list[tuple[int, str]]:
    """Every (slot, way of parking) pair the lot allows, in slot order: Table 1's 22 rows for the paper lot."""
    return [(s.number, way) for s in lot.slots for way in WAYS if way in s.ways_of_parking]
