"""The lot generator (issue 11, part 4): valid lots of the paper's kind, deterministic per seed."""

import json
import subprocess
import sys
import tomllib

import jsonschema
import numpy as np
import pytest

import parking
import parking.lot.generate as lotgen
from parking.lot.schema import LOT_SCHEMA

SEEDS = range(60)
SCHEMA = json.loads(LOT_SCHEMA.read_text(encoding="utf-8"))
# The paper's lot as a member of the family (data/scenes/paper_lot.toml's comments give these sizes).
PAPER_PARAMS = dict(size_m=5.4, islands=1, north_row="perpendicular", south_row="perpendicular",
                    island_faces=(("parallel", "parallel"),), slots=14, entrance="west", numbering="rows",
                    aisle_m=1.27, gap_m=1.27, end_margin_m=1.27, perpendicular_width_m=0.65,
                    perpendicular_depth_m=0.75, parallel_length_m=0.9, parallel_depth_m=0.55, curb_m=0.1,
                    wall_m=0.08, line_m=0.03)


@pytest.fixture(scope="module")
def lots():
    return {seed: lotgen.generate_lot(seed) for seed in SEEDS}


def test_generation_is_deterministic_per_seed():
    assert lotgen.generate_lot_dict(5) == lotgen.generate_lot_dict(5)
    assert lotgen.generate_lot_dict(5) != lotgen.generate_lot_dict(6)
    # Fixing one parameter leaves the seed's other draws alone.
    free, fixed = lotgen.draw_params(11), lotgen.draw_params(11, entrance="north")
    assert fixed.entrance == "north" and fixed.aisle_m == free.aisle_m and fixed.islands == free.islands


def test_every_generated_lot_is_of_the_family_and_renders(lots):
    sizes, counts, islands, entrances, kinds = [], [], set(), set(), set()
    for seed, lot in lots.items():
        d = lotgen.describe(lot)
        assert 4.0 - 1e-9 <= d["size_m"] <= 12.0 + 1e-9, (seed, d)
        assert 6 <= d["slots"] <= 40, (seed, d)
        assert [s.number for s in lot.slots] == list(range(1, len(lot.slots) + 1))
        image = parking.render_topview(lot)
        assert image.shape == (lot.camera.resolution_px,) * 2 + (3,)
        # The camera sees the whole lot at Eq. 8's scale, centred: floor all round the walls.
        assert lot.camera.m_per_px == 0.01075269
        walls = np.vstack(lot.walls)
        x0, y0, x1, y1 = lot.camera.view_m
        assert x0 < walls[:, 0].min() and walls[:, 0].max() < x1 and y0 < walls[:, 1].min() and walls[:, 1].max() < y1
        sizes.append(d["size_m"])
        counts.append(d["slots"])
        islands.add(d["islands"])
        entrances.add(_entrance_wall(lot))
        kinds |= {s.kind for s in lot.slots}
    assert min(sizes) < 5 and max(sizes) > 10.5
    assert min(counts) <= 8 and max(counts) >= 35
    assert islands == {0, 1, 2, 3} and entrances == {"east", "north", "west", "south"}
    assert kinds == {"perpendicular", "parallel"}


def _entrance_wall(lot):
    (gx, gy) = lot.entrance_polygon_m.mean(axis=0)
    return "east" if gx > 1 and abs(gx) > abs(gy) else "west" if gx < -1 and abs(gx) > abs(gy) else (
        "north" if gy > 0 else "south")


def test_every_generated_lot_validates_against_the_published_schema():
    validator = jsonschema.Draft202012Validator(SCHEMA)
    for seed in range(100):  # the lots of the generalisation study
        validator.validate(lotgen.generate_lot_dict(seed))


def test_the_paper_lot_is_a_member_of_the_family():
    paper = parking.load_lot()
    lot = lotgen.generate_lot(0, **PAPER_PARAMS)
    assert [(s.number, s.kind, s.opening, s.travel) for s in lot.slots] == [
        (s.number, s.kind, s.opening, s.travel) for s in paper.slots]
    # Slots 1-10, the island, the entrance and the start pose are the paper's to the micrometre; the south
    # row starts at the island's gap end rather than mirroring the north row (0.10 m further east).
    for n in range(1, 11):
        assert np.allclose(lot.slot(n).polygon_m, paper.slot(n).polygon_m, atol=1e-6), n
    assert np.allclose(lot.walls[-1], paper.walls[-1], atol=1e-6)
    assert lot.start_pose.as_tuple() == pytest.approx(paper.start_pose.as_tuple())
    assert lot.slot(11).polygon_m[:, 0].min() == pytest.approx(0.70)


def test_slots_are_numbered_by_distance_from_the_entrance():
    # Independent of the generator's bookkeeping: A* on the inflated grid, from the start to each slot's approach.
    for seed in (1, 4, 7):
        lot = lotgen.generate_lot(seed)
        grid = parking.cspace(lot)
        start = grid.cell(lot.start_pose.as_tuple()[:2])
        lengths = []
        for s in lot.slots:
            plan = parking.plan(grid.occupancy, start, grid.cell((s.approach.x_m, s.approach.y_m)))
            assert plan.found, (seed, s.number)
            lengths.append(parking.path_length(plan.path) * grid.m_per_px)
        # Non-decreasing up to a slot's width (two rows across one aisle are interleaved by position).
        assert np.all(np.diff(lengths) > -0.75), (seed, np.round(lengths, 2))
        assert lengths[-1] > lengths[0] + 1.0


def test_a_stated_resolution_scales_the_pixel():
    lot = lotgen.generate_lot(0, size_m=7.0, slots=18, islands=1, resolution_px=664, m_per_px=None)
    assert lot.camera.resolution_px == 664 and len(lot.slots) == 18
    assert lot.camera.m_per_px == pytest.approx(7.0 / (664 - 2 * lotgen.CAMERA_MARGIN_PX), abs=1e-6)


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="unknown lot parameter"):
        lotgen.generate_lot(0, colour="red")
    with pytest.raises(ValueError, match="seed"):
        lotgen.generate_lot(-1)
    with pytest.raises(ValueError, match="islands"):
        lotgen.generate_lot(0, islands=5)
    with pytest.raises(ValueError, match="no lot of the family fits"):
        lotgen.generate_lot(0, size_m=2.0)


def test_the_written_file_loads_as_the_same_lot(tmp_path):
    raw = lotgen.generate_lot_dict(9)
    path = lotgen.write_lot(raw, tmp_path / "lot9.toml")
    text = path.read_text(encoding="utf-8")
    assert text.startswith("#:schema ") and tomllib.loads(text) == raw
    a, b = parking.load_lot(path), lotgen.generate_lot(9)
    assert [s.number for s in a.slots] == [s.number for s in b.slots]
    assert all(np.array_equal(s.polygon_m, t.polygon_m) for s, t in zip(a.slots, b.slots))


def test_generate_lot_command(tmp_path):
    out = tmp_path / "lot.toml"
    r = subprocess.run([sys.executable, "-m", "parking", "generate-lot", "--seed", "3", "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "slots" in r.stdout and out.is_file()
    assert tomllib.loads(out.read_text()) == lotgen.generate_lot_dict(3)
    bad = tmp_path / "bad.toml"
    r = subprocess.run([sys.executable, "-m", "parking", "generate-lot", "--seed", "3", "--size", "2",
                        "--out", str(bad)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.startswith("error: ") and r.stderr.count("\n") == 1
    assert not bad.exists()
