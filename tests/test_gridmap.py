"""Eq. 8-9 transforms against hand-computed values, round trips, and inflation
against an exact Euclidean distance transform (scipy), computed another way."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.ndimage import distance_transform_edt

from parking import GridMap

S = 0.01075269  # Eq. 8 scaling factor
OFF = 2.74  # Eq. 8 offset


def paper_grid(shape=(512, 512)):
    return GridMap(np.zeros(shape, np.uint8))


def test_defaults_are_the_papers_constants():
    g = paper_grid()
    assert g.m_per_px == 0.01075269
    assert g.offset_m == 2.74
    assert g.px_per_m == pytest.approx(93.0, abs=2e-5)  # 1/0.01075269 = 92.99998
    assert 1 / 93 == pytest.approx(0.010752688, abs=1e-9)
    assert g.offset_px == pytest.approx(254.82, abs=0.005)


@pytest.mark.parametrize("row, col, x, y", [
    (0, 0, -2.74, 2.74),  # Eq. 8 at the first pixel: the offset itself
    (256, 256, 256 * S - OFF, OFF - 256 * S),  # 0.0127, -0.0127
    (511, 0, -2.74, 2.74 - 511 * S),
    (100, 400, 400 * S - OFF, OFF - 100 * S),
])
def test_to_world_matches_eq8_by_hand(row, col, x, y):
    assert paper_grid().to_world((row, col)) == pytest.approx((x, y), abs=1e-12)


def test_eq8_at_the_image_centre_is_near_the_origin():
    x, y = paper_grid().to_world((256, 256))
    assert x == pytest.approx(0.01268864, abs=1e-8) and y == pytest.approx(-0.01268864, abs=1e-8)


def test_to_pixel_matches_eq9_up_to_the_papers_rounded_offset():
    # Eq. 9 as printed: pixel = 256 - 93 * y (row) -- our exact inverse differs by 256 - 2.74/S.
    g = paper_grid()
    ys = np.linspace(-2.5, 2.5, 11)
    rows = g.to_pixel(np.column_stack([np.zeros_like(ys), ys]))[:, 0]
    eq9 = 256 - 93 * ys
    assert np.allclose(eq9 - rows, 256 - OFF / S, atol=1e-4)
    assert 256 - OFF / S == pytest.approx(1.18, abs=0.005)


def test_arrays_of_points():
    g = paper_grid()
    pix = np.array([[0, 0], [10, 20], [300, 7]], float)
    world = g.to_world(pix)
    assert world.shape == (3, 2)
    assert np.allclose(g.to_pixel(world), pix, atol=1e-9)
    with pytest.raises(ValueError, match="shape"):
        g.to_world(np.zeros((3, 3)))


@given(st.floats(-2.7, 2.7), st.floats(-2.7, 2.7))
def test_world_round_trip_within_half_a_pixel(x, y):
    g = paper_grid()
    cell = np.rint(g.to_pixel((x, y)))
    back = g.to_world(cell)
    assert np.all(np.abs(back - (x, y)) <= 0.5 * g.m_per_px + 1e-12)


@given(st.integers(0, 511), st.integers(0, 511))
def test_pixel_round_trip_is_exact_enough(r, c):
    g = paper_grid()
    assert np.allclose(g.to_pixel(g.to_world((r, c))), (r, c), atol=1e-9)


def test_cell_refuses_points_off_the_view():
    with pytest.raises(ValueError, match="outside the 512 x 512 px view"):
        paper_grid().cell((4.0, 0.0))


def _brute_force_inflation(occ, radius_px):
    """Block a cell if any obstacle cell centre is within radius_px (squared integer distances)."""
    out = np.zeros_like(occ)
    obstacles = np.argwhere(occ)
    if len(obstacles) == 0:
        return out
    rr, cc = np.indices(occ.shape)
    for r, c in obstacles:
        out |= ((rr - r) ** 2 + (cc - c) ** 2 <= radius_px**2).astype(occ.dtype)
    return out


@settings(max_examples=60, deadline=None, derandomize=True)
@given(arrays(np.uint8, st.tuples(st.integers(1, 25), st.integers(1, 25)), elements=st.sampled_from([0, 0, 0, 0, 1])),
       st.floats(0.0, 6.0))
def test_inflate_blocks_exactly_the_cells_within_radius(occ, radius_px):
    g = GridMap(occ, m_per_px=0.05)
    grown = g.inflate(radius_px * 0.05).occupancy
    assert np.array_equal(grown, _brute_force_inflation(occ, radius_px * 0.05 / 0.05))
    if occ.any():
        # the same with scipy's exact Euclidean distance transform
        dist = distance_transform_edt(occ == 0)
        assert np.array_equal(grown.astype(bool), dist <= radius_px * 0.05 / 0.05 + 1e-9)


def test_inflate_on_the_paper_lot_matches_the_distance_transform(lot):
    from parking import render_topview, threshold

    grid = threshold(render_topview(lot))
    radius_m = 0.297
    grown = grid.inflate(radius_m).occupancy.astype(bool)
    dist = distance_transform_edt(grid.occupancy == 0)
    assert np.array_equal(grown, dist <= radius_m / grid.m_per_px)


def test_inflate_rejects_bad_radius():
    with pytest.raises(ValueError, match="radius_m"):
        paper_grid((4, 4)).inflate(-1)
    with pytest.raises(ValueError, match="radius_m"):
        paper_grid((4, 4)).inflate(float("nan"))


def test_gridmap_rejects_bad_arrays():
    with pytest.raises(ValueError, match="2-D"):
        GridMap(np.zeros((3, 3, 3)))
    with pytest.raises(ValueError, match="m_per_px"):
        GridMap(np.zeros((3, 3)), m_per_px=0)


def test_clearance_matches_brute_force():
    rng = np.random.default_rng(1)
    occ = (rng.random((30, 40)) < 0.05).astype(np.uint8)
    g = GridMap(occ, m_per_px=0.02)
    cells = np.argwhere(np.ones_like(occ))
    obstacles = np.argwhere(occ)
    brute = np.sqrt(((cells[:, None, :] - obstacles[None, :, :]) ** 2).sum(-1).min(axis=1)) * 0.02
    assert np.allclose(g.clearance_m(cells), brute, atol=1e-5)
    assert g.clearance_m((0.4, 0.6)) == pytest.approx(brute[1], abs=1e-5)  # the point rounds to cell (0, 1)
    assert np.isinf(GridMap(np.zeros((3, 3))).clearance_m([[1, 1]])).all()
    with pytest.raises(ValueError, match="on the 30 x 40 grid"):
        g.clearance_m([[-3, 0]])
