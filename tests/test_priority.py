"""The slot numbering follows the driving path: inside each group, a lower number
is nearer the entrance (Section 3.2's priority rule), measured as the shortest
8-connected path on the inflated grid with scipy's Dijkstra, independently of
the project's own planner."""

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import parking

GROUPS = [(1, 2, 3, 4), (5, 6, 7, 8, 9, 10), (11, 12, 13, 14)]


def grid_graph(free):
    """Sparse graph of free cells: 8-connected, no corner cutting, costs 1 and sqrt(2)."""
    h, w = free.shape
    index = -np.ones(free.shape, int)
    index[free] = np.arange(free.sum())
    rows, cols, costs = [], [], []
    for dr, dc in [(0, 1), (1, 0), (1, 1), (1, -1)]:
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        a = free[r0:r1, c0:c1]
        b = free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        ok = a & b
        if dr and dc:  # both orthogonal neighbours must be free too
            ok &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
        ia = index[r0:r1, c0:c1][ok]
        ib = index[r0 + dr:r1 + dr, c0 + dc:c1 + dc][ok]
        rows += [ia, ib]
        cols += [ib, ia]
        costs += [np.full(len(ia), np.hypot(dr, dc))] * 2
    n = int(free.sum())
    graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return graph.tocsr(), index


@pytest.fixture(scope="module")
def distances(lot):
    cspace = parking.threshold(parking.render_topview(lot)).inflate(
        parking.PlannerConfig().inflation_radius_m(parking.Pioneer3DX()))
    free = cspace.occupancy == 0
    graph, index = grid_graph(free)
    start = index[cspace.cell(lot.start_pose.as_tuple()[:2])]
    assert start >= 0, "the start pose is inside an inflated obstacle"
    dist = dijkstra(graph, indices=start)
    out = {}
    for s in lot.slots:
        i = index[cspace.cell((s.approach.x_m, s.approach.y_m))]
        assert i >= 0, f"slot {s.number}'s approach point is inside an inflated obstacle"
        out[s.number] = dist[i] * cspace.m_per_px
    return out


def test_every_approach_point_is_reachable_from_the_entrance(distances):
    assert all(np.isfinite(d) for d in distances.values())


@pytest.mark.parametrize("group", GROUPS, ids=str)
def test_lower_numbers_are_nearer_the_entrance(distances, group):
    lengths = [distances[n] for n in group]
    assert all(a < b for a, b in zip(lengths, lengths[1:])), dict(zip(group, lengths))
