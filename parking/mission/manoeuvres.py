"""Forward, backward and parallel parking as sequences of segments (Section 3.2).

The paper's robot parks forward or backward in slots 1-4 and 11-14 and in
parallel in slots 5-10, and its path for backward parking "has to be in front
of" the slot. A :class:`Manoeuvre` says where the planned path must end (its
``entry`` pose, the planner's goal) and which segments then take the robot
from there to the slot's target pose.

With ``min_turn_radius_m = 0`` (the default, the Pioneer turning on the spot
as in the paper's VREP scene)

* forward (``ManoeuvreConfig.forward_path = "into_slot"``, the default): the
  planned path ends at the slot's centre, between its lines, as Section 4 has
  it ("to the closest available slot"); the robot drives it in one go and only
  squares up. With ``"to_mouth"`` (the earlier reading) it ends in front of the
  slot, as below, and the robot turns to face the slot, drives straight in,
  squares up;
* backward: the path ends in front of the slot, on its centre line ("the
  generated path for backward parking has to be in front of a parking lot");
  turn to face away from it, reverse straight in, square up;
* parallel: stop beyond the slot, close to it, and reverse along an S of two
  equal circular arcs that ends just behind the slot's centre, heading along
  the kerb; pull forward to the centre; square up.

With a positive radius the robot moves as a car does, on arcs no tighter
than the radius and never on the spot: a straight lead-in, a quarter circle
into the slot's axis and a straight run in (forward: the path ends before the
slot; backward: it ends past the slot and the robot reverses), and the same S
with arcs no tighter than the radius for parallel parking.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from parking.config import ManoeuvreConfig
from parking.geometry import wrap_angle
from parking.sim.route import Drive, Turn
from parking.lot.model import SIDES, WAYS, Pose, Slot


@dataclass(frozen=True)
class Manoeuvre:
    slot: int
    way: str                     # forward, backward or parallel
    entry: Pose                  # where the planned path must end (the planner's goal)
    segments: tuple              # Drive and Turn segments from entry to target
    target: Pose                 # the slot's target pose
    path_into_slot: bool = False # the planned path itself runs into the slot (forward, into_slot); else it ends outside


def _cross(a, b) -> float:
    """z component of the cross product of two plane vectors (> 0: b is counter-clockwise of a)."""
    return float(a[0] * b[1] - a[1] * b[0])


def _arc(centre, radius_m: float, start_angle: float, sweep_rad: float, step_m: float = 0.01) -> np.ndarray:
    n = max(int(math.ceil(abs(sweep_rad) * radius_m / step_m)), 2)
    a = start_angle + np.linspace(0.0, sweep_rad, n + 1)
    return np.column_stack([centre[0] + radius_m * np.cos(a), centre[1] + radius_m * np.sin(a)])


def _s_curve(start, t, u, lateral_m: float, radius_m: float) -> tuple[np.ndarray, float]:
    """An S of two equal arcs from ``start`` that ends ``lateral_m`` along u, moving along -t.

    Returns the points and the distance along -t that the S covers. Each arc
    turns by phi with cos(phi) = 1 - lateral / (2 radius).
    """
    phi = math.acos(1.0 - lateral_m / (2.0 * radius_m))
    back = -t
    # First arc: moving along -t, curving towards u. Its centre lies a radius along u from the start.
    c1 = start + radius_m * u
    a1 = math.atan2(*(start - c1)[::-1])
    turn1 = math.copysign(phi, _cross(back, u))
    first = _arc(c1, radius_m, a1, turn1)
    mid = first[-1]
    # Second arc: the mirror image, curving back until the motion is along -t again.
    c2 = 2 * mid - c1
    a2 = math.atan2(*(mid - c2)[::-1])
    second = _arc(c2, radius_m, a2, -turn1)
    pts = np.vstack([first, second[1:]])
    return pts, 2.0 * radius_m * math.sin(phi)


def plan_manoeuvre(slot: Slot, way: str, config: ManoeuvreConfig = ManoeuvreConfig(),
                   facing: Slot | None = None) -> Manoeuvre:
    """The entry pose and segments that park in ``slot`` the way ``way`` says.

    With ``config.parallel_path = "facing_slot"`` a parallel parking needs ``facing``, the perpendicular slot
    facing ``slot`` (``config.facing_pairing``; :func:`parking.mission.facing_slot` finds it in a lot).
    """
    if way not in WAYS:
        raise ValueError(f"unknown way of parking {way!r}; choose from {', '.join(WAYS)}")
    if way not in slot.ways_of_parking:
        raise ValueError(f"slot {slot.number} is {slot.kind}: it can be parked {' or '.join(slot.ways_of_parking)}, "
                         f"not {way}")
    radius = config.min_turn_radius_m
    if not (math.isfinite(radius) and radius >= 0):
        raise ValueError(f"min_turn_radius_m must be a finite number >= 0; got {radius}")
    n = np.array(SIDES[slot.opening], dtype=float)        # out of the slot, into the aisle
    t = np.array(SIDES[slot.travel], dtype=float)         # along the aisle, the way the robot drives
    u = -n                                                # into the slot
    target = slot.poses[way]
    centre = np.array([target.x_m, target.y_m])
    approach = np.array([slot.approach.x_m, slot.approach.y_m])
    travel_heading = math.atan2(t[1], t[0])
    into_heading = math.atan2(u[1], u[0])
    depth_to_centre = float((approach - centre) @ n)      # aisle centre line to slot centre

    if way in ("forward", "backward"):
        sign = 1 if way == "forward" else -1
        if radius == 0 and way == "forward" and config.forward_path == "into_slot":
            # The planned path itself runs into the slot, to its centre; only squaring up is left.
            return Manoeuvre(slot.number, way, Pose(*centre, into_heading),
                             (Turn(target.heading_rad, "square up"),), target, path_into_slot=True)
        if radius == 0:
            heading = into_heading if way == "forward" else wrap_angle(into_heading + math.pi)
            segments = (Turn(heading, "turn to the slot"), Drive(np.vstack([approach, centre]), sign, name=f"{way} in"),
                        Turn(target.heading_rad, "square up"))
            return Manoeuvre(slot.number, way, Pose(*approach, travel_heading), segments, target)
        if radius > depth_to_centre:
            raise ValueError(f"min_turn_radius_m {radius} m exceeds the {depth_to_centre:.3f} m from the aisle's "
                             f"centre line to slot {slot.number}'s centre")
        # Forward: arc starts a radius before the slot's axis; backward: a radius past it, driven in reverse.
        arc_start = approach - sign * radius * t
        entry = arc_start - sign * config.lead_in_m * t
        c = arc_start + radius * u
        a0 = math.atan2(*(arc_start - c)[::-1])
        sweep = math.copysign(math.pi / 2, _cross(sign * t, u))
        arc = _arc(c, radius, a0, sweep)
        points = np.vstack([entry, arc, centre])
        segments = (Drive(points, sign, name=f"{way} in"),)
        return Manoeuvre(slot.number, way, Pose(*entry, travel_heading), segments, target)

    # Parallel: stop beyond the slot, parallel_offset_m out from its mouth, then reverse along an S.
    half_depth = abs(float(np.ptp(slot.polygon_m, axis=0) @ n)) / 2
    lateral = config.parallel_offset_m + half_depth
    arc_radius = max(radius, config.parallel_arc_radius_m)
    if lateral > 2 * arc_radius:
        raise ValueError(f"slot {slot.number}: an S with {arc_radius} m arcs cannot shift the robot {lateral:.3f} m")
    # The S ends a little behind the centre; pulling forward to the centre then straightens the robot,
    # as a driver does after reversing in.
    settle = config.parallel_settle_m
    start_guess = centre + lateral * n
    s_points, length_along = _s_curve(start_guess, t, u, lateral, arc_radius)
    shift = (length_along - settle) * t
    start = start_guess + shift
    s_points = s_points + shift
    segments = [Drive(s_points, -1, name="parallel in"), Drive(np.vstack([s_points[-1], centre]), 1, name="pull forward")]
    if radius == 0:
        segments = [Turn(travel_heading, "line up")] + segments + [Turn(target.heading_rad, "square up")]
    if config.parallel_path == "facing_slot" and radius == 0:
        if facing is None:
            raise ValueError(f"slot {slot.number}: parallel_path 'facing_slot' needs the facing slot (facing=...)")
        # The path ends where the facing slot's backward path does; the robot drives on along the aisle
        # (in reverse if that point lies beyond the S's start) to where the S begins.
        entry = np.array([facing.approach.x_m, facing.approach.y_m])
        sign = 1 if float((start - entry) @ t) >= 0 else -1
        heading = travel_heading if sign > 0 else wrap_angle(travel_heading + math.pi)
        segments = [Turn(heading, "along the aisle"), Drive(np.vstack([entry, start]), sign, name="to the S")] + segments
        return Manoeuvre(slot.number, way, Pose(*entry, travel_heading), tuple(segments), target)
    return Manoeuvre(slot.number, way, Pose(*start, travel_heading), tuple(segments), target)
