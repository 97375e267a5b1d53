"""Any lot, not only the paper's (issue 11): the lot's own camera everywhere, the CLI on other lots."""

import json
import subprocess
import sys

import numpy as np
import pytest

import parking
import parking.lot.generate as lotgen
from parking.__main__ import main
from parking.paths import SCENES

PAPER_TOML = (SCENES / "paper_lot.toml").read_text()


@pytest.fixture(scope="module")
def lot7(tmp_path_factory):
    """The issue's lot: 7 m across, 18 slots, a 664 px camera (size, offset and resolution all not the paper's)."""
    raw = lotgen.generate_lot_dict(0, size_m=7.0, slots=18, islands=1, resolution_px=664, m_per_px=None)
    path = lotgen.write_lot(raw, tmp_path_factory.mktemp("lot7") / "lot7.toml")
    return path, parking.load_lot(path)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "parking", *args], capture_output=True, text=True, timeout=180)


def test_the_lot_camera_differs_from_the_papers(lot7):
    _, lot = lot7
    paper = parking.load_lot().camera
    cam = lot.camera
    assert cam.resolution_px == 664 != paper.resolution_px
    assert cam.m_per_px != paper.m_per_px and cam.offset_m != paper.offset_m
    # Parts of the lot lie beyond the paper camera's 5.5 m view: with the paper's Eq. 8 the start is off the image.
    with pytest.raises(ValueError, match="outside"):
        parking.GridMap(np.zeros((512, 512))).cell(lot.start_pose.as_tuple()[:2])


def test_the_planned_path_is_the_same_plan_done_in_metres(lot7):
    _, lot = lot7
    cam = lot.camera
    grid = parking.cspace(lot)
    slot = lot.slot(18)
    goal = parking.route_goal(slot, "forward")
    route = parking.plan_route(grid, lot.start_pose.as_tuple(), goal.as_tuple(), smooth=False)
    assert route.found
    # By hand, with Eq. 8-9 written out for this camera: row = (offset - y) / m, col = (x + offset) / m.
    m, off = cam.m_per_px, cam.offset_m
    image = parking.render_topview(lot)
    assert image.shape == (664, 664, 3)
    occupancy = parking.threshold(image, m_per_px=m, offset_m=off).inflate(0.267 + 0.03).occupancy
    assert np.array_equal(occupancy, grid.occupancy)

    def cell(x, y):
        return int(round((off - y) / m)), int(round((x + off) / m))

    expected = parking.plan(occupancy, cell(*lot.start_pose.as_tuple()[:2]), cell(goal.x_m, goal.y_m))
    assert np.array_equal(expected.path, route.cells.path)
    rows, cols = expected.path[:, 0], expected.path[:, 1]
    in_metres = np.column_stack([m * cols - off, off - m * rows])
    assert np.allclose(route.path_m, in_metres, atol=1e-12)
    # The path starts and ends within half a pixel (on each axis) of the start and the goal in metres.
    assert np.all(np.abs(route.path_m[0] - lot.start_pose.as_tuple()[:2]) <= m / 2 + 1e-12)
    assert np.all(np.abs(route.path_m[-1] - (goal.x_m, goal.y_m)) <= m / 2 + 1e-12)
    # Every cell of the path is free floor of the lot, by the lot's geometry in metres: no wall within the
    # inflation radius of any of its points (a 6 px shift of the map would put some of them on the island).
    walls = np.vstack([np.asarray(w) for w in lot.walls])
    assert walls.size and _min_distance_to_walls(lot, in_metres) >= 0.267 + 0.03 - m


def _min_distance_to_walls(lot, points):
    best = np.inf
    for w in lot.walls:
        (x0, y0), (x1, y1) = w.min(axis=0), w.max(axis=0)
        dx = np.maximum(np.maximum(x0 - points[:, 0], 0), points[:, 0] - x1)
        dy = np.maximum(np.maximum(y0 - points[:, 1], 0), points[:, 1] - y1)
        best = min(best, float(np.hypot(dx, dy).min()))
    return best


def test_walls_map_to_their_metres_whatever_the_offset(tmp_path):
    # The silent case: the paper's lot with a 2.80 m camera offset. The grid must put the walls where
    # they are, not 6 px (5.6 cm) away as a grid built on Eq. 8's 2.74 m would.
    path = tmp_path / "shifted.toml"
    path.write_text(PAPER_TOML.replace("offset_m = 2.74", "offset_m = 2.80"), encoding="utf-8")
    lot = parking.load_lot(path)
    grid = parking.cspace(lot, config=parking.MissionConfig(planner=parking.PlannerConfig(clearance_m=0.0)))
    island = lot.walls[-1]
    raw = parking.threshold(parking.render_topview(lot), camera=lot.camera)
    rows, cols = np.nonzero(raw.layers["wall"])
    xy = raw.to_world(np.column_stack([rows, cols]))
    on_island = (np.abs(xy[:, 1]) < 0.2) & (np.abs(xy[:, 0]) < 2.5)
    assert xy[on_island, 1].min() == pytest.approx(island[:, 1].min(), abs=lot.camera.m_per_px)
    assert xy[on_island, 1].max() == pytest.approx(island[:, 1].max(), abs=lot.camera.m_per_px)
    assert grid.offset_m == 2.80
    run = parking.park(lot, 8, "parallel")
    assert run.success and run.metrics.contacts == 0


def test_every_slot_parks_through_the_api(lot7):
    _, lot = lot7
    runs = [parking.park(lot, s.number, way) for s in lot.slots for way in s.ways_of_parking]
    assert len(runs) == 33
    failed = [(r.slot, r.way, r.failure) for r in runs if not r.success or r.metrics.contacts]
    assert failed == []
    # Eq. 10's step is this lot's pixel, not the paper's.
    run = runs[0]
    step = lot.camera.m_per_px
    f_d_driven_m, _ = parking.mission.metrics.eq10_eq11(run.trajectory.t_s.to_numpy(), run.trajectory[["x_m", "y_m"]].to_numpy(), step)
    assert run.metrics.f_d_driven_m == pytest.approx(f_d_driven_m)


def test_every_slot_parks_through_the_cli(lot7, capsys):
    path, lot = lot7
    for s in lot.slots:
        for way in s.ways_of_parking:
            assert main(["park", "--lot", str(path), "--slot", str(s.number), "--way", way, "--json"]) == 0
            out = json.loads(capsys.readouterr().out)
            assert out["success"] is True and out["contacts"] == 0, (s.number, way, out["failure"])
    assert main(["scenario", "--lot", str(path), "--free", "7,12", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["slot"] == 7


def test_plan_and_park_commands_on_the_lot(lot7):
    path, _ = lot7
    r = _cli("plan", "--lot", str(path), "--slot", "18", "--smooth")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("slot 18 (perpendicular, forward): ")
    r = _cli("park", "--lot", str(path), "--slot", "2", "--way", "parallel", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["success"] is True


def test_plan_refuses_an_occupied_slot():
    r = _cli("plan", "--slot", "8", "--occupied", "8")
    assert r.returncode == 2 and r.stderr.startswith("error: --slot 8 is taken")
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


@pytest.mark.parametrize("old, new, element", [
    ("rect_m = [-2.62, -0.05, 1.35, 0.05]", "rect_m = [-2.62, -0.05, 2.90, 0.05]", "[[walls]] #1"),
    ("number = 4\nkind = \"perpendicular\"\nrect_m = [0.60, 1.87, 1.25, 2.62]",
     "number = 4\nkind = \"perpendicular\"\nrect_m = [0.60, 1.87, 1.25, 2.80]", "slot 4"),
    ("length_m = 0.455", "length_m = 0.80", "slot 1"),
    ("start_pose = [-2.45, 1.235, 0.0]", "start_pose = [-2.0, 0.0, 0.0]", "start_pose"),
])
def test_a_bad_lot_exits_2_with_one_line_and_writes_nothing(tmp_path, old, new, element):
    assert old in PAPER_TOML
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER_TOML.replace(old, new, 1), encoding="utf-8")
    image, grid = tmp_path / "top.png", tmp_path / "grid.png"
    for args in (("lot", "--lot", str(bad), "--out", str(image), "--grid", str(grid)),
                 ("plan", "--lot", str(bad), "--slot", "2", "--csv", str(tmp_path / "p.csv")),
                 ("park", "--lot", str(bad), "--slot", "2", "--way", "forward")):
        r = _cli(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert r.stderr.startswith("error: ") and element in r.stderr, r.stderr
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr and r.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]
