"""Plane geometry shared by the lot, the manoeuvres and the controller: angles."""

import math


def wrap_angle(angle_rad: float) -> float:
    """The angle in (-pi, pi]."""
    a = math.remainder(angle_rad, 2 * math.pi)
    return math.pi if a == -math.pi else a
