"""TPCAP cases: data integrity, reader errors, and every case solved through the CLI's JSON.

The footprint's clearance is checked with shapely, independently of the planner's
own collision code.
"""

import hashlib
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from parking.vehicle import footprint_world as footprint_corners
from parking.paths import ROOT
from parking.__main__ import main as cli
from parking.carlike.tpcap import CASES_DIR, TPCAP_VEHICLE, read_case


def main(argv):
    """``python -m parking tpcap ARGV``, in process."""
    return cli(["tpcap", *argv])

CASES = sorted((p.name for p in CASES_DIR.glob("Case*.csv")), key=lambda n: int(n[4:-4]))
R_MIN = 2.8 / math.tan(0.75)
#: Cases the planner does not solve (none at present).
KNOWN_UNSOLVED = set()


def test_checksums_match():
    listed = {}
    for line in (CASES_DIR / "SHA256SUMS").read_text().splitlines():
        digest, name = line.split(maxsplit=1)
        listed[name.strip()] = digest
    on_disk = {p.name for p in CASES_DIR.iterdir()} - {"SHA256SUMS", "README.md", "LICENSE"}
    assert set(listed) == on_disk and len(CASES) == 14
    for name, digest in listed.items():
        assert hashlib.sha256((CASES_DIR / name).read_bytes()).hexdigest() == digest, name


def test_reader_reads_case1():
    case = read_case(CASES_DIR / "Case1.csv")
    assert case.name == "Case1"
    assert case.start == pytest.approx((-16.0199004975124, -13.5074626865672, 0.200398553825878))
    assert case.goal == pytest.approx((-11.3930348258706, -14.7512437810945, 0.379494743668899))
    assert [len(p) for p in case.obstacles] == [4, 4, 4]
    assert case.obstacles[0][0] == pytest.approx((-27.4772772205217, -20.1206970670547))
    xmin, ymin, xmax, ymax = case.bounds_m
    assert xmin == pytest.approx(-16.0199004975124 - 8) and xmax == pytest.approx(-11.3930348258706 + 8)
    assert ymin == pytest.approx(-14.7512437810945 - 8) and ymax == pytest.approx(-13.5074626865672 + 8)


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "need start"),
        ("1,2,3,4,5,6", "need start"),
        ("1,2,3,4,5,6,abc", "field 7"),
        ("1,2,3,4,5,6,nan", "not finite"),
        ("1,2,3,4,5,6,1.5", "whole number"),
        ("1,2,3,4,5,6,-1", "whole number"),
        ("1,2,3,4,5,6,2,4", "2 obstacles announced"),
        ("1,2,3,4,5,6,1,2,0,0,1,1", "vertex count"),
        ("1,2,3,4,5,6,1,3,0,0,1,1,2", "call for 14 numbers"),
        ("1,2,3,4,5,6,1,3,0,0,1,1,2,2,9", "call for 14 numbers"),
        ("1,2,3,4,5,6,0,inf", "not finite"),
    ],
)
def test_reader_errors(tmp_path, text, match):
    path = tmp_path / "Bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match) as info:
        read_case(path)
    assert "Bad.csv" in str(info.value)


def test_reader_missing_and_binary(tmp_path):
    # A missing file is a FileNotFoundError, as for a lot file and a Moving AI map.
    with pytest.raises(FileNotFoundError, match="TPCAP case file not found: .*nope.csv"):
        read_case(tmp_path / "nope.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ValueError, match="ASCII"):
        read_case(tmp_path / "bin.csv")


def test_cli_bad_input_exits_2(tmp_path, capsys):
    bad = tmp_path / "Bad.csv"
    bad.write_text("1,2,3")
    assert main([str(bad), "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "Bad.csv" in err[0]
    assert main([str(tmp_path / "missing.csv")]) == 2


def check_solution(name, out):
    case = read_case(CASES_DIR / name)
    assert out["found"], out["failure"]
    poses = np.array(out["poses"])
    assert poses.ndim == 2 and poses.shape[1] == 4
    # Start and goal reached (the last piece is an analytic Reeds-Shepp shot that ends exactly).
    assert np.abs(poses[0, :3] - case.start).max() <= 1e-6
    assert math.hypot(*(poses[-1, :2] - case.goal[:2])) <= 1e-6
    assert abs(math.remainder(poses[-1, 2] - case.goal[2], 2 * math.pi)) <= 1e-6
    # Pose spacing and curvature (chord = 2 r sin(turn / 2) on an arc of radius r).
    local = poses[:, :2] - poses[0, :2]  # cases 13 and 14 sit 5e9 m from the origin
    chord = np.hypot(*np.diff(local, axis=0).T)
    assert chord.max() <= 0.1 + 1e-6
    turn = np.abs(np.diff(poses[:, 2]))
    arcs = turn > 1e-6
    assert np.all(chord[arcs] >= 2 * R_MIN * np.sin(turn[arcs] / 2) * (1 - 1e-6) - 1e-6)
    assert set(np.unique(poses[:, 3])) <= {-1.0, 1.0}
    mean = poses[:-1, 2] + np.diff(poses[:, 2]) / 2
    along = np.cos(mean) * np.diff(local[:, 0]) + np.sin(mean) * np.diff(local[:, 1])
    moved = chord > 1e-6
    assert np.all(np.sign(along[moved]) == poses[:-1, 3][moved])  # direction = that of the motion to the next pose
    changes = int(np.count_nonzero(poses[1:-1, 3] != poses[:-2, 3]))
    assert out["gear_switches"] == changes
    # Length: sum of the arc lengths between poses.
    arc_len = np.where(arcs, turn * R_MIN, chord)
    assert out["path_length_m"] >= chord.sum() - 1e-6
    # Exact clearance with shapely, in the start's frame (precision for cases 13, 14).
    ox, oy = case.start[0], case.start[1]
    obstacles = [Polygon(p - (ox, oy)) for p in case.obstacles]
    xmin, ymin, xmax, ymax = case.bounds_m
    area = box(xmin - ox, ymin - oy, xmax - ox, ymax - oy)
    clearance = math.inf
    for pose in np.column_stack([local, poses[:, 2]]):
        fp = Polygon(footprint_corners(pose, TPCAP_VEHICLE))
        assert area.contains(fp)
        for ob in obstacles:
            assert not fp.intersects(ob)
            clearance = min(clearance, fp.distance(ob))
        clearance = min(clearance, area.exterior.distance(fp))
    assert clearance > 0
    assert out["min_clearance_m"] == pytest.approx(clearance, abs=1e-6)
    assert arc_len.sum() <= out["path_length_m"] * (1 + 1e-6)
    return out


def run_in_process(name, capsys):
    status = main([str(CASES_DIR / name), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert status == (0 if out["found"] else 1)
    return out


def test_one_case_through_the_command_line():
    proc = subprocess.run([sys.executable, "-m", "parking", "tpcap", str(CASES_DIR / "Case1.csv"), "--json"],
                          capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    check_solution("Case1.csv", json.loads(lines[0]))


def test_cli_bad_input_through_the_command_line(tmp_path):
    bad = tmp_path / "Bad.csv"
    bad.write_text("1,2,3,4,5,6,1,3,0,0")
    proc = subprocess.run([sys.executable, "-m", "parking", "tpcap", str(bad), "--json"],
                          capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 2
    message = proc.stderr.strip()
    assert len(message.splitlines()) == 1 and message.startswith("error: ")
    # With --json the failure is also the one shape every command prints.
    assert json.loads(proc.stdout) == {"ok": False, "error": message.removeprefix("error: ")}


@pytest.mark.parametrize("name", CASES)
def test_case_is_solved(name, capsys):
    if name in KNOWN_UNSOLVED:
        pytest.xfail(f"{name} is not solved yet")
    out = run_in_process(name, capsys)
    check_solution(name, out)
    # The planning time is a benchmark's business (notebook 10 and the car-like chapter), not a test's:
    # here it only has to be reported.
    assert out["pgt_ms"] > 0
