"""The parking lot as the top-view camera sees it (Section 3.1, Eq. 8-9; book chapter "The parking lot").

Section 3.1 photographs the lot from above with a 512 px camera, thresholds the
image into an occupancy grid (obstacle 1, floor 0) and converts pixels to scene
coordinates with Eq. 8 and back with Eq. 9. :func:`views` renders and
thresholds the reconstructed lot and grows its obstacles by the robot's radius
(the configuration space the planner searches); :func:`slots_table`,
:func:`transforms_table`, :func:`summary` and :func:`numbers_table` are the
chapter's tables.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from parking.config import MissionConfig
from parking.lot.gridmap import PAPER_EQ9_OFFSET_PX, PAPER_PX_PER_M, GridMap
from parking.lot.model import Lot
from parking.lot.topview import render_topview, threshold

#: The pixels at which the chapter shows Eq. 8, our inverse and Eq. 9 as printed.
SAMPLE_PIXELS = ((0, 0), (256, 256), (511, 511), (140, 159))


@dataclass(frozen=True, eq=False)
class Views:
    """The lot with cars in ``occupied``: the top-view image, its occupancy grid and the inflated grid."""

    lot: Lot
    occupied: tuple
    resolution_px: int
    image: np.ndarray
    grid: GridMap
    cspace: GridMap
    radius_m: float


def views(lot: Lot, free_slots, resolution_px: int = 512, config: MissionConfig = MissionConfig()) -> Views:
    """Render the lot with cars in every slot but ``free_slots``, threshold it and inflate it by the robot's radius."""
    free_slots = lot.slot_numbers(free_slots, "free_slots")
    if int(resolution_px) != resolution_px or resolution_px < 2:
        raise ValueError(f"resolution_px must be an integer of at least 2; got {resolution_px!r}")
    occupied = tuple(s.number for s in lot.slots if s.number not in free_slots)
    radius_m = config.planner.inflation_radius_m(config.robot)
    image = render_topview(lot, occupied=list(occupied), resolution_px=int(resolution_px))
    grid = threshold(image)
    return Views(lot, occupied, int(resolution_px), image, grid, grid.inflate(radius_m), radius_m)


def slots_table(v: Views) -> pd.DataFrame:
    """Each slot: kind, ways of parking, extent, opening, approach point and its cell of configuration space."""
    rows = []
    for s in v.lot.slots:
        (x0, y0), (x1, y1) = s.polygon_m.min(axis=0), s.polygon_m.max(axis=0)
        rows.append({
            "slot": s.number, "kind": s.kind, "ways of parking": ", ".join(s.ways_of_parking),
            "x range (m)": f"{x0:.2f} to {x1:.2f}", "y range (m)": f"{y0:.2f} to {y1:.2f}",
            "opening": s.opening, "approach (x, y) m": f"({s.approach.x_m:.3f}, {s.approach.y_m:.3f})",
            "approach cell (row, col)": str(v.cspace.cell((s.approach.x_m, s.approach.y_m))),
        })
    return pd.DataFrame(rows)


def transforms_table(grid: GridMap, pixels=SAMPLE_PIXELS) -> pd.DataFrame:
    """Eq. 8 at a few pixels, the exact inverse back, and the row that Eq. 9 as printed gives."""
    pixels = np.array(pixels, dtype=float)
    world = grid.to_world(pixels)
    back = grid.to_pixel(world)
    eq9_printed_row = PAPER_EQ9_OFFSET_PX - PAPER_PX_PER_M * world[:, 1]
    return pd.DataFrame({
        "pixel (row, col)": [f"({r:.0f}, {c:.0f})" for r, c in pixels],
        "Eq. 8: (x, y) m": [f"({x:.4f}, {y:.4f})" for x, y in world],
        "to_pixel: (row, col)": [f"({r:.4f}, {c:.4f})" for r, c in back],
        "Eq. 9 as printed: row": [f"{v:.2f}" for v in eq9_printed_row],
    })


def summary(v: Views, free_slots, config: MissionConfig = MissionConfig()) -> dict:
    """The chapter's numbers as a JSON-ready dict (``data/results/lot_summary.json``)."""
    grid, space = v.grid, v.cspace
    return {
        "lot": v.lot.name, "free_slots": list(free_slots), "occupied_slots": list(v.occupied),
        "resolution_px": v.resolution_px, "m_per_px": grid.m_per_px, "offset_m": grid.offset_m,
        "offset_px": grid.offset_px, "px_per_m": grid.px_per_m,
        "inflation_radius_m": v.radius_m, "inflation_radius_px": v.radius_m / grid.m_per_px,
        "obstacle_fraction": float(grid.occupancy.mean()),
        "obstacle_fraction_inflated": float(space.occupancy.mean()),
        "obstacle_pixels": {k: int(layer.sum()) for k, layer in grid.layers.items()},
        "robot": asdict(config.robot), "planner": asdict(config.planner),
    }


def numbers_table(v: Views) -> pd.DataFrame:
    """The chapter's table of numbers: image, scale, view, origin, obstacle pixels and fractions, inflation."""
    grid, space, n = v.grid, v.cspace, v.resolution_px
    return pd.DataFrame([
        ("image", f"{n} x {n} px"),
        ("scale", f"{grid.m_per_px} m/px = 1/{grid.px_per_m:.6f} px/m"),
        ("view", f"{n * grid.m_per_px:.3f} m a side"),
        ("scene origin", f"pixel ({grid.offset_px:.2f}, {grid.offset_px:.2f})"),
        ("obstacle pixels: walls, lines, cars", ", ".join(str(int(layer.sum())) for layer in grid.layers.values())),
        ("obstacle fraction", f"{grid.occupancy.mean():.1%}"),
        ("inflation radius", f"{v.radius_m:.3f} m = {v.radius_m / grid.m_per_px:.1f} px"),
        ("obstacle fraction after inflation", f"{space.occupancy.mean():.1%}"),
    ], columns=["quantity", "value"])
