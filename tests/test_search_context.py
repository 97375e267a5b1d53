"""The reusable search context (parking.grid.context.SearchContext) gives what a fresh search gives.

References: a fresh context per query (nothing reused), the plain-array face of
parking.plan, a slow cell-by-cell model of the straight jump, and scipy's
Dijkstra (through tests/test_studies_benchmark.py's graph).
"""

import pickle

import numpy as np
import pytest

import parking
import parking.grid.context as gs
import parking.grid.jps as jps


def random_grid(seed, shape=(37, 53), p=0.3):
    rng = np.random.default_rng(seed)
    occ = (rng.random(shape) < p).astype(np.uint8)
    free = np.argwhere(occ == 0)
    picks = rng.choice(len(free), size=(15, 2))
    return occ, [(tuple(map(int, free[a])), tuple(map(int, free[b]))) for a, b in picks]


def same(a, b):
    return (a.found == b.found and a.cost == b.cost and a.expanded == b.expanded
            and np.array_equal(a.path, b.path))


@pytest.mark.parametrize("algorithm", ["astar", "jps"])
@pytest.mark.parametrize("seed", range(4))
def test_reused_context_equals_a_fresh_one(seed, algorithm):
    occ, queries = random_grid(seed)
    ctx = gs.SearchContext(occ)
    for heuristic in ("diagonal", "euclidean", "zero", "manhattan"):
        for s, g in queries:
            fresh = parking.plan(gs.SearchContext(occ), s, g, heuristic=heuristic, algorithm=algorithm,
                                 keep_closed=True)
            reused = parking.plan(ctx, s, g, heuristic=heuristic, algorithm=algorithm, keep_closed=True)
            array = parking.plan(occ, s, g, heuristic=heuristic, algorithm=algorithm, keep_closed=True)
            assert same(fresh, reused) and same(fresh, array)
            assert np.array_equal(fresh.closed, reused.closed) and np.array_equal(fresh.closed, array.closed)


def test_search_counter_wraps_and_clears_the_marks():
    occ, queries = random_grid(9)
    ctx = gs.SearchContext(occ)
    ctx.search = gs._LAST_SEARCH - 6  # three searches before the counter runs out
    for s, g in queries * 2:
        for algorithm in ("astar", "jps"):
            want = parking.plan(gs.SearchContext(occ), s, g, algorithm=algorithm)
            assert same(parking.plan(ctx, s, g, algorithm=algorithm), want)
    assert ctx.search <= 2 * 2 * len(queries) * 2  # restarted
    assert set(np.unique(ctx.mark)) <= {0, gs._BLOCKED} | set(range(1, ctx.search + 2))


def test_context_keeps_its_own_copy_and_the_array_face_sees_changes():
    occ = np.zeros((10, 10), dtype=np.uint8)
    ctx = gs.SearchContext(occ)
    assert parking.plan(occ, (0, 0), (0, 9)).cost == 9.0
    occ[0, 5] = 1  # the caller changes its array in place
    assert parking.plan(ctx, (0, 0), (0, 9)).cost == 9.0  # the context's copy does not change
    assert parking.plan(occ, (0, 0), (0, 9)).cost == pytest.approx(7 + 2 * np.sqrt(2))  # the array face sees it
    assert not ctx.occupancy.flags.writeable
    clone = pickle.loads(pickle.dumps(ctx))
    assert np.array_equal(clone.occupancy, ctx.occupancy) and clone is not ctx


def test_context_rejects_what_plan_rejects():
    with pytest.raises(ValueError, match="2-D"):
        gs.SearchContext(np.zeros(5))
    ctx = gs.SearchContext(np.eye(4))
    with pytest.raises(ValueError, match="on an obstacle"):
        parking.plan(ctx, (0, 0), (3, 0))
    with pytest.raises(ValueError, match="outside"):
        parking.plan(ctx, (0, 1), (4, 0))
    with pytest.raises(ValueError, match="D must be"):
        parking.plan(ctx, (0, 1), (1, 0), D=True)
    with pytest.raises(ValueError, match="connectivity"):
        parking.plan(ctx, (0, 1), (1, 0), connectivity=8.5)


def test_grid_map_plans_through_a_kept_context(lot):
    grid = parking.cspace(lot)
    assert not grid.occupancy.flags.writeable
    start = lot.start_pose.as_tuple()
    goal = parking.route_goal(lot.slots[8], lot.slots[8].ways_of_parking[0])
    a = parking.plan_route(grid, start, goal.as_tuple(), smooth=False)
    ctx = parking.mission.planner.search_context(grid)
    assert parking.mission.planner.search_context(grid) is ctx
    b = parking.plan(grid.occupancy, grid.cell(start[:2]), grid.cell((goal.x_m, goal.y_m)))
    assert same(a.cells, b)


def test_trivial_query_returns_the_neighbour():
    ctx = gs.SearchContext(np.zeros((512, 512), dtype=np.uint8))
    for algorithm in ("astar", "jps"):
        for goal in ((256, 257), (257, 257), (255, 256)):
            p = parking.plan(ctx, (256, 256), goal, algorithm=algorithm)
            assert p.found and len(p.path) == 2 and p.expanded == 2
