"""Autonomous self-parking with A* (Celebi et al., 2021), reproduced in Python.

The public API, re-exported from the modules that define it.
"""

from .astar import plan
from .gridsearch import Plan, heuristic_admissible, heuristic_distance, heuristic_names, path_length
from .config import (
    ControlConfig, ManoeuvreConfig, MissionConfig, PIDGains, PlannerConfig, Pioneer3DX, RobotDynamics, SimConfig,
)
from .manoeuvres import STYLES, Manoeuvre, plan_manoeuvre
from .metrics import Metrics
from .mission import LotFull, ParkingRun, ScenarioResult, choose_slot, park, run_scenario, table1_pairs
from .robot import Robot, footprint_world
from .sensors import PoseSensor, SlotRays
from .sim import World
from .gridmap import GridMap, WorldPlan
from .movingai import BenchmarkQuery, read_map, read_scenarios
from .scene import Lot, LotError, Pose, Slot, load_lot
from .smoothing import (
    PAPER_WEIGHT_DATA, PAPER_WEIGHT_SMOOTH, SmoothResult, is_collision_free, path_collisions, smooth,
    smooth_report, smoothing_converges, smoothing_orders, smoothing_spectral_radius, smoothing_weight_limit,
)
from .topview import read_image, render_topview, threshold, write_image

__all__ = [
    "ControlConfig", "LotFull", "Manoeuvre", "ManoeuvreConfig", "Metrics", "MissionConfig", "PIDGains",
    "ParkingRun", "PoseSensor", "Robot", "RobotDynamics", "STYLES", "ScenarioResult", "SimConfig", "SlotRays",
    "World", "choose_slot", "footprint_world", "park", "plan_manoeuvre", "run_scenario", "table1_pairs",
    "BenchmarkQuery", "GridMap", "Lot", "LotError", "PAPER_WEIGHT_DATA", "PAPER_WEIGHT_SMOOTH", "Pioneer3DX",
    "Plan", "PlannerConfig", "Pose", "Slot", "SmoothResult", "WorldPlan",
    "heuristic_admissible", "heuristic_distance", "heuristic_names", "is_collision_free", "load_lot",
    "path_collisions", "path_length", "plan", "read_image", "read_map", "read_scenarios", "render_topview",
    "smooth", "smooth_report", "smoothing_converges", "smoothing_orders", "smoothing_spectral_radius",
    "smoothing_weight_limit", "threshold", "write_image",
]
__version__ = "0.1.0"
