"""Search on an occupancy grid (Section 3.2, Eq. 1-7 of the paper).

:mod:`~parking.grid.context` holds a grid's search state and heuristics;
:mod:`~parking.grid.astar` is the A* of the paper and the face of every grid
search (:func:`plan`); :mod:`~parking.grid.jps` adds jump point search and
JPS+; :mod:`~parking.grid.smoothing` is the Eq. 6-7 path smoother;
:mod:`~parking.grid.movingai` reads the Moving AI benchmark's maps and
scenarios. Nothing here knows about lots or robots: a grid is an array.
"""

from parking.grid.astar import plan
from parking.grid.context import (
    Plan, SearchContext, heuristic_admissible, heuristic_distance, heuristic_names, path_length,
)
from parking.grid.movingai import BenchmarkQuery, read_map, read_scenarios
from parking.grid.smoothing import SmoothResult, smooth, smooth_report

__all__ = ["BenchmarkQuery", "Plan", "SearchContext", "SmoothResult", "heuristic_admissible", "heuristic_distance",
           "heuristic_names", "path_length", "plan", "read_map", "read_scenarios", "smooth", "smooth_report"]
