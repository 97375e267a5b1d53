"""The slot numbering follows the driving path: inside each group, a lower number
is nearer the entrance (Section 3.2's priority rule), measured as the shortest
8-connected path on the inflated grid with scipy's Dijkstra, independently of
the project's own planner."""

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
        assert wp.length_m == pytest.approx(distances[s.number], rel=1e-12)
        jps = parking.plan_route(cspace, start, goal(s).as_tuple(), parking.PlannerConfig(algorithm="jps"))
        assert jps.length_m == pytest.approx(wp.length_m)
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
