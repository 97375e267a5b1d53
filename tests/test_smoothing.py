"""Tests for parking.grid.smoothing (paper Section 2, Eqs. 6-7)."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from parking.grid.astar import plan
from parking.grid.smoothing import (
    is_collision_free,
    path_collisions,
    smooth,
    smooth_report,
    smoothing_converges,
    smoothing_iteration_matrix,
    smoothing_spectral_radius,
    smoothing_weight_limit,
)

try:
    from tests import naive
except ImportError:
    import naive

WD, WS = 0.1, 0.65  # the paper's weights
PROPERTY = settings(
    max_examples=200,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def zigzag(n):
    """A long path with a saw-tooth column: excites the highest-frequency mode."""
    return np.array([(i, i % 2) for i in range(n)], dtype=float)


@st.composite
def random_paths(draw, min_points=1, max_points=60):
    n = draw(st.integers(min_points, max_points))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    steps = rng.integers(-1, 2, size=(n, 2))
    return np.cumsum(steps, axis=0).astype(float)


def poisson_matrix(n_points, wd, ws):
    """A of the fixed-point system A x = b for the N - 2 interior points."""
    m = n_points - 2
    return (wd + 2 * ws) * np.eye(m) - ws * (np.eye(m, k=1) + np.eye(m, k=-1))


# --------------------------------------------------------------------------- basics


@PROPERTY
@given(random_paths(), st.sampled_from([(0.1, 0.65), (0.5, 0.3), (0.05, 0.9), (1.0, 0.0)]))
def test_endpoints_fixed_and_matches_naive_loop(path, weights):
    wd, ws = weights
    before = path.copy()
    r = smooth_report(path, wd, ws)
    assert np.array_equal(path, before), "input is not modified"
    assert r.path.dtype == np.float64 and r.path.shape == path.shape
    assert np.array_equal(r.path[0], path[0]) and np.array_equal(r.path[-1], path[-1])
    assert r.converged and r.iterations <= 10_000 and r.final_change < 1e-6
    if len(path) >= 3:
        ref, sweeps = naive.smooth_gs(path, wd, ws)
        np.testing.assert_allclose(r.path, ref, rtol=0, atol=1e-12)
        assert r.iterations == sweeps


def test_three_point_hand_computed():
    # One interior point: x1 = (wd*p1 + ws*(x0 + x2)) / (wd + 2 ws).
    #   row: (0.1*1 + 0.65*(0 + 2)) / 1.4 = 1.4 / 1.4 = 1
    #   col: (0.1*1 + 0.65*(0 + 0)) / 1.4 = 0.1 / 1.4 = 1/14 = 0.0714285714...
    # Each sweep multiplies the error by 1 - wd - 2 ws = -0.4; the sweep-k change is
    # 1.4 * (13/14) * 0.4**(k-1) = 1.3 * 0.4**(k-1), first below 1e-6 at k = 17.
    r = smooth_report([(0, 0), (1, 1), (2, 0)], WD, WS, tolerance=1e-6)
    assert r.converged and r.iterations == 17
    np.testing.assert_allclose(r.path, [[0, 0], [1, 1 / 14], [2, 0]], atol=1e-6)
    tight = smooth([(0, 0), (1, 1), (2, 0)], WD, WS, tolerance=1e-14)
    np.testing.assert_allclose(tight[1], [1.0, 1 / 14], atol=1e-14)


def test_short_paths_are_copied():
    for p in ([[3.0, 4.0]], [[0, 0], [5, 5]]):
        arr = np.array(p, dtype=float)
        out = smooth(arr)
        assert out is not arr and np.array_equal(out, arr) and out.dtype == np.float64
        r = smooth_report(arr)
        assert r.converged and r.iterations == 0


def test_paper_weights_converge_on_astar_paths():
    rng = np.random.default_rng(0)
    for _ in range(10):
        grid = rng.random((60, 60)) < 0.2
        grid[0, 0] = grid[59, 59] = False
        p = plan(grid, (0, 0), (59, 59))
        if not p.found:
            continue
        r = smooth_report(p.path, WD, WS)
        assert r.converged and r.iterations < 1000
    assert smooth_report(zigzag(500), WD, WS).converged


def test_fixed_point_solves_the_linear_system():
    path = zigzag(40) + np.linspace(0, 3, 40)[:, None]
    x = smooth(path, WD, WS, tolerance=1e-13)
    A = poisson_matrix(len(path), WD, WS)
    b = WD * path[1:-1].copy()
    b[0] += WS * path[0]
    b[-1] += WS * path[-1]
    np.testing.assert_allclose(A @ x[1:-1], b, atol=1e-11)
    np.testing.assert_allclose(x[1:-1], np.linalg.solve(A, b), atol=1e-10)
    assert np.all(np.linalg.eigvalsh(A) > 0)  # SPD


# --------------------------------------------------------------------------- order and spectra


def test_jacobi_diverges_with_paper_weights_gauss_seidel_does_not():
    path = zigzag(100)
    jac = smooth_report(path, WD, WS, order="jacobi")
    assert not jac.converged and not math.isfinite(jac.final_change)
    assert jac.iterations < 10_000  # stopped at the first non-finite sweep
    gs = smooth_report(path, WD, WS, order="gauss-seidel")
    assert gs.converged
    # Below the Jacobi limit both orders reach the same fixed point.
    jac_ok = smooth_report(path, WD, 0.4, order="jacobi", tolerance=1e-12)
    gs_ok = smooth_report(path, WD, 0.4, tolerance=1e-12)
    assert jac_ok.converged and gs_ok.converged
    np.testing.assert_allclose(jac_ok.path, gs_ok.path, atol=1e-9)


def test_gauss_seidel_above_limit_does_not_converge():
    r = smooth_report(zigzag(30), WD, 0.97, max_iterations=5000)
    assert not r.converged


def test_max_iterations_reported_and_warned():
    r = smooth_report(zigzag(200), WD, WS, max_iterations=3)
    assert not r.converged and r.iterations == 3 and math.isfinite(r.final_change)
    with pytest.warns(RuntimeWarning, match="did not converge in 3 sweeps"):
        smooth(zigzag(200), WD, WS, max_iterations=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        smooth(zigzag(200), WD, WS)


def test_spectral_radius_bounds():
    assert smoothing_weight_limit(WD, "gauss-seidel") == pytest.approx(0.95)
    assert smoothing_weight_limit(WD, "jacobi") == pytest.approx(0.475)
    for n in (3, 10, 50, 120):
        assert smoothing_converges(WD, 0.94, n, "gauss-seidel")
        assert not smoothing_converges(WD, 0.96, n, "gauss-seidel")
        assert smoothing_converges(WD, WS, n, "gauss-seidel")
    assert smoothing_converges(WD, 0.47, 200, "jacobi")
    assert not smoothing_converges(WD, 0.48, 200, "jacobi")
    assert not smoothing_converges(WD, WS, 200, "jacobi")
    assert smoothing_spectral_radius(WD, WS, 2) == 0.0


@pytest.mark.parametrize("n", [3, 7, 40])
def test_jacobi_eigenvalues_closed_form(n):
    G = smoothing_iteration_matrix(WD, WS, n, "jacobi")
    k = np.arange(1, n - 1)
    expected = 1 - WD - 4 * WS * np.sin(k * np.pi / (2 * (n - 1))) ** 2
    np.testing.assert_allclose(np.sort(np.linalg.eigvalsh(G)), np.sort(expected), atol=1e-12)


def test_iteration_matrix_predicts_one_sweep():
    # e_next = G e for the error against the fixed point, both orders.
    path = zigzag(12)
    fixed_point = smooth(path, WD, 0.3, tolerance=1e-14)
    for order in ("gauss-seidel", "jacobi"):
        one = smooth_report(path, WD, 0.3, max_iterations=1, order=order).path
        G = smoothing_iteration_matrix(WD, 0.3, len(path), order)
        e0 = path[1:-1] - fixed_point[1:-1]
        np.testing.assert_allclose(one[1:-1] - fixed_point[1:-1], G @ e0, atol=1e-12)


# --------------------------------------------------------------------------- collisions


def test_collision_rule_hand_cases():
    grid = np.zeros((3, 3), dtype=np.uint8)
    grid[1, 1] = 1
    assert is_collision_free([(0, 0), (0, 1), (0, 2)], grid)  # along the top row
    assert is_collision_free([(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)], grid)
    assert not is_collision_free([(0, 1), (1, 2)], grid)  # corner cut past (1, 1)
    pb, sb = path_collisions([(0.0, 0.0), (0.6, 1.0)], grid)  # ends inside (1, 1)
    assert pb.tolist() == [False, True] and sb.tolist() == [True]
    pb, sb = path_collisions([(0.0, 0.2), (0.2, 2.0)], grid)  # passes above (1, 1)
    assert not pb.any() and not sb.any()
    pb, sb = path_collisions([(0.0, 0.0), (0.55, 1.0), (0.0, 2.0)], grid)
    assert pb.tolist() == [False, True, False]
    # A segment just grazing the blocked square at one corner point counts.
    pb, sb = path_collisions([(0.0, 0.0), (1.0, 1.0)], np.array([[0, 1], [0, 0]]))
    assert sb.tolist() == [True]
    pb, sb = path_collisions([(0.0, 1.0), (1.0, 0.0)], np.array([[0, 0], [0, 1]]))
    assert sb.tolist() == [True]
    # Leaving the grid collides.
    pb, sb = path_collisions([(0.0, 0.0), (-0.6, 0.0)], np.zeros((2, 2)))
    assert pb.tolist() == [False, True] and sb.tolist() == [True]
    pb, sb = path_collisions([(0.0, 0.0), (0.0, 1e300)], np.zeros((2, 2)))
    assert sb.tolist() == [True]


def test_thin_corner_clip_is_detected():
    # The segment cuts a small triangle (r, c >= 0.5, r + c <= 1.04) off the blocked
    # square's corner; points sampled every <= 0.25 cell along it all miss the square,
    # the exact segment/square test does not.
    grid = np.zeros((3, 3), dtype=np.uint8)
    grid[1, 1] = 1
    a, b = np.array([0.0, 1.04]), np.array([0.9, 0.14])
    assert not is_collision_free([a, b], grid)
    n_steps = math.ceil(np.linalg.norm(b - a) / 0.25)
    samples = a + np.linspace(0, 1, n_steps + 1)[:, None] * (b - a)
    cells = np.floor(samples + 0.5).astype(int)
    assert not any((cells == [1, 1]).all(axis=1))


def wall_grid():
    """9 x 9 grid with a 6 x 3 block standing on the bottom edge in the middle."""
    grid = np.zeros((9, 9), dtype=np.uint8)
    grid[3:, 3:6] = 1
    return grid


def test_grid_mode_keeps_clear_of_the_wall():
    grid = wall_grid()
    raw = plan(grid, (8, 0), (8, 8)).path  # up the left side, over the top, down
    assert is_collision_free(raw, grid)
    free = smooth(raw, WD, WS)
    assert not is_collision_free(free, grid), "unconstrained smoothing cuts the corners"
    r = smooth_report(raw, WD, WS, grid=grid)
    assert is_collision_free(r.path, grid)
    assert r.converged and r.pinned >= 1 and r.rounds >= 2
    assert r.pinned == r.fixed[1:-1].sum()
    assert np.array_equal(r.path[r.fixed], raw[r.fixed].astype(float))
    assert np.array_equal(r.path[[0, -1]], raw[[0, -1]].astype(float))
    assert np.abs(r.path - raw).max() > 0.5  # still smoothed on the free stretches


def test_grid_mode_tight_corner_can_pin_to_raw():
    # A path hugging an inside corner of a 2-wide corridor cannot move at all.
    grid = np.ones((5, 7), dtype=np.uint8)
    grid[:2, :] = 0
    grid[:, :2] = 0
    raw = plan(grid, (4, 1), (1, 6)).path
    assert raw.tolist() == [[4, 1], [3, 1], [2, 1], [1, 1], [1, 2], [1, 3], [1, 4], [1, 5], [1, 6]]
    assert not is_collision_free(smooth(raw, WD, WS), grid)
    r = smooth_report(raw, WD, WS, grid=grid)
    assert is_collision_free(r.path, grid) and np.array_equal(r.path, raw)


@settings(max_examples=120, derandomize=True, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.1, 0.25, 0.4]), st.sampled_from([4, 8]))
def test_grid_mode_always_collision_free(seed, density, connectivity):
    rng = np.random.default_rng(seed)
    grid = rng.random((25, 25)) < density
    grid[0, 0] = grid[24, 24] = False
    p = plan(grid, (0, 0), (24, 24), connectivity=connectivity)
    if not p.found:
        return
    assert is_collision_free(p.path, grid), "raw A* paths pass the collision rule"
    r = smooth_report(p.path, WD, WS, grid=grid)
    assert is_collision_free(r.path, grid)
    assert np.array_equal(r.path[[0, -1]], p.path[[0, -1]])
    assert r.pinned == r.fixed[1:-1].sum()


def test_grid_mode_with_diverging_order_falls_back_to_raw():
    grid = np.zeros((3, 100), dtype=np.uint8)
    raw = zigzag(100)[:, ::-1].copy()  # rows 0/1, columns 0..99
    r = smooth_report(raw, WD, WS, grid=grid, order="jacobi")
    assert not r.converged and np.array_equal(r.path, raw) and r.pinned == 98


def test_raw_path_must_be_collision_free():
    with pytest.raises(ValueError, match="not collision-free.*point 1"):
        smooth([(0, 0), (4, 4), (1, 0)], grid=wall_grid())
    with pytest.raises(ValueError, match="not collision-free.*segment 0"):
        smooth([(1, 0), (0, 1)], grid=np.array([[1, 0], [0, 0]]))  # corner cut


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"path": np.zeros((3, 3))}, r"path must have shape \(N, 2\)"),
        ({"path": np.zeros(4)}, r"path must have shape \(N, 2\)"),
        ({"path": np.zeros((0, 2))}, "at least one point"),
        ({"path": [[0, 0], [np.nan, 1], [2, 2]]}, "finite"),
        ({"path": [["a", "b"]]}, r"\(N, 2\) array of numbers"),
        ({"weight_data": -0.1}, "weight_data must be a finite number >= 0"),
        ({"weight_data": math.nan}, "weight_data must be a finite number >= 0"),
        ({"weight_smooth": math.inf}, "weight_smooth must be a finite number >= 0"),
        ({"weight_smooth": "0.5"}, "weight_smooth must be a finite number >= 0"),
        ({"tolerance": 0.0}, "tolerance must be a finite number > 0"),
        ({"tolerance": -1e-6}, "tolerance must be a finite number > 0"),
        ({"max_iterations": 0}, "max_iterations must be an integer >= 1"),
        ({"max_iterations": 10.5}, "max_iterations must be an integer >= 1"),
        ({"order": "sor"}, "order must be one of .'gauss-seidel', 'jacobi'."),
        ({"grid": np.zeros((2, 2, 2))}, "grid must be a 2-D array"),
        ({"grid": np.zeros((0, 3))}, "grid must not be empty"),
    ],
)
def test_bad_inputs(kwargs, message):
    args = {"path": [[0, 0], [1, 1], [2, 2]], **kwargs}
    with pytest.raises(ValueError, match=message):
        smooth(**args)


def test_spectral_helpers_validate():
    with pytest.raises(ValueError, match="order must be one of"):
        smoothing_spectral_radius(WD, WS, 10, "sor")
    with pytest.raises(ValueError, match="weight_smooth"):
        smoothing_converges(WD, -1.0, 10)
    with pytest.raises(ValueError, match="n_points"):
        smoothing_iteration_matrix(WD, WS, 0)
