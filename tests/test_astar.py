"""Tests for parking.grid.astar and parking.grid.context (paper Section 2, Eqs. 1-5)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from strategies import draw_endpoints

from parking.grid.astar import plan
from parking.grid.context import (
    Plan,
    heuristic_admissible,
    heuristic_distance,
    heuristic_names,
    path_length,
)

try:
    from tests import naive
except ImportError:  # tests/ itself on sys.path (pytest rootdir-less import)
    import naive

SQRT2 = math.sqrt(2.0)
PROPERTY = settings(
    max_examples=200,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
ALL_PAIRS = [(h, c) for h in heuristic_names for c in (4, 8)]


# --------------------------------------------------------------------------- helpers


@st.composite
def grid_problems(draw, max_side=20):
    """A random grid (random dtype and density) with free start and goal cells."""
    # Half of the examples use at least half the maximum side: hypothesis favours
    # tiny values otherwise, and long paths are where search bugs show.
    low = max_side // 2 if draw(st.booleans()) else 1
    h = draw(st.integers(low, max_side))
    w = draw(st.integers(low, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7]))
    seed = draw(st.integers(0, 2**32 - 1))
    dtype = draw(st.sampled_from([np.uint8, np.bool_, np.int64, np.int32]))
    rng = np.random.default_rng(seed)
    grid = rng.random((h, w)) < density
    start, goal = draw_endpoints(draw, h, w)
    grid[start] = False
    grid[goal] = False
    if dtype is not np.bool_:
        # Any nonzero value is an obstacle, not just 1.
        grid = grid.astype(dtype) * rng.integers(1, 100, size=(h, w)).astype(dtype)
    return grid, start, goal


def assert_legal_path(grid, p: Plan, start, goal):
    """Path runs start -> goal over free cells with legal, non-corner-cutting steps."""
    path = p.path
    assert path.dtype == np.int64 and path.ndim == 2 and path.shape[1] == 2
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    H, W = grid.shape
    for r, c in path:
        assert 0 <= r < H and 0 <= c < W and grid[r, c] == 0
    steps = np.diff(path, axis=0)
    assert np.all(np.abs(steps).max(axis=1) == 1), "every step moves to a neighbour"
    diag = np.all(steps != 0, axis=1)
    if p.connectivity == 4:
        assert not diag.any()
    for (r, c), (dr, dc), is_diag in zip(path[:-1], steps, diag):
        if is_diag:
            assert grid[r + dr, c] == 0 and grid[r, c + dc] == 0, "corner cut"


# --------------------------------------------------------------------------- properties


@PROPERTY
@given(grid_problems())
def test_matches_naive_dijkstra(problem):
    grid, start, goal = problem
    for connectivity in (4, 8):
        opt_cost, naive_expanded = naive.dijkstra(grid, start, goal, connectivity)
        for heuristic in heuristic_names:
            p = plan(grid, start, goal, heuristic=heuristic, connectivity=connectivity)
            assert p.found == math.isfinite(opt_cost)
            assert p.heuristic == heuristic and p.connectivity == connectivity
            if not p.found:
                assert p.path.shape == (0, 2) and p.cost == math.inf
                # Unreachable: the whole component of start is expanded, once each.
                assert p.expanded == naive_expanded
                continue
            assert_legal_path(grid, p, start, goal)
            assert path_length(p.path) == pytest.approx(p.cost, abs=1e-9)
            if heuristic_admissible(heuristic, connectivity):
                assert p.cost == pytest.approx(opt_cost, abs=1e-9)
                assert p.expanded <= naive_expanded
            else:  # manhattan on 8: legal but possibly longer
                assert p.cost >= opt_cost - 1e-9
            assert p.expanded >= len(p.path)


@PROPERTY
@given(grid_problems(max_side=12), st.sampled_from([0.25, 0.5, 1.5, 2.0, 3.0]))
def test_D_scales_cost_and_admissibility_rule(problem, D):
    grid, start, goal = problem
    for connectivity in (4, 8):
        opt_cost, _ = naive.dijkstra(grid, start, goal, connectivity, D=D)
        base = plan(grid, start, goal, heuristic="zero", connectivity=connectivity)
        for heuristic in heuristic_names:
            p = plan(grid, start, goal, heuristic=heuristic, connectivity=connectivity, D=D)
            assert p.found == base.found
            if not p.found:
                continue
            assert p.D == D
            assert p.cost == pytest.approx(D * path_length(p.path), rel=1e-12, abs=1e-9)
            if heuristic_admissible(heuristic, connectivity, D):
                assert p.cost == pytest.approx(opt_cost, abs=1e-9)
                assert p.cost == pytest.approx(D * base.cost, abs=1e-9)
            else:
                assert p.cost >= opt_cost - 1e-9


@settings(max_examples=60, derandomize=True, deadline=None)
@given(grid_problems(max_side=30))
def test_agrees_with_pyastar2d_on_4_connected(problem):
    pyastar2d = pytest.importorskip("pyastar2d")
    grid, start, goal = problem
    weights = np.where(grid != 0, np.inf, 1.0).astype(np.float32)
    ref = pyastar2d.astar_path(weights, start, goal, allow_diagonal=False)
    p = plan(grid, start, goal, heuristic="manhattan", connectivity=4)
    assert p.found == (ref is not None)
    if p.found:
        assert p.cost == len(ref) - 1


# --------------------------------------------------------------------------- hand-made


def test_corridor_known_answer():
    grid = np.ones((3, 7), dtype=np.uint8)
    grid[1, :] = 0
    for heuristic, connectivity in ALL_PAIRS:
        p = plan(grid, (1, 0), (1, 6), heuristic=heuristic, connectivity=connectivity)
        assert p.found and p.cost == 6.0
        assert p.path.tolist() == [[1, c] for c in range(7)]
        assert p.expanded == 7  # nothing else is reachable before the goal


def test_open_grid_diagonal_cost():
    grid = np.zeros((6, 9), dtype=bool)
    p = plan(grid, (0, 0), (5, 8))  # 5 diagonal + 3 straight
    assert p.cost == pytest.approx(5 * SQRT2 + 3)
    assert p.expanded == len(p.path)  # tie-breaking on h walks straight to the goal
    p4 = plan(grid, (0, 0), (5, 8), heuristic="manhattan", connectivity=4)
    assert p4.cost == 13.0 and p4.expanded == len(p4.path)


def test_diagonal_squeeze_is_refused():
    grid = np.array([[0, 1], [1, 0]], dtype=np.uint8)
    for heuristic in heuristic_names:
        p = plan(grid, (0, 0), (1, 1), heuristic=heuristic, connectivity=8)
        assert not p.found
        assert p.path.shape == (0, 2) and p.path.dtype == np.int64
        assert p.cost == math.inf
        assert p.expanded == 1


def test_one_blocked_corner_forces_detour():
    grid = np.array([[0, 1], [0, 0]], dtype=np.uint8)
    p = plan(grid, (0, 0), (1, 1), connectivity=8)
    assert p.cost == 2.0
    assert p.path.tolist() == [[0, 0], [1, 0], [1, 1]]


def test_unreachable_goal():
    grid = np.zeros((5, 5), dtype=np.uint8)
    grid[:, 2] = 1
    p = plan(grid, (0, 0), (4, 4), heuristic="euclidean", connectivity=8)
    assert not p.found and p.cost == math.inf and p.path.shape == (0, 2)
    assert p.expanded == 10  # the two free columns on the start side


def test_start_equals_goal():
    grid = np.zeros((3, 4), dtype=np.uint8)
    p = plan(grid, (1, 2), (1, 2))
    assert p.found and p.cost == 0.0 and p.path.tolist() == [[1, 2]]
    assert p.expanded == 1


def test_single_cell_grid():
    p = plan(np.zeros((1, 1)), (0, 0), (0, 0), heuristic="zero", connectivity=4)
    assert p.found and p.cost == 0.0


def test_deterministic_and_read_only():
    rng = np.random.default_rng(7)
    grid = rng.random((60, 80)) < 0.3
    grid[0, 0] = grid[59, 79] = False
    a = plan(grid, (0, 0), (59, 79))
    b = plan(grid, (0, 0), (59, 79))
    assert np.array_equal(a.path, b.path) and a.cost == b.cost and a.expanded == b.expanded
    with pytest.raises(ValueError):
        a.path[0, 0] = 5
    with pytest.raises(AttributeError):
        a.cost = 1.0


def test_D_doubles_cost():
    rng = np.random.default_rng(5)
    grid = rng.random((40, 40)) < 0.25
    grid[0, 0] = grid[39, 39] = False
    for heuristic, connectivity in [("diagonal", 8), ("manhattan", 4), ("euclidean", 8)]:
        one = plan(grid, (0, 0), (39, 39), heuristic, connectivity, D=1.0)
        two = plan(grid, (0, 0), (39, 39), heuristic, connectivity, D=2.0)
        assert one.found and two.cost == pytest.approx(2.0 * one.cost, rel=1e-12)


def test_manhattan_on_8_can_be_suboptimal():
    # Manhattan over-estimates diagonal moves on 8-connectivity (inadmissible), so
    # around this wall some queries commit to a longer detour; never a shorter one.
    grid = np.zeros((7, 7), dtype=np.uint8)
    grid[1:6, 3] = 1
    free = [tuple(int(v) for v in cell) for cell in np.argwhere(grid == 0)]
    excess = []
    for start in free:
        for goal in free:
            opt = plan(grid, start, goal, "diagonal", 8).cost
            man = plan(grid, start, goal, "manhattan", 8).cost
            assert man >= opt - 1e-12
            excess.append(man - opt)
    assert max(excess) > 0.5  # e.g. 2 - sqrt(2) or more on some queries
    worst = free[int(np.argmax(excess)) // len(free)], free[int(np.argmax(excess)) % len(free)]
    assert naive.dijkstra(grid, *worst, 8)[0] == pytest.approx(plan(grid, *worst).cost)


def test_grid_layouts_and_dtypes():
    rng = np.random.default_rng(11)
    base = rng.random((30, 40)) < 0.3
    base[0, 0] = base[29, 39] = False
    ref = plan(base, (0, 0), (29, 39))
    variants = [
        base.astype(np.uint8),
        base.astype(np.float64) * 3.5,
        np.asfortranarray(base),
        np.pad(base, 1, constant_values=True)[1:-1, 1:-1],
        base.astype(np.int8) * -1,
        base.tolist(),
    ]
    for g in variants:
        p = plan(g, np.array([0, 0]), (np.int32(29), np.int64(39)))
        assert np.array_equal(p.path, ref.path) and p.cost == ref.cost
    nan_grid = np.zeros((3, 3))
    nan_grid[1, :2] = np.nan  # NaN counts as an obstacle
    p = plan(nan_grid, (0, 0), (2, 0), connectivity=4)
    assert p.cost == 6.0


def test_heuristic_formulas():
    dr = np.array([0, 3, 5, 2])
    dc = np.array([0, 4, -1, 2])
    dx, dy = np.abs(dc), np.abs(dr)
    for D in (1.0, 2.5):
        np.testing.assert_allclose(heuristic_distance("manhattan", dr, dc, D), D * (dx + dy))
        octile = D * np.maximum(dx, dy) + (SQRT2 - 1) * D * np.minimum(dx, dy)
        np.testing.assert_allclose(heuristic_distance("diagonal", dr, dc, D), octile)
        np.testing.assert_allclose(heuristic_distance("euclidean", dr, dc, D), D * np.hypot(dx, dy))
        printed = D * (dx + dy) + (D**2 - 2 * D) * np.minimum(dx, dy)
        np.testing.assert_allclose(heuristic_distance("chebyshev", dr, dc, D), printed)
        np.testing.assert_allclose(heuristic_distance("zero", dr, dc, D), 0.0)
    np.testing.assert_allclose(heuristic_distance("chebyshev", dr, dc), np.maximum(dx, dy))


def test_admissibility_table():
    assert heuristic_admissible("manhattan", 4) and not heuristic_admissible("manhattan", 8)
    for h in ("zero", "diagonal", "euclidean"):
        assert heuristic_admissible(h, 4) and heuristic_admissible(h, 8)
        assert heuristic_admissible(h, 8, D=10.0)
    assert heuristic_admissible("chebyshev", 8, D=1.0)
    assert heuristic_admissible("chebyshev", 8, D=SQRT2)
    assert not heuristic_admissible("chebyshev", 8, D=1.5)
    assert heuristic_admissible("chebyshev", 4, D=2.0)
    assert not heuristic_admissible("chebyshev", 4, D=2.1)


def test_path_length():
    assert path_length(np.zeros((0, 2))) == 0.0
    assert path_length([[0, 0]]) == 0.0
    assert path_length([[0, 0], [1, 1], [1, 2]]) == pytest.approx(SQRT2 + 1)
    with pytest.raises(ValueError, match="shape"):
        path_length([1, 2, 3])


# --------------------------------------------------------------------------- errors


@pytest.fixture
def grid10x12():
    grid = np.zeros((10, 12), dtype=np.uint8)
    grid[4, 5] = 1
    return grid


@pytest.mark.parametrize(
    "start, goal, message",
    [
        ((10, 0), (0, 0), r"start \(10, 0\) is outside the 10 x 12 grid"),
        ((0, -1), (0, 0), r"start \(0, -1\) is outside the 10 x 12 grid"),
        ((0, 0), (3, 12), r"goal \(3, 12\) is outside the 10 x 12 grid"),
        ((4, 5), (0, 0), r"start \(4, 5\) is on an obstacle"),
        ((0, 0), (4, 5), r"goal \(4, 5\) is on an obstacle"),
        ((0.0, 1), (0, 0), "start must be a .row, col. pair of integers"),
        ((0, 1.5), (0, 0), "start must be a .row, col. pair of integers"),
        ((True, 1), (0, 0), "start must be a .row, col. pair of integers"),
        ((0, 0, 0), (0, 0), "start must be a .row, col. pair of integers"),
        ((0, 0), 3, "goal must be a .row, col. pair of integers"),
        ((0, 0), ("a", 1), "goal must be a .row, col. pair of integers"),
    ],
)
def test_bad_cells(grid10x12, start, goal, message):
    with pytest.raises(ValueError, match=message):
        plan(grid10x12, start, goal)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"heuristic": "octile"}, "heuristic must be one of .*'zero'.*'chebyshev'"),
        ({"heuristic": None}, "heuristic must be one of"),
        ({"connectivity": 6}, r"connectivity must be one of \(4, 8\)"),
        ({"connectivity": True}, "connectivity must be one of"),
        ({"connectivity": "8"}, "connectivity must be one of"),
        ({"D": 0.0}, "D must be a finite number > 0"),
        ({"D": -1.0}, "D must be a finite number > 0"),
        ({"D": math.inf}, "D must be a finite number > 0"),
        ({"D": math.nan}, "D must be a finite number > 0"),
        ({"D": "1"}, "D must be a finite number > 0"),
        ({"D": 1e307}, "D is too large for a 10 x 12 grid"),
    ],
)
def test_bad_parameters(grid10x12, kwargs, message):
    with pytest.raises(ValueError, match=message):
        plan(grid10x12, (0, 0), (9, 11), **kwargs)


@pytest.mark.parametrize(
    "grid, message",
    [
        (np.zeros((2, 3, 4)), "grid must be a 2-D array, got 3-D"),
        (np.zeros(5), "grid must be a 2-D array, got 1-D"),
        (np.zeros((0, 5)), "grid must not be empty"),
        (np.array([["a", "b"]]), "grid must have a bool, integer or float dtype"),
    ],
)
def test_bad_grids(grid, message):
    with pytest.raises(ValueError, match=message):
        plan(grid, (0, 0), (0, 0))


def test_keep_closed_marks_exactly_the_expanded_cells():
    rng = np.random.default_rng(3)
    grid = (rng.random((40, 50)) < 0.2).astype(np.uint8)
    grid[0, 0] = grid[39, 49] = 0
    for h in heuristic_names:
        p = plan(grid, (0, 0), (39, 49), heuristic=h, keep_closed=True)
        assert p.closed.shape == grid.shape and p.closed.dtype == bool
        assert int(p.closed.sum()) == p.expanded
        assert not np.any(p.closed & (grid != 0))
        if p.found:
            assert p.closed[tuple(p.path[0])]
    assert plan(grid, (0, 0), (39, 49)).closed is None
