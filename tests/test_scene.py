"""The lot file: the paper's 14 slots, geometry that holds together, clear errors."""

import math
import re
from pathlib import Path

import numpy as np
import pytest
from matplotlib.path import Path as MplPath

import parking
from parking.paths import SCENES
from parking.errors import LotError

PAPER_TOML = (SCENES / "paper_lot.toml").read_text()


def test_paper_lot_has_the_papers_fourteen_slots(lot):
    assert [s.number for s in lot.slots] == list(range(1, 15))
    kinds = {s.number: s.kind for s in lot.slots}
    assert {n for n, k in kinds.items() if k == "perpendicular"} == {1, 2, 3, 4, 11, 12, 13, 14}
    assert {n for n, k in kinds.items() if k == "parallel"} == {5, 6, 7, 8, 9, 10}
    for s in lot.slots:
        expected = {"forward", "backward"} if s.kind == "perpendicular" else {"parallel"}
        assert set(s.poses) == expected
        assert s.polygon_m.shape == (4, 2)


def test_lot_is_about_as_large_as_the_papers_camera_view(lot):
    view_m = 512 * 0.01075269
    x0, y0, x1, y1 = lot.interior_m
    all_walls = np.vstack(lot.walls)
    extent = all_walls.max(axis=0) - all_walls.min(axis=0)
    assert np.all(extent <= view_m) and np.all(extent >= 0.95 * view_m)
    assert x1 - x0 < extent[0] and y1 - y0 < extent[1]


def _sample_points(lot, step_m=0.01):
    x0, y0, x1, y1 = lot.interior_m
    xs = np.arange(x0 - 0.2, x1 + 0.2, step_m) + step_m / 3  # off the grid of slot edges
    ys = np.arange(y0 - 0.2, y1 + 0.2, step_m) + step_m / 3
    return np.array(np.meshgrid(xs, ys)).reshape(2, -1).T


def test_slots_lie_inside_the_walls_and_do_not_overlap(lot):
    # Independent of the loader's own checks: point membership by matplotlib.
    points = _sample_points(lot)
    x0, y0, x1, y1 = lot.interior_m
    inside_interior = (points[:, 0] > x0) & (points[:, 0] < x1) & (points[:, 1] > y0) & (points[:, 1] < y1)
    in_wall = np.zeros(len(points), bool)
    for w in lot.walls:
        in_wall |= MplPath(w).contains_points(points)
    count = np.zeros(len(points), int)
    for s in lot.slots:
        inside = MplPath(s.polygon_m).contains_points(points)
        assert inside.any()
        assert np.all(inside_interior[inside]), f"slot {s.number} reaches outside the walls"
        assert not np.any(in_wall[inside]), f"slot {s.number} runs into a wall"
        count += inside
    assert count.max() == 1, "two slots share floor"


def test_slot_sizes_fit_the_pioneer_with_room_to_spare(lot):
    robot = parking.Pioneer3DX()
    for s in lot.slots:
        size = s.polygon_m.max(axis=0) - s.polygon_m.min(axis=0)
        short, long_ = sorted(size)
        inner_short = short - lot.line_width_m  # half a line on each side
        if s.kind == "perpendicular":
            assert inner_short - robot.width_m >= 0.2 and long_ - robot.length_m >= 0.2
        else:
            assert long_ >= 1.9 * robot.length_m and inner_short - robot.width_m >= 0.1


def test_target_poses_and_approach_points(lot):
    for s in lot.slots:
        cx, cy = s.centre_m
        mouth_normal = {"east": (1, 0), "north": (0, 1), "west": (-1, 0), "south": (0, -1)}[s.opening]
        for way, pose in s.poses.items():
            assert (pose.x_m, pose.y_m) == pytest.approx((cx, cy))
            facing = (math.cos(pose.heading_rad), math.sin(pose.heading_rad))
            if way == "forward":  # nose towards the back of the slot
                assert np.dot(facing, mouth_normal) == pytest.approx(-1)
            elif way == "backward":  # nose towards the aisle
                assert np.dot(facing, mouth_normal) == pytest.approx(1)
            else:  # parallel: along the mouth
                assert np.dot(facing, mouth_normal) == pytest.approx(0, abs=1e-12)
        a = np.array([s.approach.x_m, s.approach.y_m])
        assert not MplPath(s.polygon_m).contains_point(a)
        assert np.dot(a - np.array([cx, cy]), mouth_normal) > 0  # in front of the mouth


def test_lines_are_painted_on_every_side_but_the_opening(lot):
    # Each slot paints three sides; a side two neighbours share is painted once.
    sides = set()
    for s in lot.slots:
        (x0, y0), (x1, y1) = np.round(s.polygon_m.min(axis=0), 6), np.round(s.polygon_m.max(axis=0), 6)
        edges = {"south": (x0, y0, x1, y0), "north": (x0, y1, x1, y1), "west": (x0, y0, x0, y1), "east": (x1, y0, x1, y1)}
        sides |= {e for side, e in edges.items() if side != s.opening}
    assert len(lot.lines) == len(sides) < 3 * len(lot.slots)
    assert len({tuple(np.round(p, 9).ravel()) for p in lot.lines}) == len(lot.lines)
    for s in lot.slots:
        cx, cy = s.centre_m
        mouth = np.array({"east": (1, 0), "north": (0, 1), "west": (-1, 0), "south": (0, -1)}[s.opening])
        half = (s.polygon_m.max(axis=0) - s.polygon_m.min(axis=0)) / 2
        mouth_mid = np.array([cx, cy]) + mouth * half
        back_mid = np.array([cx, cy]) - mouth * half
        painted = [MplPath(p) for p in lot.lines]
        assert not any(p.contains_point(mouth_mid) for p in painted)
        assert any(p.contains_point(back_mid) for p in painted)


def test_start_pose_is_at_the_entrance(lot):
    s = lot.start_pose
    gap = lot.entrance_polygon_m
    assert gap[:, 1].min() < s.y_m < gap[:, 1].max()
    assert abs(s.x_m - gap[:, 0].mean()) < 0.5


def test_load_by_path_and_name_agree(lot):
    again = parking.load_lot(SCENES / "paper_lot.toml")
    assert [s.number for s in again.slots] == [s.number for s in lot.slots]
    assert parking.load_lot("paper_lot").name == lot.name


# ---------------------------------------------------------------- bad input


def _write(tmp_path, text):
    p = tmp_path / "lot.toml"
    p.write_text(text)
    return p


def _replace_slot(text, number, field, value):
    """Change one field of one [[slots]] block."""
    blocks = text.split("[[slots]]")
    for i, b in enumerate(blocks):
        if re.search(rf"^number = {number}$", b, re.M):
            blocks[i] = re.sub(rf"^{field} = .*$", f"{field} = {value}", b, count=1, flags=re.M)
    return "[[slots]]".join(blocks)


def test_missing_file_names_the_path(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere.toml"):
        parking.load_lot(tmp_path / "nowhere.toml")
    with pytest.raises(FileNotFoundError, match="known lots: paper"):
        parking.load_lot("no_such_lot")


def test_malformed_toml(tmp_path):
    with pytest.raises(LotError, match="malformed TOML"):
        parking.load_lot(_write(tmp_path, PAPER_TOML + "\n[[slots]\n"))


def test_overlapping_slots(tmp_path):
    text = _replace_slot(PAPER_TOML, 2, "rect_m", "[-0.90, 1.87, -0.25, 2.62]")
    with pytest.raises(LotError, match="slots 1 and 2 overlap"):
        parking.load_lot(_write(tmp_path, text))


def test_slot_outside_the_walls(tmp_path):
    text = _replace_slot(PAPER_TOML, 4, "rect_m", "[0.60, 1.87, 1.25, 2.70]")  # into the wall, still in view
    with pytest.raises(LotError, match="slot 4 is outside the walls"):
        parking.load_lot(_write(tmp_path, text))


def test_slot_into_an_interior_wall(tmp_path):
    text = _replace_slot(PAPER_TOML, 5, "rect_m", "[-1.35, 0.00, -0.45, 0.60]")
    with pytest.raises(LotError, match=r"slot 5 runs into \[\[walls\]\] #1 \('island curb'\)"):
        parking.load_lot(_write(tmp_path, text))


def test_slot_into_an_outer_wall_names_its_side(tmp_path):
    # An interior wall is named by its entry and its name; the outer walls by their side (next test).
    text = PAPER_TOML.replace("[[walls]]", "[[walls]]\nname = \"pillar\"\nrect_m = [1.0, 2.0, 1.2, 2.2]\n\n[[walls]]", 1)
    with pytest.raises(LotError, match=r"slot 4 runs into \[\[walls\]\] #1 \('pillar'\)"):
        parking.load_lot(_write(tmp_path, text))


@pytest.mark.parametrize("number, opening, message", [
    (1, "north", r"slot 1: its approach point \(-1.025, 3.255\) m.* north opening, lies outside the walls"),
    (5, "south", r"slot 5: .* south opening, lies beyond \[\[walls\]\] #1 \('island curb'\), which its opening faces"),
    (8, "north", r"slot 8: .* north opening, lies beyond \[\[walls\]\] #1 \('island curb'\)"),
])
def test_slot_the_robot_cannot_reach_is_refused(tmp_path, number, opening, message):
    # The approach point is where the planned path ends (mouth + [approach] distance_m along the opening):
    # an opening onto a wall or the outside used to load and fail only at park time ("no path ...").
    text = _replace_slot(PAPER_TOML, number, "opening", f'"{opening}"')
    with pytest.raises(LotError, match=message):
        parking.load_lot(_write(tmp_path, text))


def test_approach_point_inside_another_slot_is_refused(tmp_path):
    # Slot 7 moved into the north aisle, in front of slot 4's mouth: slot 4's approach point lies inside it.
    text = _replace_slot(PAPER_TOML, 7, "rect_m", "[0.50, 0.60, 1.35, 1.40]")
    with pytest.raises(LotError, match=r"slot 4: its approach point .* lies in slot 7"):
        parking.load_lot(_write(tmp_path, text))


def test_outer_wall_names_say_which_side():
    from parking.lot.checks import name_walls as _wall_names
    from parking.lot.model import _outer_walls

    walls, gap, sides = _outer_walls(2.7, 0.08, "west", 1.235, 0.8)
    names = _wall_names(sides, [])
    assert len(walls) == len(names) == 5
    # Each name's side is where its rectangle is: the west pieces lie at x < 0, either side of the gap.
    for wall, name in zip(walls, names):
        (x0, y0), (x1, y1) = wall.min(axis=0), wall.max(axis=0)
        side = {"south": y1 <= -2.62, "north": y0 >= 2.62, "west": x1 <= -2.62, "east": x0 >= 2.62}
        assert [k for k, v in side.items() if v and f"the {k} outer wall" in name], name
    west = [n for n in names if "west" in n]
    assert west == ["the west outer wall (south of the entrance) of [boundary]",
                    "the west outer wall (north of the entrance) of [boundary]"]


def test_missing_slot_number(tmp_path):
    text = _replace_slot(PAPER_TOML, 7, "number", "15")
    with pytest.raises(LotError, match=r"missing \[7\]"):
        parking.load_lot(_write(tmp_path, text))


def test_repeated_slot_number(tmp_path):
    text = _replace_slot(PAPER_TOML, 9, "number", "8")
    with pytest.raises(LotError, match=r"repeated \[8\]"):
        parking.load_lot(_write(tmp_path, text))


@pytest.mark.parametrize("old, new, message", [
    ('kind = "parallel"', 'kind = "diagonal"', "'kind' must be one of perpendicular, parallel"),
    ("m_per_px = 0.01075269", "m_per_px = -1.0", "'m_per_px' must be positive"),
    ("m_per_px = 0.01075269", 'm_per_px = "small"', "'m_per_px' must be a number"),
    ("width_m = 0.03", "width_m = 0.03\ncolour = 'yellow'", "unknown key"),
    ("start_pose = [-2.45, 1.235, 0.0]", "start_pose = [-2.45, 1.235]", "'start_pose' must be a list of 3 numbers"),
    ("start_pose = [-2.45, 1.235, 0.0]", "start_pose = [-3.5, 1.235, 0.0]", "start_pose .* is not inside the lot"),
    ('travel = "east"', 'travel = "south"', "'travel' .* must run along the opening side"),
    ("[approach]\n", "[approach_]\n", "missing key 'approach'"),
    ('name = "paper_lot"', 'name = "paper_lot"\nscale = 2', "lot file: unknown key.*'scale'"),
])
def test_malformed_fields_are_named(tmp_path, old, new, message):
    assert old in PAPER_TOML
    with pytest.raises(LotError, match=message):
        parking.load_lot(_write(tmp_path, PAPER_TOML.replace(old, new, 1)))


def test_misspelt_key_is_named_beside_the_missing_one(tmp_path):
    blocks = PAPER_TOML.split("[[slots]]")
    blocks[3] = blocks[3].replace("opening = ", "openning = ", 1)  # blocks[0] is the header: [3] is slot 3
    text = "[[slots]]".join(blocks)
    assert "openning" in text
    with pytest.raises(LotError, match=r"slot 3: missing key 'opening'; unknown key\(s\) 'openning' "
                                       r"\(a misspelling of 'opening'\?\)"):
        parking.load_lot(_write(tmp_path, text))


def test_unknown_slot_is_a_value_error_and_still_a_key_error(lot):
    from parking.errors import SlotError

    for kind in (SlotError, ValueError, KeyError, LotError):
        with pytest.raises(kind, match="lot 'paper_lot' has no slot 99; its slots are 1 to 14"):
            lot.slot(99)


def test_missing_key_is_named(tmp_path):
    text = PAPER_TOML.replace("offset_m = 2.74\n", "", 1)
    with pytest.raises(LotError, match=r"\[camera\]: missing key 'offset_m'"):
        parking.load_lot(_write(tmp_path, text))


def test_error_names_the_file(tmp_path):
    p = _write(tmp_path, PAPER_TOML.replace("half_size_m = 2.70", "half_size_m = 0.05"))
    with pytest.raises(LotError, match=re.escape(str(p))):
        parking.load_lot(p)


# ---------------------------------------------------------------- stricter loading (issue 11, part 2)


@pytest.mark.parametrize("old, new, message", [
    # A wall beyond the image: the planner would never see it.
    ("rect_m = [-2.62, -0.05, 1.35, 0.05]", "rect_m = [-2.62, -0.05, 2.90, 0.05]",
     r"\[\[walls\]\] #1 \('island curb'\) reaches outside the camera's view"),
    ("half_size_m = 2.70", "half_size_m = 2.80", r"the south outer wall of \[boundary\] reaches outside the camera's view"),
    ("resolution_px = 512", "resolution_px = 500", r"outer wall .* reaches outside the camera's view"),
    ("start_pose = [-2.45, 1.235, 0.0]", "start_pose = [-2.0, 0.0, 0.0]",
     r"\[entrance\]: start_pose \(-2.0, 0.0\) lies inside \[\[walls\]\] #1 \('island curb'\)"),
    ("start_pose = [-2.45, 1.235, 0.0]", "start_pose = [-1.0, 2.2, 0.0]", r"start_pose .* lies in slot 1"),
    ("length_m = 0.455", "length_m = 0.80", r"slot 1 \(0.75 m x 0.65 m\) is too small for the \[parked_car\]"),
    ("width_m = 0.381", "width_m = 0.60", r"slot 5 \(0.9 m x 0.55 m\) is too small for the \[parked_car\]"),
    ("resolution_px = 512", "resolution_px = 512.0", r"\[camera\]: 'resolution_px' must be an integer, got 512.0"),
    ("resolution_px = 512", "resolution_px = 4", r"\[camera\]: 'resolution_px' must be >= 8"),
    ('kind = "parallel"', "kind = 3", r"slot 5: 'kind' must be one of perpendicular, parallel; got 3"),
    ("number = 3\n", "number = true\n", r"\[\[slots\]\] #3: 'number' must be an integer, got True"),
    ("rect_m = [-0.05, 1.87, 0.60, 2.62]", "rect_m = [-0.05, 1.87, 0.60, inf]", r"slot 3: 'rect_m' item 4 must be finite"),
    ("rect_m = [-0.05, 1.87, 0.60, 2.62]", "rect_m = [0.60, 1.87, -0.05, 2.62]", r"slot 3: 'rect_m' must be .* min < max"),
])
def test_bad_lots_are_refused_naming_the_element_and_why(tmp_path, old, new, message):
    assert old in PAPER_TOML
    with pytest.raises(LotError, match=message) as info:
        parking.load_lot(_write(tmp_path, PAPER_TOML.replace(old, new, 1)))
    assert "\n" not in str(info.value)


def test_a_slot_partly_outside_the_view_is_refused(tmp_path):
    # The camera sees y up to 2.745 m: slot 4 reaching to 2.80 m would be cut off by the image's edge.
    text = _replace_slot(PAPER_TOML, 4, "rect_m", "[0.60, 1.87, 1.25, 2.80]")
    with pytest.raises(LotError, match=r"slot 4 is partly outside the camera's view .*\(1.25, 2.8\)"):
        parking.load_lot(_write(tmp_path, text))


def test_the_camera_view_is_eq8_at_the_pixel_edges():
    cam = parking.load_lot().camera
    x0, y0, x1, y1 = cam.view_m
    m, off, n = 0.01075269, 2.74, 512
    assert (x0, x1) == pytest.approx((-0.5 * m - off, (n - 0.5) * m - off))
    assert (y0, y1) == pytest.approx((off - (n - 0.5) * m, off + 0.5 * m))


def test_the_published_schema_is_the_loaders_and_the_paper_lot_validates():
    import json
    import tomllib

    import jsonschema

    from parking.lot.schema import LOT_SCHEMA, lot_json_schema

    published = json.loads(LOT_SCHEMA.read_text(encoding="utf-8"))
    assert published == lot_json_schema(), "regenerate: python -c 'import parking.lot.schema as s; s.write_lot_schema()'"
    jsonschema.Draft202012Validator.check_schema(published)
    jsonschema.validate(tomllib.loads(PAPER_TOML), published)
    bad = tomllib.loads(PAPER_TOML)
    bad["camera"]["resolution_px"] = 4
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, published)
