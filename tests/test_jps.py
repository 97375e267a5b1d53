"""Tests for Jump Point Search and JPS+: ``plan(..., algorithm="jps" | "jps_plus")`` (parking/grid/jps.py)."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from strategies import draw_endpoints

from parking.grid.astar import plan
from parking.grid.context import Plan, heuristic_admissible, heuristic_names, path_length
from parking import SearchContext
import parking.grid.jps as jps
from parking.grid.movingai import read_map, read_scenarios

try:
    from tests import naive
except ImportError:  # tests/ itself on sys.path (pytest rootdir-less import)
    import naive

SQRT2 = math.sqrt(2.0)
DATA = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "movingai"
MAPS = sorted(p.name for p in DATA.glob("*.map"))
JUMP = ("jps", "jps_plus")  # the two algorithms of parking.grid.jps
PROPERTY = settings(
    max_examples=200,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)


# --------------------------------------------------------------------------- helpers


@st.composite
def grid_problems(draw, max_side=30):
    """A random grid with free start and goal cells.

    Obstacles are either independent cells at one of several densities or a few
    random rectangles (walls and rooms: long open runs whose ends create the
    forced neighbours JPS must find).
    """
    low = max_side // 2 if draw(st.booleans()) else 1
    h = draw(st.integers(low, max_side))
    w = draw(st.integers(low, max_side))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    if draw(st.booleans()):
        density = draw(st.sampled_from([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7]))
        grid = rng.random((h, w)) < density
    else:
        grid = np.zeros((h, w), dtype=bool)
        for _ in range(draw(st.integers(1, 12))):
            r0, c0 = rng.integers(0, h), rng.integers(0, w)
            grid[r0 : r0 + rng.integers(1, 10), c0 : c0 + rng.integers(1, 10)] = True
    start, goal = draw_endpoints(draw, h, w)
    grid[start] = False
    grid[goal] = False
    return grid.astype(np.uint8), start, goal


def assert_legal_path(grid, p: Plan, start, goal):
    """Every cell free, every step to one of the 8 neighbours, no corner cut,
    start -> goal, and the recomputed length equals ``p.cost``."""
    path = p.path
    assert path.dtype == np.int64 and path.ndim == 2 and path.shape[1] == 2
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    H, W = grid.shape
    length = 0.0
    for i, (r, c) in enumerate(path.tolist()):
        assert 0 <= r < H and 0 <= c < W and grid[r, c] == 0, (r, c)
        if i == 0:
            continue
        pr, pc = path[i - 1].tolist()
        dr, dc = r - pr, c - pc
        assert max(abs(dr), abs(dc)) == 1, f"step {i} is not to a neighbour"
        if dr and dc:
            assert grid[pr + dr, pc] == 0 and grid[pr, pc + dc] == 0, f"corner cut at step {i}"
            length += SQRT2 * p.D
        else:
            length += p.D
    assert length == pytest.approx(p.cost, rel=1e-12, abs=1e-9)
    assert path_length(path) * p.D == pytest.approx(p.cost, rel=1e-12, abs=1e-9)


# --------------------------------------------------------------------------- properties


@pytest.mark.parametrize("algorithm", JUMP)
@PROPERTY
@given(grid_problems())
def test_matches_naive_dijkstra(algorithm, problem):
    grid, start, goal = problem
    opt_cost, naive_expanded = naive.dijkstra(grid, start, goal, 8)
    for heuristic in heuristic_names:
        p = plan(grid, start, goal, heuristic=heuristic, algorithm=algorithm)
        assert p.algorithm == algorithm and p.heuristic == heuristic and p.connectivity == 8
        assert p.found == math.isfinite(opt_cost)
        if not p.found:
            assert p.path.shape == (0, 2) and p.path.dtype == np.int64
            assert p.cost == math.inf
            continue
        assert_legal_path(grid, p, start, goal)
        if heuristic_admissible(heuristic, 8):
            assert p.cost == pytest.approx(opt_cost, rel=1e-12, abs=1e-9)
            # Each closed jump point is a distinct cell with distance <= cost.
            assert 1 <= p.expanded <= naive_expanded
        else:  # manhattan on 8: legal but possibly longer
            assert p.cost >= opt_cost - 1e-9


@pytest.mark.parametrize("algorithm", JUMP)
@settings(max_examples=60, derandomize=True, deadline=None)
@given(grid_problems(max_side=16), st.sampled_from([0.25, 0.5, 1.5, 2.0, 3.0]))
def test_D_scales_cost(algorithm, problem, D):
    grid, start, goal = problem
    opt_cost, _ = naive.dijkstra(grid, start, goal, 8, D=D)
    for heuristic in heuristic_names:
        p = plan(grid, start, goal, heuristic=heuristic, D=D, algorithm=algorithm)
        assert p.found == math.isfinite(opt_cost) and p.D == D
        if not p.found:
            continue
        assert_legal_path(grid, p, start, goal)
        if heuristic_admissible(heuristic, 8, D):
            assert p.cost == pytest.approx(opt_cost, rel=1e-12, abs=1e-9)
        else:
            assert p.cost >= opt_cost - 1e-9


@pytest.mark.parametrize("algorithm", JUMP)
@settings(max_examples=40, derandomize=True, deadline=None)
@given(grid_problems())
def test_keep_closed_marks_the_jump_points(algorithm, problem):
    grid, start, goal = problem
    p = plan(grid, start, goal, algorithm=algorithm, keep_closed=True)
    assert p.closed.shape == grid.shape and p.closed.dtype == bool
    assert int(p.closed.sum()) == p.expanded
    assert not np.any(p.closed & (grid != 0))
    assert p.closed[start]
    if p.found:
        assert p.closed[goal]
        # The turning cells of the path are all jump points (closed).
        steps = np.diff(p.path, axis=0)
        turns = np.flatnonzero(np.any(steps[1:] != steps[:-1], axis=1)) + 1
        assert p.closed[tuple(p.path[turns].T)].all()
    assert plan(grid, start, goal, algorithm=algorithm).closed is None


@pytest.mark.parametrize("algorithm", JUMP)
def test_larger_grids_match_astar(algorithm):
    # Bigger than the property tests (longer jumps, heap growth past its initial
    # 1024 entries with the zero heuristic); A* is the reference here.
    rng = np.random.default_rng(2021)
    for n, density in [(64, 0.1), (96, 0.3), (128, 0.2), (200, 0.35)]:
        grid = (rng.random((n, n)) < density).astype(np.uint8)
        for _ in range(6):
            r0, c0 = rng.integers(0, n, size=2)
            grid[r0 : r0 + rng.integers(2, n // 3), c0 : c0 + rng.integers(2, 6)] = 1
        free = np.argwhere(grid == 0)
        for q in range(12):
            start, goal = (tuple(int(v) for v in free[i]) for i in rng.integers(0, len(free), 2))
            for heuristic in ("diagonal", "zero") if q < 3 else ("diagonal",):
                ref = plan(grid, start, goal, heuristic=heuristic)
                p = plan(grid, start, goal, heuristic=heuristic, algorithm=algorithm)
                assert p.found == ref.found
                if p.found:
                    assert p.cost == pytest.approx(ref.cost, rel=1e-12)
                    assert_legal_path(grid, p, start, goal)


def test_heap_helpers_sort_and_grow():
    from parking.grid.context import _heap_pop, _heap_push

    rng = np.random.default_rng(0)
    keys = rng.integers(0, 50, size=(5000, 2))  # many equal first words
    heap = np.empty((4, 2), dtype=np.int64)
    size = np.uint64(0)
    for k0, k1 in keys:
        heap = _heap_push(heap, size, k0, k1)
        size += np.uint64(1)
    assert heap.shape[0] >= 5000
    out = []
    while size > 0:
        out.append(_heap_pop(heap, size))
        size -= np.uint64(1)
    assert out == sorted(map(tuple, keys.tolist()))


# --------------------------------------------------------------------------- hand-made


@pytest.mark.parametrize("algorithm", JUMP)
def test_open_grid(algorithm):
    grid = np.zeros((6, 9), dtype=bool)
    p = plan(grid, (0, 0), (5, 8), algorithm=algorithm, keep_closed=True)
    assert p.cost == pytest.approx(5 * SQRT2 + 3)
    assert p.path.tolist() == [[i, i] for i in range(6)] + [[5, 6], [5, 7], [5, 8]]
    # Jump points: the start, the turn where the eastward scan sees the goal, the goal.
    assert np.argwhere(p.closed).tolist() == [[0, 0], [5, 5], [5, 8]]
    assert p.expanded == 3


@pytest.mark.parametrize("algorithm", JUMP)
def test_corridor(algorithm):
    grid = np.ones((3, 7), dtype=np.uint8)
    grid[1, :] = 0
    for heuristic in heuristic_names:
        p = plan(grid, (1, 0), (1, 6), heuristic=heuristic, algorithm=algorithm)
        assert p.found and p.cost == 6.0
        assert p.path.tolist() == [[1, c] for c in range(7)]
        assert p.expanded == 2  # the whole corridor is one jump


@pytest.mark.parametrize("algorithm", JUMP)
def test_forced_neighbours_round_a_wall_end(algorithm):
    # Without corner cutting the path cannot clip the wall's end (1, 1):
    # . . . . .
    # # # . . .      start (0, 0), goal (2, 0)
    # . . . . .
    grid = np.array([[0, 0, 0, 0, 0], [1, 1, 0, 0, 0], [0, 0, 0, 0, 0]], dtype=np.uint8)
    p = plan(grid, (0, 0), (2, 0), algorithm=algorithm, keep_closed=True)
    assert p.cost == 6.0 == naive.dijkstra(grid, (0, 0), (2, 0), 8)[0]
    assert p.path.tolist() == [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]]
    # (0, 2) has the forced neighbour (1, 2) of an eastward move, (2, 2) the forced
    # neighbour (2, 1) of a southward one.
    assert np.argwhere(p.closed).tolist() == [[0, 0], [0, 2], [2, 0], [2, 2]]


@pytest.mark.parametrize("algorithm", JUMP)
def test_diagonal_squeeze_is_refused(algorithm):
    grid = np.array([[0, 1], [1, 0]], dtype=np.uint8)
    for heuristic in heuristic_names:
        p = plan(grid, (0, 0), (1, 1), heuristic=heuristic, algorithm=algorithm)
        assert not p.found and p.cost == math.inf
        assert p.path.shape == (0, 2) and p.path.dtype == np.int64
        assert p.expanded == 1


@pytest.mark.parametrize("algorithm", JUMP)
def test_one_blocked_corner_forces_detour(algorithm):
    grid = np.array([[0, 1], [0, 0]], dtype=np.uint8)
    p = plan(grid, (0, 0), (1, 1), algorithm=algorithm)
    assert p.cost == 2.0 and p.path.tolist() == [[0, 0], [1, 0], [1, 1]]


@pytest.mark.parametrize("algorithm", JUMP)
def test_unreachable_goal(algorithm):
    grid = np.zeros((5, 5), dtype=np.uint8)
    grid[:, 2] = 1
    p = plan(grid, (0, 0), (4, 4), heuristic="euclidean", algorithm=algorithm)
    assert not p.found and p.cost == math.inf
    assert p.path.shape == (0, 2) and p.path.dtype == np.int64


@pytest.mark.parametrize("algorithm", JUMP)
def test_start_equals_goal(algorithm):
    grid = np.zeros((3, 4), dtype=np.uint8)
    p = plan(grid, (1, 2), (1, 2), algorithm=algorithm)
    assert p.found and p.cost == 0.0 and p.path.tolist() == [[1, 2]] and p.expanded == 1
    p1 = plan(np.zeros((1, 1)), (0, 0), (0, 0), algorithm=algorithm)
    assert p1.found and p1.cost == 0.0


@pytest.mark.parametrize("algorithm", JUMP)
def test_deterministic_read_only_and_recorded(algorithm):
    rng = np.random.default_rng(7)
    grid = rng.random((60, 80)) < 0.3
    grid[0, 0] = grid[59, 79] = False
    a = plan(grid, (0, 0), (59, 79), algorithm=algorithm)
    b = plan(grid, (0, 0), (59, 79), algorithm=algorithm)
    assert np.array_equal(a.path, b.path) and a.cost == b.cost and a.expanded == b.expanded
    assert a.algorithm == algorithm and f"algorithm={algorithm!r}" in repr(a)
    with pytest.raises(ValueError):
        a.path[0, 0] = 5
    ref = plan(grid, (0, 0), (59, 79))
    assert ref.algorithm == "astar" and a.cost == pytest.approx(ref.cost, rel=1e-12)
    # Any nonzero value is an obstacle, any layout is accepted, as for A*.
    for variant in (grid.astype(np.float64) * 2.5, np.asfortranarray(grid), grid.tolist()):
        v = plan(variant, (0, 0), (59, 79), algorithm=algorithm)
        assert np.array_equal(v.path, a.path) and v.cost == a.cost


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"algorithm": "dijkstra"}, r"algorithm must be one of \('astar', 'jps', 'jps_plus'\), got 'dijkstra'"),
        ({"algorithm": "JPS"}, r"algorithm must be one of \('astar', 'jps', 'jps_plus'\), got 'JPS'"),
        ({"algorithm": None}, r"algorithm must be one of \('astar', 'jps', 'jps_plus'\), got None"),
        (
            {"algorithm": "jps", "connectivity": 4},
            "algorithm 'jps' needs connectivity=8, got connectivity=4",
        ),
        (
            {"algorithm": "jps_plus", "connectivity": 4},
            "algorithm 'jps_plus' needs connectivity=8, got connectivity=4",
        ),
        ({"algorithm": "jps", "heuristic": "octile"}, "heuristic must be one of"),
        ({"algorithm": "jps", "D": 0.0}, "D must be a finite number > 0"),
    ],
)
def test_bad_parameters(kwargs, message):
    grid = np.zeros((4, 5), dtype=np.uint8)
    with pytest.raises(ValueError, match=message):
        plan(grid, (0, 0), (3, 4), **kwargs)


@pytest.mark.parametrize("algorithm", JUMP)
def test_bad_cells_are_checked_as_for_astar(algorithm):
    grid = np.zeros((4, 5), dtype=np.uint8)
    grid[2, 2] = 1
    with pytest.raises(ValueError, match=r"goal \(2, 2\) is on an obstacle"):
        plan(grid, (0, 0), (2, 2), algorithm=algorithm)
    with pytest.raises(ValueError, match="outside the 4 x 5 grid"):
        plan(grid, (0, 0), (4, 0), algorithm=algorithm)


# --------------------------------------------------------------------------- Moving AI


def sample(scenarios, k=50):
    """k rows at a fixed stride, plus the first row of the longest bucket."""
    stride = max(1, len(scenarios) // k)
    rows = scenarios[::stride][:k]
    top = max(s.bucket for s in scenarios)
    rows.append(next(s for s in scenarios if s.bucket == top))
    return rows


@pytest.mark.parametrize("algorithm", JUMP)
@pytest.mark.parametrize("name", MAPS)
def test_movingai_optimal_lengths(name, algorithm):
    grid = read_map(DATA / name)
    for s in sample(read_scenarios(DATA / f"{name}.scen")):
        p = plan(grid, s.start, s.goal, heuristic="diagonal", algorithm=algorithm)
        assert p.found, (name, s)
        assert abs(p.cost - s.optimal_length) <= 1e-4 * s.optimal_length + 0.01, (name, s, p.cost)
        ref = plan(grid, s.start, s.goal, heuristic="diagonal", algorithm="astar")
        assert p.cost == pytest.approx(ref.cost, rel=1e-12), (name, s)
        assert_legal_path(grid, p, s.start, s.goal)


# --------------------------------------------------------------------------- the jumps against slow references


def slow_straight(blocked, r, c, dr, dc, goal):
    """The cell-by-cell jump of parking.grid.jps's docstring, on a padded bool grid."""
    lr, lc = (1, 0) if dr == 0 else (0, 1)
    side_a, side_b = blocked[r + lr, c + lc], blocked[r - lr, c - lc]
    while True:
        r, c = r + dr, c + dc
        if blocked[r, c]:
            return None
        if (r, c) == goal:
            return (r, c)
        now_a, now_b = blocked[r + lr, c + lc], blocked[r - lr, c - lc]
        if (side_a and not now_a) or (side_b and not now_b):
            return (r, c)
        side_a, side_b = now_a, now_b


@pytest.mark.parametrize("seed", range(3))
def test_block_scan_equals_the_cell_by_cell_jump(seed):
    rng = np.random.default_rng(seed)
    occ = (rng.random((70, 150)) < 0.15).astype(np.uint8)  # rows longer than two words
    ctx = SearchContext(occ)
    jps.prepare(ctx, "jps")
    stops = ctx.jump_tables["jps"][0]
    blocked = np.pad(occ, 1, constant_values=1).astype(bool)
    Wp = ctx.Wp
    free = np.argwhere(~blocked)
    for k in range(300):
        r, c = map(int, free[rng.integers(len(free))])
        goal = tuple(map(int, free[rng.integers(len(free))])) if k % 3 else (r, int(free[k % len(free)][1]))
        for k, (dr, dc) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1))):  # N, S, W, E
            want = slow_straight(blocked, r, c, dr, dc, goal)
            got = jps._scan_straight(ctx.mark, stops, Wp, r, c, k, goal[0], goal[1])
            assert (None if got < 0 else divmod(got, Wp)) == want, (r, c, dr, dc, goal)


def slow_jump_table(blocked):
    """JPS+ distances by walking each line cell by cell (the rules of parking.grid.jps's docstring)."""
    H, W = blocked.shape
    dirs = list(zip((-1, 1, 0, 0, -1, -1, 1, 1), (0, 0, -1, 1, -1, 1, -1, 1)))
    table = np.zeros((H, W, 8), dtype=np.int64)

    def straight_jump(r, c, dr, dc):
        return slow_straight(blocked, r, c, dr, dc, goal=None)

    for r, c in np.argwhere(~blocked):
        for k, (dr, dc) in enumerate(dirs):
            y, n = (r, c), 0
            while True:
                yr, yc = y[0] + dr, y[1] + dc
                if blocked[yr, yc] or (dr and dc and (blocked[y[0] + dr, y[1]] or blocked[y[0], y[1] + dc])):
                    table[r, c, k] = -n
                    break
                y, n = (yr, yc), n + 1
                if k < 4:
                    if straight_jump(y[0] - dr, y[1] - dc, dr, dc) == y:  # y has a forced neighbour
                        table[r, c, k] = n
                        break
                elif straight_jump(*y, dr, 0) is not None or straight_jump(*y, 0, dc) is not None:
                    table[r, c, k] = n
                    break
    return table


@pytest.mark.parametrize("seed", range(3))
def test_jump_table_equals_the_cell_by_cell_walk(seed):
    rng = np.random.default_rng(seed)
    occ = (rng.random((23, 71)) < (0.1, 0.25, 0.4)[seed]).astype(np.uint8)  # rows longer than a word
    ctx = SearchContext(occ)
    seconds = jps.prepare(ctx, "jps_plus")
    assert seconds > 0 and jps.prepare(ctx, "jps_plus") == seconds  # built once, kept in the context
    table = ctx.jump_tables["jps_plus"][0].reshape(occ.shape[0] + 2, occ.shape[1] + 2, 8)
    blocked = np.pad(occ, 1, constant_values=1).astype(bool)
    want = slow_jump_table(blocked)
    assert np.array_equal(table[~blocked], want[~blocked])
    assert not table[blocked].any()


def test_prepare_refuses_other_algorithms():
    with pytest.raises(ValueError, match="algorithm must be 'jps' or 'jps_plus' here, got 'astar'"):
        jps.prepare(SearchContext(np.zeros((3, 3))), "astar")


def test_the_paper_lot_queries_match_astar():
    from parking.lot.model import load_lot
    from parking.studies.benchmark import lot_problem

    problem = lot_problem(load_lot())
    ctx = SearchContext(problem.grid.occupancy)
    field = naive.distances(problem.grid.occupancy, problem.start, 8)  # one Dijkstra for the 14 goals
    for q in problem.queries:
        ref = plan(ctx, problem.start, q.goal)
        ref_cost = field[tuple(q.goal)]
        assert ref.cost == pytest.approx(ref_cost, rel=1e-12)
        for algorithm in JUMP:
            p = plan(ctx, problem.start, q.goal, algorithm=algorithm)
            assert p.found and p.cost == pytest.approx(ref_cost, rel=1e-12), (q.slot, algorithm)
            assert_legal_path(problem.grid.occupancy, p, problem.start, q.goal)


def test_planner_config_cli_and_route_accept_jps_plus(capsys):
    from parking.__main__ import main
    from parking.config import ALGORITHMS, PlannerConfig

    assert ALGORITHMS == ("astar", "jps", "jps_plus")
    with pytest.raises(ValueError, match="PlannerConfig.algorithm 'jps_plus' needs connectivity 8"):
        PlannerConfig(algorithm="jps_plus", connectivity=4)
    assert main(["plan", "--slot", "3", "--algorithm", "jps_plus"]) == 0
    assert "(jps_plus, diagonal, " in capsys.readouterr().out


@pytest.mark.parametrize("name", MAPS)
def test_jps_plus_every_movingai_row_is_optimal(name):
    # Every row of every file (19,240 in all), through one context per map, as the benchmark runs it.
    grid = read_map(DATA / name)
    ctx = SearchContext(grid)
    for s in read_scenarios(DATA / f"{name}.scen"):
        p = plan(ctx, s.start, s.goal, algorithm="jps_plus")
        assert abs(p.cost - s.optimal_length) <= 1e-4 * s.optimal_length + 0.01, (name, s, p.cost)
