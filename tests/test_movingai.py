"""Moving AI benchmark: data integrity, readers, and A* against published optima."""

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from parking.grid.astar import plan
from parking.grid.movingai import BenchmarkQuery, read_map, read_scenarios

DATA = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "movingai"
MAPS = sorted(p.name for p in DATA.glob("*.map"))
ROWS_PER_MAP = 20


def test_checksums_match():
    listed = {}
    for line in (DATA / "SHA256SUMS").read_text().splitlines():
        digest, name = line.split(maxsplit=1)
        listed[name.strip()] = digest
    on_disk = {p.name for p in DATA.iterdir()} - {"SHA256SUMS", "README.md"}
    assert set(listed) == on_disk
    assert len(MAPS) == 6
    for name, digest in listed.items():
        assert hashlib.sha256((DATA / name).read_bytes()).hexdigest() == digest, name


@pytest.fixture(scope="module", params=MAPS)
def benchmark(request):
    name = request.param
    return name, read_map(DATA / name), read_scenarios(DATA / f"{name}.scen")


def sample(scenarios, k=ROWS_PER_MAP):
    """About k rows at a fixed stride, plus the first row of the longest bucket."""
    stride = max(1, len(scenarios) // k)
    rows = scenarios[::stride][:k]
    top = max(s.bucket for s in scenarios)
    rows.append(next(s for s in scenarios if s.bucket == top))
    return rows


def test_map_and_scenarios_agree(benchmark):
    name, grid, scenarios = benchmark
    assert grid.dtype == np.uint8 and set(np.unique(grid)) <= {0, 1}
    assert len(scenarios) > 1000
    for s in scenarios:
        assert Path(s.map).name == name
        assert (s.width, s.height) == (grid.shape[1], grid.shape[0])
        assert grid[s.start] == 0 and grid[s.goal] == 0, "x is the column, y the row"


def test_optimal_lengths(benchmark):
    name, grid, scenarios = benchmark
    for s in sample(scenarios):
        p = plan(grid, s.start, s.goal, heuristic="diagonal", connectivity=8)
        assert p.found, (name, s)
        tol = 1e-4 * s.optimal_length + 0.01
        assert abs(p.cost - s.optimal_length) <= tol, (name, s, p.cost)
        assert tuple(p.path[0]) == s.start and tuple(p.path[-1]) == s.goal


def test_euclidean_and_dijkstra_agree_on_a_few(benchmark):
    name, grid, scenarios = benchmark
    for s in sample(scenarios, k=2):
        ref = plan(grid, s.start, s.goal, heuristic="diagonal", connectivity=8)
        for h in ("euclidean", "zero"):
            p = plan(grid, s.start, s.goal, heuristic=h, connectivity=8)
            assert p.cost == pytest.approx(ref.cost, abs=1e-9)
            assert p.expanded >= ref.expanded  # weaker heuristic, more work


# --------------------------------------------------------------------------- readers


def test_scenario_fields_version_1():
    s = read_scenarios(DATA / "8room_000.map.scen")[1]
    assert s == BenchmarkQuery(1, "maps/rooms/8room_000.map", 512, 512, 500, 366, 497, 371, 6.24264)
    assert s.start == (366, 500) and s.goal == (371, 497)


def test_scenario_fields_version_1_0():
    s = read_scenarios(DATA / "AR0011SR.map.scen")[0]
    assert s == BenchmarkQuery(61, "maps/bgmaps/AR0011SR.map", 512, 512, 210, 395, 87, 201, 244.95)


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


MAP_OK = "type octile\nheight 2\nwidth 3\nmap\n.@T\nGSW\n"


def test_read_small_map_all_characters(tmp_path):
    grid = read_map(write(tmp_path, "a.map", MAP_OK))
    assert grid.tolist() == [[0, 1, 1], [0, 0, 1]]
    crlf = read_map(write(tmp_path, "b.map", MAP_OK.replace("\n", "\r\n")))
    assert np.array_equal(crlf, grid)
    no_final_newline = read_map(write(tmp_path, "c.map", MAP_OK.rstrip("\n")))
    assert np.array_equal(no_final_newline, grid)


@pytest.mark.parametrize(
    "text, where",
    [
        ("height 2\nwidth 3\nmap\n...\n...\n", ":1: expected 'type"),
        ("type octile\nheight x\nwidth 3\nmap\n...\n...\n", ":2: height is not an integer"),
        ("type octile\nheight 2\nwide 3\nmap\n...\n...\n", ":3: expected 'width <int>'"),
        ("type octile\nheight 2\nwidth 3\nmaps\n...\n...\n", ":4: expected 'map'"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", ":6: expected 3 characters, got 2"),
        (
            "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n",
            ":6: unknown map character 'x' in column 1",
        ),
        ("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", "expected 3 map rows, found 2"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n...\n...\n", ":7: unexpected text"),
    ],
)
def test_malformed_map(tmp_path, text, where):
    path = write(tmp_path, "bad.map", text)
    with pytest.raises(ValueError) as info:
        read_map(path)
    assert str(path) in str(info.value) and where in str(info.value)


def test_read_scenarios_space_separated_and_blank_lines(tmp_path):
    text = "version 1.0\n3 maps/x.map 4 5 0 1 3 4 4.83\n\n0 maps/x.map 4 5 1 1 1 1 0\n"
    rows = read_scenarios(write(tmp_path, "x.scen", text))
    assert [r.bucket for r in rows] == [3, 0]
    assert rows[0].start == (1, 0) and rows[0].goal == (4, 3) and rows[0].optimal_length == 4.83


@pytest.mark.parametrize(
    "text, where",
    [
        ("version 2\n", ":1: expected 'version 1' or 'version 1.0'"),
        ("", ":1: expected 'version 1'"),
        ("version 1\n0\tm.map\t4\t4\t0\t0\t1\t1\n", ":2: expected 9 fields, got 8"),
        ("version 1\n0\tm.map\t4\t4\t0\t0\t1\tz\t1.4\n", ":2: malformed field"),
        ("version 1\n0\tm.map\t4\t4\t0\t0\t1\t1\tnan\n", ":2: optimal length must be finite"),
        (
            "version 1.0\n0 m.map 4 4 0 0 1 1 1.4\n0 m.map 4 4 4 0 1 1 1.4\n",
            ":3: start_x=4 is outside",
        ),
    ],
)
def test_malformed_scenarios(tmp_path, text, where):
    path = write(tmp_path, "bad.scen", text)
    with pytest.raises(ValueError) as info:
        read_scenarios(path)
    assert str(path) in str(info.value) and where in str(info.value)


def test_missing_files(tmp_path):
    for reader in (read_map, read_scenarios):
        with pytest.raises(FileNotFoundError, match="nope"):
            reader(tmp_path / "nope")


def test_optimal_length_is_octile_on_empty_rows():
    # Sanity check of the x/y convention on a known short scenario.
    grid = read_map(DATA / "random512-10-0.map")
    s = read_scenarios(DATA / "random512-10-0.map.scen")[2]  # 105 318 100 317 -> length 6
    assert (s.start_x, s.start_y, s.goal_x, s.goal_y, s.optimal_length) == (105, 318, 100, 317, 6)
    p = plan(grid, s.start, s.goal)
    assert math.isclose(p.cost, 6.0)
