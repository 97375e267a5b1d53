"""Plane geometry shared by every layer: poses, angles and convex polygons.

:class:`Pose` is the package's one pose type and :func:`as_pose` its one
check: every function that takes a pose (the planners, Reeds-Shepp, the
mission) reads it through :func:`as_pose`, so a ``Pose``, a tuple and an array
are taken alike and a bad one is named the same way everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap_angle(angle_rad: float) -> float:
    """The angle in (-pi, pi]."""
    a = math.remainder(angle_rad, 2 * math.pi)
    return math.pi if a == -math.pi else a


@dataclass(frozen=True)
class Pose:
    """A pose in the scene frame: position in metres, heading in radians counter-clockwise from east.

    It unpacks and converts like the tuple ``(x_m, y_m, heading_rad)``
    (``x, y, h = pose``, ``np.asarray(pose)``), so that every function that
    takes a pose as a tuple takes the package's own ``Pose`` too.
    """

    x_m: float
    y_m: float
    heading_rad: float

    def __post_init__(self):
        for name in ("x_m", "y_m", "heading_rad"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.x_m, self.y_m, self.heading_rad)

    def __iter__(self):
        return iter(self.as_tuple())

    def __len__(self) -> int:
        return 3

    def __array__(self, dtype=None, copy=None):
        return np.array(self.as_tuple(), dtype=dtype)




def as_pose(value, name: str = "pose") -> Pose:
    """``value`` as a :class:`Pose`: a ``Pose``, or three finite numbers (x_m, y_m, heading_rad) in a tuple,
    list or array. ValueError naming ``name`` otherwise."""
    if isinstance(value, Pose):
        if not all(math.isfinite(v) for v in value):
            raise ValueError(f"{name} must be a pose of three finite numbers (x_m, y_m, heading_rad); got {value!r}")
        return value
    try:
        arr = np.asarray(value, dtype=np.float64).ravel()
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be a pose (x_m, y_m, heading_rad); got {value!r}") from None
    if arr.size != 3 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a pose of three finite numbers (x_m, y_m, heading_rad); got {value!r}")
    return Pose(float(arr[0]), float(arr[1]), float(arr[2]))


def polygon_area(poly: np.ndarray) -> float:
    """Shoelace area of a simple polygon (positive when counter-clockwise)."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def overlap_area(a: np.ndarray, b: np.ndarray) -> float:
    """Area of the intersection of two convex polygons (Sutherland-Hodgman clipping)."""
    out = [tuple(p) for p in a]
    clip = [tuple(p) for p in b]
    if polygon_area(b) < 0:
        clip = clip[::-1]
    for k in range(len(clip)):
        (cx0, cy0), (cx1, cy1) = clip[k], clip[(k + 1) % len(clip)]

        def side(p):  # > 0: left of the clip edge, i.e. inside a CCW polygon
            return (cx1 - cx0) * (p[1] - cy0) - (cy1 - cy0) * (p[0] - cx0)

        src, out = out, []
        for j in range(len(src)):
            p, q = src[j], src[(j + 1) % len(src)]
            sp, sq = side(p), side(q)
            if sp >= 0:
                out.append(p)
            if (sp >= 0) != (sq >= 0):
                t = sp / (sp - sq)
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        if not out:
            return 0.0
    return abs(polygon_area(np.array(out)))
