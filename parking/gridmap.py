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
        object.__setattr__(self, "occupancy", (occ != 0).astype(np.uint8))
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

    def inflate(self, radius_m: float) -> GridMap:
        """Grow obstacles by ``radius_m``: configuration space for a disc robot.

        A cell becomes an obstacle when the distance between its centre and
        the centre of some obstacle cell is at most ``radius_m``. The planner
        can then treat the robot as a point.
        """
        if not (np.isfinite(radius_m) and radius_m >= 0):
            raise ValueError(f"radius_m must be a finite number >= 0; got {radius_m}")
        radius_px = radius_m / self.m_per_px
        k = int(np.floor(radius_px))
        d = np.arange(-k, k + 1)
        disc = ((d[:, None] ** 2 + d[None, :] ** 2) <= radius_px**2).astype(np.uint8)
        grown = cv2.dilate(self.occupancy, disc, borderType=cv2.BORDER_CONSTANT, borderValue=0)
        return replace(self, occupancy=grown, layers=MappingProxyType({}))
