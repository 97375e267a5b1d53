"""Rendering and colour thresholding: the grid recovers walls, lines and cars,
compared with the lot's polygons rasterised independently (matplotlib)."""

import numpy as np
import pytest
from matplotlib.path import Path as MplPath

import parking
from parking.lot.topview import COLOURS_RGB, DEFAULT_HSV_RANGES

S, OFF = 0.01075269, 2.74


def rasterise(polygons, n=512):
    """Pixels whose centres lie inside any polygon; Eq. 8 written out by hand."""
    rows, cols = np.indices((n, n))
    m_per_px = S * 512 / n
    centres = np.column_stack([cols.ravel() * m_per_px - OFF, OFF - rows.ravel() * m_per_px])
    mask = np.zeros(n * n, bool)
    for poly in polygons:
        mask |= MplPath(poly).contains_points(centres)
    return mask.reshape(n, n)


def grow(mask, k=1):
    """Dilate by k pixels in the 8-neighbourhood (3 x 3 square)."""
    out = mask.copy()
    for _ in range(k):
        m = out.copy()
        m[1:] |= out[:-1]
        m[:-1] |= out[1:]
        m[:, 1:] |= m[:, :-1].copy()
        m[:, :-1] |= m[:, 1:].copy()
        out = m
    return out


def shrink(mask, k=1):
    return ~grow(~mask, k)


def assert_recovers(found, polygons, n=512):
    reference = rasterise(polygons, n)
    # Away from the polygon edges the two must agree exactly; at the edges,
    # OpenCV's scan conversion and matplotlib's point test may differ by a pixel.
    assert np.all(found[shrink(reference)]), "a pixel well inside a polygon was not found"
    assert not np.any(found[~grow(reference)]), "a pixel well outside every polygon was marked"
    assert abs(int(found.sum()) - int(reference.sum())) <= 0.15 * reference.sum()


OCCUPIED = [2, 3, 6, 9, 12, 14]


@pytest.fixture(scope="module")
def image(lot):
    return parking.render_topview(lot, occupied=OCCUPIED)


def test_render_shape_dtype_and_colours(image):
    assert image.shape == (512, 512, 3) and image.dtype == np.uint8
    colours = {tuple(c) for c in image.reshape(-1, 3)}
    assert colours == {tuple(v) for v in COLOURS_RGB.values()}


def test_resolution_is_a_parameter(lot):
    big = parking.render_topview(lot, occupied=OCCUPIED, resolution_px=1024)
    assert big.shape == (1024, 1024, 3)
    grid = parking.threshold(big)
    assert grid.m_per_px == pytest.approx(S / 2)
    assert_recovers(grid.occupancy.astype(bool), list(lot.walls) + list(lot.lines)
                    + [lot.car_polygon(k) for k in OCCUPIED], n=1024)


def test_threshold_recovers_each_class(lot, image):
    grid = parking.threshold(image)
    assert set(grid.layers) == {"wall", "line", "car"}
    assert_recovers(grid.layers["wall"].astype(bool), lot.walls)
    cars = [lot.car_polygon(k) for k in OCCUPIED]
    assert_recovers(grid.layers["car"].astype(bool), cars)
    # lines are partly painted over by walls and cars: compare where neither is
    lines = grid.layers["line"].astype(bool)
    covered = grow(rasterise(list(lot.walls) + cars))
    reference = rasterise(lot.lines)
    assert np.all(lines[shrink(reference) & ~covered])
    assert not np.any(lines[~grow(reference)])
    union = grid.layers["wall"] | grid.layers["line"] | grid.layers["car"]
    assert np.array_equal(grid.occupancy, union)


def test_floor_is_free(lot, image):
    grid = parking.threshold(image)
    everything = rasterise(list(lot.walls) + list(lot.lines) + [lot.car_polygon(k) for k in OCCUPIED])
    assert not np.any(grid.occupancy[~grow(everything)])
    assert set(np.unique(grid.occupancy)) == {0, 1}


def test_free_slots_show_no_car(lot):
    grid = parking.threshold(parking.render_topview(lot, occupied=()))
    assert grid.layers["car"].sum() == 0


def test_threshold_reads_a_png(tmp_path, image):
    path = parking.write_image(tmp_path / "top.png", image)
    from_file = parking.threshold(path)
    assert np.array_equal(from_file.occupancy, parking.threshold(image).occupancy)
    assert np.array_equal(parking.read_image(str(path)), image)


def test_threshold_ranges_are_parameters(image):
    only_walls = parking.threshold(image, hsv_ranges={"wall": DEFAULT_HSV_RANGES["wall"]})
    assert set(only_walls.layers) == {"wall"}
    assert only_walls.occupancy.sum() < parking.threshold(image).occupancy.sum()


def test_unknown_occupied_slot(lot):
    with pytest.raises(ValueError, match=r"slot\(s\) \[15\]"):
        parking.render_topview(lot, occupied=[3, 15])


def test_bad_resolution(lot):
    with pytest.raises(ValueError, match="resolution_px"):
        parking.render_topview(lot, resolution_px=2)


def test_missing_image_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="image file not found"):
        parking.threshold(tmp_path / "absent.png")


def test_unreadable_image_file(tmp_path):
    bad = tmp_path / "bad.png"
    bad.write_text("not an image")
    with pytest.raises(ValueError, match="cannot read .*bad.png as an image"):
        parking.threshold(bad)


@pytest.mark.parametrize("array, message", [
    (np.zeros((10, 10), np.uint8), r"shape \(H, W, 3\)"),
    (np.zeros((10, 10, 4), np.uint8), r"shape \(H, W, 3\)"),
    (np.zeros((10, 10, 3), np.float64), "dtype uint8"),
])
def test_wrong_arrays(array, message):
    with pytest.raises(ValueError, match=message):
        parking.threshold(array)


def test_wrong_type():
    with pytest.raises(TypeError, match="numpy array or a path"):
        parking.threshold([[1, 2, 3]])


@pytest.mark.parametrize("ranges, message", [
    ({}, "at least one"),
    ({"wall": [((0, 0, 0), (200, 255, 255))]}, "179"),
    ({"wall": [((10, 0), (20, 255, 255))]}, "three values"),
    ({"wall": "blue"}, "list of"),
])
def test_bad_ranges(image, ranges, message):
    with pytest.raises(ValueError, match=message):
        parking.threshold(image, hsv_ranges=ranges)
