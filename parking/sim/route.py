"""A route: the segments the follower drives, one after the other (Section 3.2).

* :class:`Drive`: follow a polyline forward (``direction=+1``) or in reverse
  (``-1``) and stop at its end;
* :class:`Turn`: turn on the spot to a heading.

The planned, smoothed path becomes the first :class:`Drive`; a manoeuvre
(:mod:`parking.mission.manoeuvres`) adds the segments that take the robot into the slot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Drive:
    """Follow ``points`` ((N, 2) metres, N >= 2) forward (+1) or in reverse (-1), stopping at the end.

    ``speed_m_s`` caps the speed on this segment (None: the manoeuvre speed).
    """

    points: np.ndarray
    direction: int = 1
    speed_m_s: float | None = None
    name: str = "drive"

    def __post_init__(self):
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or not np.all(np.isfinite(pts)):
            raise ValueError(f"{self.name}: points must be a finite (N, 2) array with N >= 2")
        if self.direction not in (1, -1):
            raise ValueError(f"{self.name}: direction must be +1 or -1; got {self.direction}")
        object.__setattr__(self, "points", pts)


@dataclass(frozen=True)
class Turn:
    """Turn on the spot to ``heading_rad``."""

    heading_rad: float
    name: str = "turn"


def resample(points: np.ndarray, spacing_m: float) -> np.ndarray:
    """The polyline with points every ``spacing_m`` along it (ends kept), duplicates removed."""
    pts = np.asarray(points, dtype=float)
    keep = np.r_[True, np.hypot(*np.diff(pts, axis=0).T) > 1e-12]
    pts = pts[keep]
    if len(pts) < 2:
        return pts
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(pts, axis=0).T))]
    n = max(int(math.ceil(s[-1] / spacing_m)), 1)
    t = np.linspace(0.0, s[-1], n + 1)
    return np.column_stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])])
