"""Autonomous self-parking with A* (Celebi et al., 2021), reproduced in Python.

The public API, re-exported from the modules that define it.
"""

from .astar import Plan, heuristic_admissible, heuristic_distance, heuristic_names, path_length, plan
from .config import PlannerConfig, Pioneer3DX
from .gridmap import GridMap, WorldPlan
from .movingai import Scenario, read_map, read_scenarios
from .scene import Lot, LotError, Pose, Slot, load_lot
from .smoothing import (
    PAPER_WEIGHT_DATA, PAPER_WEIGHT_SMOOTH, SmoothResult, is_collision_free, path_collisions, smooth,
    smooth_report, smoothing_converges, smoothing_orders, smoothing_spectral_radius, smoothing_weight_limit,
)
from .topview import read_image, render_topview, threshold, write_image

__all__ = [
    "GridMap", "Lot", "LotError", "PAPER_WEIGHT_DATA", "PAPER_WEIGHT_SMOOTH", "Pioneer3DX", "Plan",
    "PlannerConfig", "Pose", "Scenario", "Slot", "SmoothResult", "WorldPlan",
    "heuristic_admissible", "heuristic_distance", "heuristic_names", "is_collision_free", "load_lot",
    "path_collisions", "path_length", "plan", "read_image", "read_map", "read_scenarios", "render_topview",
    "smooth", "smooth_report", "smoothing_converges", "smoothing_orders", "smoothing_spectral_radius",
    "smoothing_weight_limit", "threshold", "write_image",
]
__version__ = "0.1.0"
