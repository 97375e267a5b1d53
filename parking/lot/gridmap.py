"""The occupancy grid and its pixel <-> metre transforms (Section 3.1, Eq. 8-9).

Eq. 8 of the paper maps a top-view pixel to the scene by
``scene = offset - scaling * image`` with ``scaling = 0.01075269`` m/px and an
offset of 2.74 m on both axes, after turning the image "upside down". Eq. 9
goes back with 93 px/m and an offset of 256 px.

Our convention: a pixel is addressed as ``(row, col)`` of a north-up image
(row 0 at the top), and the scene frame has x east and y north. The row axis
runs against y, which is the paper's flip, and the column axis runs with x::

    x = m_per_px * col - offset_m        y = offset_m - m_per_px * row

so the paper's numbers (0.01075269 m/px, 2.74 m) are kept and only the sign
of the x axis is ours (VREP's camera frame, which the paper's signs describe,
is not available to us). Integer pixel coordinates are pixel centres.

:meth:`GridMap.to_pixel` is the exact inverse of :meth:`GridMap.to_world`.
The paper's Eq. 9 rounds that inverse: ``1 / 0.01075269 = 93.0000`` px/m, but
the inverse offset is ``2.74 / 0.01075269 = 254.82`` px, not 256, so Eq. 9 as
printed lands 1.18 px (1.27 cm) away from the pixel Eq. 8 started from. We keep
the two consistent; :data:`PAPER_EQ9_OFFSET_PX` records the printed value.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import cv2
import numpy as np


PAPER_M_PER_PX = 0.01075269  # Eq. 8 scaling factor
PAPER_OFFSET_M = 2.74  # Eq. 8 offset
PAPER_PX_PER_M = 93.0  # Eq. 9 scaling factor
PAPER_EQ9_OFFSET_PX = 256.0  # Eq. 9 offset as printed (the exact inverse of Eq. 8 gives 254.82)
PAPER_RESOLUTION_PX = 512


def _points(values, name: str) -> tuple[np.ndarray, bool]:
    """(N, 2) float array from one point or many; remembers whether it was one."""
    arr = np.asarray(values, dtype=float)
    single = arr.ndim == 1
    arr = np.atleast_2d(arr)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{name} must be one point (2,) or an array of points (N, 2); got shape {np.shape(values)}")
    return arr, single


@dataclass(frozen=True)
class GridMap:
    """A 2-D occupancy grid (1 = obstacle, 0 = free) seen by the top camera.

    ``layers`` optionally keeps the per-class masks (``"wall"``, ``"line"``,
    ``"car"``) that thresholding found; ``occupancy`` is their union.

    ``m_per_px`` and ``offset_m`` are Eq. 8's scaling and offset. They default
    to the paper's camera, which is right only for the paper's lot: a lot's
    grid takes them from the lot's own ``[camera]``
    (``threshold(image, camera=lot.camera)``, or :func:`parking.mission.planner.cspace`).
    """

    occupancy: np.ndarray
    m_per_px: float = PAPER_M_PER_PX
    offset_m: float = PAPER_OFFSET_M
    layers: MappingProxyType = field(default_factory=lambda: MappingProxyType({}), repr=False)

    def __post_init__(self):
        occ = np.asarray(self.occupancy)
        if occ.ndim != 2 or occ.size == 0:
            raise ValueError(f"occupancy must be a non-empty 2-D array; got shape {occ.shape}")
        if not (np.isfinite(self.m_per_px) and self.m_per_px > 0):
            raise ValueError(f"m_per_px must be positive and finite; got {self.m_per_px}")
        occupancy = (occ != 0).astype(np.uint8)
        occupancy.flags.writeable = False  # immutable, so the planner may keep a search context per grid
        object.__setattr__(self, "occupancy", occupancy)
        object.__setattr__(self, "layers", MappingProxyType(dict(self.layers)))

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupancy.shape

    @property
    def px_per_m(self) -> float:
        return 1.0 / self.m_per_px

    @property
    def offset_px(self) -> float:
        """Pixel coordinate of the scene origin on each axis (254.82 px for the paper's view)."""
        return self.offset_m / self.m_per_px

    # Eq. 8
    def to_world(self, pixels) -> np.ndarray:
        """(row, col) pixel coordinates -> (x, y) metres; one point or (N, 2)."""
        p, single = _points(pixels, "pixels")
        out = np.column_stack([self.m_per_px * p[:, 1] - self.offset_m, self.offset_m - self.m_per_px * p[:, 0]])
        return out[0] if single else out

    # Eq. 9, as the exact inverse of Eq. 8
    def to_pixel(self, points) -> np.ndarray:
        """(x, y) metres -> (row, col) pixel coordinates (floats); one point or (N, 2)."""
        w, single = _points(points, "points")
        out = np.column_stack([(self.offset_m - w[:, 1]) / self.m_per_px, (w[:, 0] + self.offset_m) / self.m_per_px])
        return out[0] if single else out

    def cell(self, point) -> tuple[int, int]:
        """The grid cell (row, col) holding the point (x, y); ValueError if it is off the grid."""
        r, c = np.rint(self.to_pixel(point)).astype(int)
        h, w = self.shape
        if not (0 <= r < h and 0 <= c < w):
            raise ValueError(f"point {tuple(map(float, point))} m lies outside the {h} x {w} px view")
        return int(r), int(c)

    def clearance_m(self, pixels) -> np.ndarray:
        """Distance (m) from each (row, col) point to the centre of the nearest obstacle cell.

        Points are taken at the cell they round to, so the value is exact for
        cell centres and within half a cell elsewhere; inf on a grid with no
        obstacle.
        """
        p, single = _points(pixels, "pixels")
        if not self.occupancy.any():
            out = np.full(len(p), np.inf)
            return out[0] if single else out
        free = (self.occupancy == 0).astype(np.uint8)
        dist_px = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        h, w = self.shape
        cells = np.rint(p).astype(int)
        if np.any((cells < 0) | (cells >= (h, w))):
            raise ValueError(f"pixels must lie on the {h} x {w} grid")
        out = dist_px[cells[:, 0], cells[:, 1]].astype(float) * self.m_per_px
        return out[0] if single else out

    def inflate(self, radius_m: float) -> GridMap:
        """Grow obstacles by ``radius_m``: configuration space for a disc robot.

        A cell becomes an obstacle when the distance between its centre and
        the centre of some obstacle cell is at most ``radius_m``. The planner
        can then treat the robot as a point.
        """
        if (isinstance(radius_m, bool) or not isinstance(radius_m, numbers.Real)
                or not (math.isfinite(radius_m) and radius_m >= 0)):
            raise ValueError(f"radius_m must be a finite number >= 0; got {radius_m!r}")
        radius_px = radius_m / self.m_per_px
        if not self.occupancy.any():
            return replace(self, layers=MappingProxyType({}))
        # Exact Euclidean distance from every cell centre to the nearest obstacle centre (OpenCV's
        # DIST_MASK_PRECISE is the exact two-pass algorithm): linear in the image, where a dilation
        # with a disc of radius r costs r^2 per cell. A squared distance between cell centres is a
        # whole number, so rounding the float result recovers it exactly (below ~2000 px) and ties
        # at exactly the radius are decided as the definition says.
        free = (self.occupancy == 0).astype(np.uint8)
        dist_px = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64)
        grown = (np.rint(dist_px * dist_px) <= radius_px * radius_px + 1e-9).astype(np.uint8)
        return replace(self, occupancy=grown, layers=MappingProxyType({}))
