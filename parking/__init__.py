"""Autonomous self-parking with A* (Celebi et al., 2021), reproduced in Python.

The public API, re-exported from the modules that define it. The book's
experiments are in :mod:`parking.studies`; the build that runs them is
:mod:`parking.workflow`.
"""

from parking.grid.astar import plan
from parking.config import (
    ControlConfig, ManoeuvreConfig, MissionConfig, PIDGains, PlannerConfig, Pioneer3DX, RobotDynamics, SafetyConfig,
    SimConfig,
)
from parking.geometry import wrap_angle
from parking.lot.gridmap import GridMap
from parking.grid.context import Plan, SearchContext, heuristic_admissible, heuristic_distance, heuristic_names, path_length
from parking.carlike.hybrid_astar import HybridConfig, HybridResult, Obstacles, plan_hybrid
from parking.lot.generate import generate_lot
from parking.mission.manoeuvres import Manoeuvre, plan_manoeuvre
from parking.mission.metrics import Metrics
from parking.mission.scenario import LotFull, ParkingRun, ScenarioResult, choose_slot, judge, park, run_scenario, table1_pairs
from parking.grid.movingai import BenchmarkQuery, read_map, read_scenarios
from parking.mission.planner import WorldPlan, cspace, plan_route, route_goal
from parking.carlike.reeds_shepp import ReedsSheppPath, reeds_shepp, reeds_shepp_length
from parking.vehicle import Vehicle
from parking.sim.robot import Robot
from parking.vehicle import footprint_world
from parking.sim.route import Drive, Turn
from parking import quantities
from parking.errors import SlotError, SmoothingWarning
from parking.lot.model import WAYS, Lot, LotError, Pose, Slot, load_lot
from parking.sim.sensors import PoseSensor, SlotRays
from parking.sim.world import World
from parking.grid.smoothing import (
    PAPER_WEIGHT_DATA, PAPER_WEIGHT_SMOOTH, SmoothResult, is_collision_free, path_collisions, smooth,
    smooth_report, smoothing_converges, smoothing_orders, smoothing_spectral_radius, smoothing_weight_limit,
)
from parking.lot.topview import read_image, render_topview, threshold, write_image

__all__ = [
    "BenchmarkQuery", "ControlConfig", "Drive", "GridMap", "HybridConfig", "HybridResult", "Lot", "LotError", "LotFull",
    "Manoeuvre", "ManoeuvreConfig", "Metrics", "Obstacles", "ReedsSheppPath", "Vehicle", "generate_lot", "plan_hybrid",
    "reeds_shepp", "reeds_shepp_length",
    "MissionConfig", "PAPER_WEIGHT_DATA", "PAPER_WEIGHT_SMOOTH", "PIDGains", "ParkingRun", "Pioneer3DX", "Plan",
    "PlannerConfig", "Pose", "PoseSensor", "Robot", "RobotDynamics", "SafetyConfig", "ScenarioResult", "SearchContext",
    "SimConfig", "Slot", "SlotError", "SlotRays", "SmoothResult", "SmoothingWarning", "Turn", "WAYS", "World", "WorldPlan",
    "choose_slot", "cspace", "footprint_world", "heuristic_admissible", "heuristic_distance", "heuristic_names",
    "is_collision_free", "judge", "load_lot", "park", "path_collisions", "path_length", "plan", "plan_manoeuvre",
    "plan_route", "read_image", "read_map", "read_scenarios", "render_topview", "route_goal", "run_scenario",
    "smooth", "smooth_report", "smoothing_converges", "smoothing_orders", "smoothing_spectral_radius",
    "smoothing_weight_limit", "table1_pairs", "threshold", "wrap_angle", "write_image",
]
__version__ = "0.1.0"
