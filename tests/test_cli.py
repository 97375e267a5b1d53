"""python -m parking: the lot command and its errors."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import parking
from parking.__main__ import main


def test_lot_command_writes_images(tmp_path, capsys):
    assert main(["lot", "--occupied", "2", "3", "--out", str(tmp_path / "t.png"), "--grid", str(tmp_path / "g.png")]) == 0
    out = capsys.readouterr().out
    assert "14 slots" in out and "slot 14" in out
    image = parking.read_image(tmp_path / "t.png")
    assert image.shape == (512, 512, 3)
    assert np.array_equal(image, parking.render_topview(parking.load_lot(), occupied=[2, 3]))


def test_errors_are_one_line_not_tracebacks(tmp_path):
    r = subprocess.run([sys.executable, "-m", "parking", "lot", "--occupied", "22"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.startswith("error: ") and "Traceback" not in r.stderr
    assert "[22]" in r.stderr
    r = subprocess.run([sys.executable, "-m", "parking", "lot", "--lot", str(tmp_path / "x.toml")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "lot file not found" in r.stderr


def test_plan_command(tmp_path, capsys):
    out_csv = tmp_path / "path.csv"
    assert main(["plan", "--slot", "8", "--algorithm", "jps", "--smooth", "--csv", str(out_csv)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("slot 8 (parallel, parallel): ")
    points = np.loadtxt(out_csv, delimiter=",", skiprows=1)
    lot = parking.load_lot()
    # The path ends where the parallel manoeuvre begins, the goal the mission plans to.
    entry = parking.plan_manoeuvre(lot.slot(8), "parallel").entry
    assert np.allclose(points[-1], (entry.x_m, entry.y_m), atol=0.01)
    length_m = float(out.split(": ")[1].split(" m")[0])
    # The same plan by hand: the paper's image thresholded and grown by the swing radius plus 3 cm.
    grid = parking.threshold(parking.render_topview(lot)).inflate(0.297)
    expected = parking.plan(grid.occupancy, grid.cell(lot.start_pose.as_tuple()[:2]), grid.cell((entry.x_m, entry.y_m)))
    expected = parking.path_length(expected.path) * grid.m_per_px
    assert length_m == pytest.approx(expected, abs=5e-4)


def test_plan_command_errors():
    r = subprocess.run([sys.executable, "-m", "parking", "plan", "--slot", "15"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("error: --slot 15") and "Traceback" not in r.stderr


JSON_KEYS = {"slot", "way", "success", "contacts", "line_crossings", "td_cm", "tt_min", "pgt_ms", "f_d", "f_t",
             "energy_j", "final_position_error_m", "final_heading_error_deg"}


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "parking", *args], capture_output=True, text=True, timeout=120)


def test_park_command_json():
    r = _cli("park", "--slot", "2", "--way", "backward", "--occupied", "1,3,4", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert JSON_KEYS <= out.keys()
    assert out["slot"] == 2 and out["way"] == "backward" and out["success"] is True
    assert out["contacts"] == 0 and out["occupied"] == [1, 3, 4]
    # The driven distance is at least the straight line from the entrance to the slot's centre.
    lot = parking.load_lot()
    s, target = lot.start_pose, lot.slot(2).poses["backward"]
    assert out["td_cm"] >= 100 * math.hypot(target.x_m - s.x_m, target.y_m - s.y_m)
    assert out["final_position_error_m"] <= 0.05 and out["final_heading_error_deg"] <= 5


def test_park_command_table(capsys):
    assert main(["park", "--slot", "5", "--way", "parallel"]) == 0
    out = capsys.readouterr().out
    assert "5 (parallel)" in out and "success" in out and "yes" in out


@pytest.mark.parametrize("free, chosen", [("1,5,10", 1), ("11,12,13", 11)])
def test_scenario_command_chooses_the_paper_slot(free, chosen):
    r = _cli("scenario", "--free", free, "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["slot"] == chosen and out["success"] is True
    assert sorted(set(range(1, 15)) - set(out["occupied"])) == [int(n) for n in free.split(",")]


def test_scenario_command_full_lot():
    r = _cli("scenario", "--free")
    assert r.returncode == 3
    assert "full" in r.stderr and "Traceback" not in r.stderr and r.stdout == ""


@pytest.mark.parametrize("args, message", [
    (("park", "--slot", "15", "--way", "forward"), "slot 15"),
    (("park", "--slot", "1", "--way", "parallel"), "not parallel"),
    (("park", "--slot", "6", "--way", "forward"), "not forward"),
    (("park", "--slot", "3", "--way", "forward", "--occupied", "3"), "occupied"),
    (("park", "--slot", "3", "--way", "forward", "--turn-radius", "-1"), "--turn-radius"),
    (("scenario", "--free", "1,99"), "slot 99"),
])
def test_park_and_scenario_errors_are_one_line(args, message):
    r = _cli(*args)
    assert r.returncode == 2
    assert r.stderr.startswith("error: ") and message in r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_park_command_malformed_lot(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    r = _cli("park", "--slot", "2", "--way", "forward", "--lot", str(bad))
    assert r.returncode == 2 and "malformed TOML" in r.stderr and r.stderr.count("\n") == 1
