"""python -m parking: the lot command and its errors."""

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
    assert out.startswith("slot 8 (parallel): ")
    points = np.loadtxt(out_csv, delimiter=",", skiprows=1)
    lot = parking.load_lot()
    assert np.allclose(points[-1], (lot.slot(8).approach.x_m, lot.slot(8).approach.y_m), atol=0.01)
    length_m = float(out.split(": ")[1].split(" m")[0])
    grid = parking.threshold(parking.render_topview(lot)).inflate(0.297)
    expected = grid.plan(lot.start_pose.as_tuple(), lot.slot(8).approach.as_tuple()).length_m
    assert length_m == pytest.approx(expected, abs=5e-4)


def test_plan_command_errors():
    r = subprocess.run([sys.executable, "-m", "parking", "plan", "--slot", "15"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("error: --slot 15") and "Traceback" not in r.stderr
