"""The slot numbering follows the driving path: inside each group, a lower number
is nearer the entrance (Section 3.2's priority rule), measured as the shortest
8-connected path on the inflated grid with scipy's Dijkstra, independently of
the project's own planner."""

import subprocess
import sys
import warnings

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

import parking
from naive import grid_graph

GROUPS = [(1, 2, 3, 4), (5, 6, 7, 8, 9, 10), (11, 12, 13, 14)]


@pytest.fixture(scope="module")
def cspace(lot):
    return parking.cspace(lot)


def goal(slot):
    """Where the mission's path to the slot ends: the manoeuvre's entry, for the slot's first way."""
    return parking.route_goal(slot, slot.ways_of_parking[0])


@pytest.fixture(scope="module")
def distances(lot, cspace):
    free = cspace.occupancy == 0
    graph, index = grid_graph(free)
    start = index[cspace.cell(lot.start_pose.as_tuple()[:2])]
    assert start >= 0, "the start pose is inside an inflated obstacle"
    dist = dijkstra(graph, indices=start)
    out = {}
    for s in lot.slots:
        i = index[cspace.cell(goal(s).as_tuple()[:2])]
        assert i >= 0, f"slot {s.number}'s route goal is inside an inflated obstacle"
        out[s.number] = dist[i] * cspace.m_per_px
    return out


def test_every_route_goal_is_reachable_from_the_entrance(distances):
    assert all(np.isfinite(d) for d in distances.values())


@pytest.mark.parametrize("group", GROUPS, ids=str)
def test_lower_numbers_are_nearer_the_entrance(distances, group):
    lengths = [distances[n] for n in group]
    assert all(a < b for a, b in zip(lengths, lengths[1:])), dict(zip(group, lengths))


def test_plan_route_in_metres_is_as_short_as_scipys_dijkstra(lot, cspace, distances):
    start = lot.start_pose.as_tuple()
    for s in lot.slots:
        wp = parking.plan_route(cspace, start, goal(s).as_tuple())
        assert wp.found
        assert wp.astar_length_m == pytest.approx(distances[s.number], rel=1e-12)
        jps = parking.plan_route(cspace, start, goal(s).as_tuple(), parking.PlannerConfig(algorithm="jps"))
        assert jps.astar_length_m == pytest.approx(wp.astar_length_m)
        half_px = 0.5 * cspace.m_per_px * np.sqrt(2)
        assert np.hypot(*(wp.path_m[0] - start[:2])) <= half_px
        assert np.hypot(*(wp.path_m[-1] - goal(s).as_tuple()[:2])) <= half_px
        # the smoothed path keeps its ends and stays off the inflated obstacles
        assert np.array_equal(wp.smoothed_m[[0, -1]], wp.path_m[[0, -1]])
        cells = np.rint(cspace.to_pixel(wp.smoothed_m)).astype(int)
        assert not cspace.occupancy[cells[:, 0], cells[:, 1]].any()


def test_plan_route_names_bad_points(cspace):
    with pytest.raises(ValueError, match=r"start \(0, 0\) m lies on an obstacle"):
        parking.plan_route(cspace, (0.0, 0.0), (0.9, 1.235))
    with pytest.raises(ValueError, match="goal: point .* outside the 512 x 512 px view"):
        parking.plan_route(cspace, (-2.45, 1.235), (9.0, 0.0))
    with pytest.raises(ValueError, match=r"goal must be \(x, y\)"):
        parking.plan_route(cspace, (-2.45, 1.235), (1.0,))


def test_plan_route_takes_the_packages_own_poses(lot, cspace):
    # plan_route(cs, lot.start_pose, goal) used to reject a Pose: it is the tuple it stands for.
    s = lot.slot(8)
    by_pose = parking.plan_route(cspace, lot.start_pose, goal(s))
    by_tuple = parking.plan_route(cspace, lot.start_pose.as_tuple(), goal(s).as_tuple())
    assert np.array_equal(by_pose.path_m, by_tuple.path_m) and np.array_equal(by_pose.smoothed_m, by_tuple.smoothed_m)
    x, y, heading = lot.start_pose
    assert (x, y, heading) == lot.start_pose.as_tuple() and np.asarray(lot.start_pose).shape == (3,)


def test_length_of_a_smoothed_route_is_the_smoothed_paths(lot, cspace):
    # Measured here on the points themselves; plan --smooth and WorldPlan.length_m once gave the A* length.
    smoothed = parking.plan_route(cspace, lot.start_pose, goal(lot.slot(8)))
    raw = parking.plan_route(cspace, lot.start_pose, goal(lot.slot(8)), smooth=False)
    steps = np.diff(smoothed.smoothed_m, axis=0)
    assert smoothed.length_m == pytest.approx(float(np.sqrt((steps ** 2).sum(axis=1)).sum()), rel=1e-12)
    assert smoothed.length_m < smoothed.astar_length_m == raw.length_m == raw.astar_length_m
    assert raw.route_m is raw.path_m and smoothed.route_m is smoothed.smoothed_m


def test_a_smoother_that_does_not_converge_says_so(lot, cspace):
    # weight_data + 2 weight_smooth = 10.1 > 2: Gauss-Seidel diverges and the smoother falls back to the A* path.
    config = parking.PlannerConfig(weight_smooth=5.0)
    with pytest.warns(parking.SmoothingWarning, match=r"did not converge .* weight_smooth = 5.*= 10.1 is below 2"):
        route = parking.plan_route(cspace, lot.start_pose, goal(lot.slot(8)), config)
    assert route.smoother_converged is False
    assert np.array_equal(route.smoothed_m, route.path_m)  # the fallback, which the warning names
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert parking.plan_route(cspace, lot.start_pose, goal(lot.slot(8))).smoother_converged is True


def test_first_route_is_timed_without_numba_loading(tmp_path):
    # In a fresh interpreter the first plan_route used to report ~0.9 s of PGT: numba loading its kernels. The
    # first route's PGT is now of the order of the second's (same query; a loose bound, CPU time is noisy).
    code = ("import parking; lot = parking.load_lot('paper'); cs = parking.cspace(lot);"
            "g = parking.route_goal(lot.slot(8), 'parallel');"
            "a = parking.plan_route(cs, lot.start_pose, g).pgt_s; b = parking.plan_route(cs, lot.start_pose, g).pgt_s;"
            "print(a, b)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path)
    first, second = map(float, out.stdout.split())
    assert first < max(10 * second, 0.05), (first, second)
