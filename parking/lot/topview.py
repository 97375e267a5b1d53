"""The top-view camera image of a lot and its colour thresholding (Section 3.1).

The paper takes a snapshot with VREP's top-view camera (its Figure 1) and
turns it into an obstacle grid by colour thresholding (its Figure 2): walls
and slot lines become 1, floor 0. :func:`render_topview` draws what such a
camera sees of a :class:`~parking.lot.model.Lot` with OpenCV, in a colour scheme
where each kind of obstacle has its own hue; :func:`threshold` recovers the
obstacles from any image in that scheme, by HSV ranges.

Images are RGB ``uint8`` arrays of shape (H, W, 3).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType

import cv2
import numpy as np

from parking.lot.gridmap import PAPER_M_PER_PX, PAPER_OFFSET_M, PAPER_RESOLUTION_PX, GridMap
from parking.lot.model import Camera, Lot

COLOURS_RGB = MappingProxyType({
    "floor": (205, 205, 205),  # light grey concrete: no saturation
    "wall": (40, 70, 200),  # blue
    "line": (235, 215, 40),  # yellow paint
    "car": (200, 40, 40),  # red
})

# HSV ranges in OpenCV's scale (H 0-179, S and V 0-255), each class a list of
# (lower, upper) bounds, inclusive. Red wraps round hue 0, so it needs two.
DEFAULT_HSV_RANGES = MappingProxyType({
    "wall": (((100, 100, 50), (130, 255, 255)),),
    "line": (((20, 100, 100), (35, 255, 255)),),
    "car": (((0, 100, 50), (10, 255, 255)), ((170, 100, 50), (179, 255, 255))),
})

_SUBPIXEL_BITS = 8  # cv2.fillPoly fixed-point precision: 1/256 px


def camera_scale(lot: Lot, resolution_px: int | None = None) -> tuple[int, float]:
    """(resolution_px, m_per_px) of the lot's camera at the given resolution.

    The field of view is fixed; a finer image has proportionally smaller pixels.
    """
    cam = lot.camera
    n = cam.resolution_px if resolution_px is None else resolution_px
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 8:
        raise ValueError(f"resolution_px must be an integer >= 8; got {resolution_px!r}")
    return int(n), cam.m_per_px * cam.resolution_px / int(n)


def render_topview(lot: Lot, occupied=(), resolution_px: int | None = None) -> np.ndarray:
    """Draw the lot as the top-view camera sees it: an RGB uint8 image.

    ``occupied`` lists the slot numbers that hold a parked car. Polygons are
    filled without anti-aliasing, so every pixel has exactly one of the
    scheme's colours and thresholding is exact away from edges.
    """
    n, m_per_px = camera_scale(lot, resolution_px)
    numbers = {s.number for s in lot.slots}
    occupied = list(occupied)
    unknown = sorted({o for o in occupied if o not in numbers}, key=str)
    if unknown:
        raise ValueError(f"occupied names slot(s) {unknown} that lot {lot.name!r} does not have (it has 1 to {len(numbers)})")
    frame = GridMap(np.zeros((1, 1), np.uint8), m_per_px, lot.camera.offset_m)
    image = np.empty((n, n, 3), np.uint8)
    image[:] = COLOURS_RGB["floor"]
    layers = (("line", lot.lines), ("wall", lot.walls), ("car", [lot.car_polygon(k) for k in sorted(set(occupied))]))
    for colour, polygons in layers:
        for poly in polygons:
            rc = frame.to_pixel(poly)
            pts = np.rint(rc[:, ::-1] * (1 << _SUBPIXEL_BITS)).astype(np.int32)  # cv2 wants (x=col, y=row)
            # One call per polygon: fillPoly given several contours at once
            # leaves the places where they overlap unfilled.
            cv2.fillPoly(image, [pts], COLOURS_RGB[colour], lineType=cv2.LINE_8, shift=_SUBPIXEL_BITS)
    return image


def read_image(path) -> np.ndarray:
    """Read an image file as an RGB uint8 array, with a clear error if it cannot be read."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"image file not found: {path}")
    try:
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    except cv2.error as exc:  # e.g. a header that claims more pixels than OpenCV will allocate
        raise ValueError(f"cannot read {path} as an image: {str(exc).strip().splitlines()[-1]}") from None
    if bgr is None:
        raise ValueError(f"cannot read {path} as an image (not a PNG/JPEG or corrupt)")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def write_image(path, image: np.ndarray) -> Path:
    """Write an RGB uint8 image as PNG (the path must end in .png)."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"image path must end in .png; got {path}")
    bgr = cv2.cvtColor(_check_image(image), cv2.COLOR_RGB2BGR)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        ok = cv2.imwrite(str(path), bgr)
    except (OSError, cv2.error) as exc:
        raise ValueError(f"could not write image to {path}: {exc}") from None
    if not ok:
        raise ValueError(f"could not write image to {path}")
    return path


def _check_image(image) -> np.ndarray:
    if not isinstance(image, np.ndarray):
        raise TypeError(f"image must be a numpy array or a path to an image file; got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3 or image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError(f"image must have shape (H, W, 3) (RGB); got {image.shape}")
    if image.dtype != np.uint8:
        raise ValueError(f"image must have dtype uint8; got {image.dtype}")
    return image


def _check_ranges(hsv_ranges) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    limits = np.array([179, 255, 255])
    out = {}
    if not isinstance(hsv_ranges, Mapping):
        raise ValueError(f"hsv_ranges must map class names to lists of (lower, upper) HSV triples; "
                         f"got {type(hsv_ranges).__name__}")
    if not hsv_ranges:
        raise ValueError("hsv_ranges must name at least one obstacle class")
    for name, bounds in hsv_ranges.items():
        if not isinstance(bounds, (list, tuple)) or not bounds:
            raise ValueError(f"hsv_ranges[{name!r}] must be a list of (lower, upper) HSV triples")
        pairs = []
        for pair in bounds:
            try:
                lo, hi = (np.asarray(b, dtype=int).reshape(3) for b in pair)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(f"hsv_ranges[{name!r}]: each entry must be (lower, upper) with three values each; got {pair!r}") from None
            if np.any(lo < 0) or np.any(hi > limits) or np.any(lo > hi):
                raise ValueError(
                    f"hsv_ranges[{name!r}]: need 0 <= lower <= upper <= (179, 255, 255) (OpenCV's HSV scale); got {pair!r}"
                )
            pairs.append((lo.astype(np.uint8), hi.astype(np.uint8)))
        out[str(name)] = pairs
    return out


def threshold(image, hsv_ranges=DEFAULT_HSV_RANGES, m_per_px: float | None = None,
              offset_m: float | None = None, camera: Camera | None = None) -> GridMap:
    """Colour-threshold a top-view image into an occupancy grid (obstacle 1, floor 0).

    ``image`` is an RGB uint8 array or a path to an image file. A pixel is an
    obstacle when its HSV colour falls in any range of any class of
    ``hsv_ranges``; the per-class masks are kept in ``GridMap.layers``.

    The grid's Eq. 8-9 come from ``camera`` (a lot's :class:`~parking.lot.model.Camera`,
    ``lot.camera``): its offset, and its scale at the image's width (a finer
    image has proportionally smaller pixels). ``m_per_px`` and ``offset_m``
    give them directly instead. With neither, the image is taken to be the
    paper's camera (Eq. 8: 0.01075269 m/px at 512 px, 2.74 m offset), which is
    right only for the paper's lot: pass the lot's camera for any other.
    """
    rgb = read_image(image) if isinstance(image, (str, Path)) else _check_image(image)
    ranges = _check_ranges(hsv_ranges)
    if camera is not None:
        if not isinstance(camera, Camera):
            raise ValueError(f"camera must be a parking.lot.model.Camera (a lot's .camera); got {camera!r}")
        if m_per_px is not None or offset_m is not None:
            raise ValueError("give camera, or m_per_px and offset_m, not both")
        m_per_px = camera.m_per_px * camera.resolution_px / rgb.shape[1]
        offset_m = camera.offset_m
    if offset_m is None:
        offset_m = PAPER_OFFSET_M
    checked = (("offset_m", offset_m),) if m_per_px is None else (("m_per_px", m_per_px), ("offset_m", offset_m))
    for name, value in checked:
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number; got {value!r}")
    if m_per_px is not None and m_per_px <= 0:
        raise ValueError(f"m_per_px must be > 0; got {m_per_px!r}")
    if m_per_px is None:
        m_per_px = PAPER_M_PER_PX * PAPER_RESOLUTION_PX / rgb.shape[1]
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    layers = {}
    for name, pairs in ranges.items():
        mask = np.zeros(rgb.shape[:2], np.uint8)
        for lo, hi in pairs:
            mask |= (cv2.inRange(hsv, lo, hi) > 0).astype(np.uint8)
        layers[name] = mask
    occupancy = np.zeros(rgb.shape[:2], np.uint8)
    for mask in layers.values():
        occupancy |= mask
    return GridMap(occupancy, m_per_px, offset_m, MappingProxyType(layers))
