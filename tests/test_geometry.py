"""The package's one pose type and its one check (parking.geometry), against the planners that read them.

A pose is three finite numbers; every planner takes the package's own Pose (what route_goal returns), a
tuple and an array alike, and names a bad one the same way.
"""

import math

import numpy as np
import pytest

import parking
from parking.carlike import plan_hybrid, reeds_shepp
from parking.carlike.obstacles import Obstacles
from parking.geometry import Pose, as_pose, overlap_area, polygon_area
from parking.studies.carlike import pioneer_vehicle


@pytest.mark.parametrize("value", [Pose(1.0, 2.0, 0.5), (1.0, 2.0, 0.5), [1, 2, 0.5], np.array([1.0, 2.0, 0.5])])
def test_as_pose_takes_a_pose_a_tuple_a_list_and_an_array(value):
    assert as_pose(value) == Pose(1.0, 2.0, 0.5)


@pytest.mark.parametrize("value", [(1.0, 2.0), (1.0, 2.0, 3.0, 4.0), (1.0, math.nan, 0.0), "abc", None,
                                   Pose(math.inf, 0.0, 0.0)])
def test_as_pose_names_what_is_wrong(value):
    with pytest.raises(ValueError, match=r"^goal must be a pose"):
        as_pose(value, "goal")


def test_route_goal_is_a_pose_every_planner_takes():
    lot = parking.load_lot("paper")
    goal = parking.route_goal(lot.slot(1), "forward")
    assert isinstance(goal, Pose)
    route = parking.plan_route(parking.cspace(lot), lot.start_pose, goal)
    assert route.found
    rs = reeds_shepp(lot.start_pose, goal, 0.5)
    assert rs.length_m > 0 and np.allclose(rs.poses[-1][:3], tuple(goal), atol=1e-6)
    # A 6 m square with one small triangle in a corner: Hybrid A* takes the Pose too.
    empty = Obstacles.from_polygons([np.array([[2.5, 2.5], [2.9, 2.5], [2.9, 2.9]])], (-3.0, -3.0, 3.0, 3.0))
    start, end = Pose(-1.0, 0.0, 0.0), Pose(1.0, 0.5, 0.0)
    assert plan_hybrid(empty, start, end, pioneer_vehicle(0.5)).found


def test_polygon_area_and_overlap_by_hand():
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    shifted = square + [1.0, 1.0]
    assert polygon_area(square) == 4.0 and polygon_area(square[::-1]) == -4.0
    assert overlap_area(square, shifted) == pytest.approx(1.0)
    assert overlap_area(square, square + [2.0, 0.0]) == pytest.approx(0.0)
