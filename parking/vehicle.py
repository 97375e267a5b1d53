"""The vehicle, in one place: dimensions, footprint polygon and turning limit.

The paper's robot is the Pioneer 3-DX (Section 3; :class:`parking.config.Pioneer3DX`
holds its datasheet dimensions with their sources). It turns on the spot. The
car-like planners (Hybrid A*, the TPCAP benchmark) need a vehicle with a
minimum turning radius: :class:`Vehicle`, referenced at its rear axle, and
:func:`pioneer_vehicle`, the Pioneer's body seen as such a car. The physics
robot (:mod:`parking.sim.robot`), the mission's judge, the plots and Hybrid A*
all take their footprint from :func:`footprint_m` and :func:`footprint_world`,
so that what is planned, simulated and judged is one body.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields

import numpy as np

from parking.config import Pioneer3DX
from parking.geometry import Pose, as_pose

__all__ = ["Pioneer3DX", "Vehicle", "footprint_m", "footprint_world", "pioneer_vehicle"]


@dataclass(frozen=True)
class Vehicle:
    """A car-like vehicle; the reference point is the centre of the rear axle.

    The footprint is the rectangle from -rear_overhang_m to wheelbase_m +
    front_overhang_m along the heading and +-width_m / 2 across it.
    """

    wheelbase_m: float = 2.8
    front_overhang_m: float = 0.96
    rear_overhang_m: float = 0.929
    width_m: float = 1.942
    max_steer_rad: float = 0.75

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if (isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real)
                    or not math.isfinite(value)):
                raise ValueError(f"{f.name} must be a finite number; got {value!r}")
            object.__setattr__(self, f.name, float(value))
        if self.wheelbase_m <= 0 or self.width_m <= 0:
            raise ValueError(f"wheelbase_m and width_m must be > 0; got {self.wheelbase_m!r}, {self.width_m!r}")
        if self.front_overhang_m < 0 or self.rear_overhang_m < 0:
            raise ValueError("front_overhang_m and rear_overhang_m must be >= 0")
        if not 0 < self.max_steer_rad < math.pi / 2:
            raise ValueError(f"max_steer_rad must be in (0, pi/2); got {self.max_steer_rad!r}")

    @property
    def min_turn_radius_m(self) -> float:
        return self.wheelbase_m / math.tan(self.max_steer_rad)

    @property
    def front_m(self) -> float:
        """Distance from the rear axle to the front bumper."""
        return self.wheelbase_m + self.front_overhang_m

    @property
    def length_m(self) -> float:
        return self.front_m + self.rear_overhang_m


def _pioneer_outline_m(robot: Pioneer3DX) -> np.ndarray:
    """The Pioneer's body outline in the robot frame (x forward), counter-clockwise (8, 2).

    A rectangle of the datasheet's length and width whose corners are cut so
    that every vertex lies on the swing circle.
    """
    hl, hw, r = robot.length_m / 2, robot.width_m / 2, robot.swing_radius_m
    if r >= math.hypot(hl, hw):  # a swing circle round the whole rectangle: no chamfer needed
        return np.array([[hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
    if r <= max(hl, hw):
        raise ValueError(f"swing_radius_m ({r}) must exceed half the length and half the width of the body")
    y_at_front = math.sqrt(r * r - hl * hl)   # where the chamfer meets the front and rear faces
    x_at_side = math.sqrt(r * r - hw * hw)    # where it meets the sides
    return np.array([
        [hl, -y_at_front], [hl, y_at_front], [x_at_side, hw], [-x_at_side, hw],
        [-hl, y_at_front], [-hl, -y_at_front], [-x_at_side, -hw], [x_at_side, -hw],
    ])


def footprint_m(body: Pioneer3DX | Vehicle = Pioneer3DX()) -> np.ndarray:
    """The body's outline in its own frame (x forward, counter-clockwise): the Pioneer's chamfered rectangle
    (8, 2) about its centre, or a :class:`Vehicle`'s rectangle (4, 2) about its rear axle."""
    if isinstance(body, Vehicle):
        half = body.width_m / 2
        return np.array([(-body.rear_overhang_m, -half), (body.front_m, -half), (body.front_m, half),
                         (-body.rear_overhang_m, half)])
    return _pioneer_outline_m(body)


def footprint_world(pose, body: Pioneer3DX | Vehicle = Pioneer3DX()) -> np.ndarray:
    """:func:`footprint_m` placed at a pose (x, y, heading) in metres, as world points.

    ``pose`` may also be a row of a planned trajectory whose first three entries are the pose (Hybrid A*'s
    poses carry the direction of travel fourth).
    """
    if not isinstance(pose, Pose) and np.ndim(pose) == 1 and len(pose) > 3:
        pose = pose[:3]
    x, y, theta = as_pose(pose)
    c, s = math.cos(theta), math.sin(theta)
    local = footprint_m(body)
    return np.column_stack([x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]])


def pioneer_vehicle(radius_m: float, robot: Pioneer3DX = Pioneer3DX()) -> Vehicle:
    """The Pioneer's body rectangle as a car with minimum turning radius ``radius_m``, referenced at its centre."""
    if isinstance(radius_m, bool) or not isinstance(radius_m, (int, float)) or not (math.isfinite(radius_m)
                                                                                    and radius_m > 0):
        raise ValueError(f"a car-like turning radius must be a finite number > 0; got {radius_m!r}")
    half = robot.length_m / 2
    return Vehicle(wheelbase_m=half, front_overhang_m=0.0, rear_overhang_m=half, width_m=robot.width_m,
                   max_steer_rad=math.atan(half / float(radius_m)))
