"""python -m parking: the lot command and its errors."""

import subprocess
import sys

import numpy as np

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
