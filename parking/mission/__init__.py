"""The parking mission of Section 3.2: choose a slot, plan, drive, park, and measure it (Section 3.3).

:mod:`~parking.mission.planner` plans a route on the lot's configuration
space; :mod:`~parking.mission.manoeuvres` the forward, backward and parallel
endings; :mod:`~parking.mission.drive_loop` drives any planner's route and judges
the parking; :mod:`~parking.mission.scenario` chooses the slot and runs the
mission; :mod:`~parking.mission.metrics` computes Table 1's measures.
"""

from parking.mission.drive_loop import Course, ParkingRun, drive, grid_course, judge
from parking.mission.manoeuvres import Manoeuvre, plan_manoeuvre
from parking.mission.metrics import Metrics
from parking.mission.planner import WorldPlan, cspace, plan_route, route_goal
from parking.mission.scenario import LotFull, ScenarioResult, choose_slot, facing_slot, park, run_scenario, table1_pairs

__all__ = ["Course", "drive", "facing_slot", "grid_course", "LotFull", "Manoeuvre", "Metrics", "ParkingRun", "ScenarioResult", "WorldPlan", "choose_slot", "cspace",
           "judge", "park", "plan_manoeuvre", "plan_route", "route_goal", "run_scenario", "table1_pairs"]
