"""Autonomous self-parking with A* (Celebi et al., 2021), reproduced in Python.

The public API, re-exported from the modules that define it.
"""

from .config import PlannerConfig, Pioneer3DX
from .gridmap import GridMap
from .scene import Lot, LotError, Pose, Slot, load_lot
from .topview import read_image, render_topview, threshold, write_image

__all__ = [
    "GridMap", "Lot", "LotError", "Pioneer3DX", "PlannerConfig", "Pose", "Slot",
    "load_lot", "read_image", "render_topview", "threshold", "write_image",
]
__version__ = "0.1.0"
