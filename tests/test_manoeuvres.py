"""Tests for parking.mission.manoeuvres: forward, backward and parallel parking as segments.

Every (slot, way) pair of the paper lot is planned with the robot turning on
the spot (min_turn_radius_m = 0) and car-like (0.5 m). The references are
the slot rectangles and openings of the lot file, and curvature computed
here from consecutive polyline points.
"""

import math

import numpy as np
import pytest

import parking
from parking.config import ManoeuvreConfig
from parking.sim.route import Drive, Turn
from parking.mission.manoeuvres import plan_manoeuvre

LOT = parking.load_lot("paper")
PAIRS = parking.table1_pairs(LOT)
RADII = (0.0, 0.5)
SWING_RADIUS = 0.267
# Outward normal of each opening, written out here rather than taken from the package.
OUT = {"north": (0.0, 1.0), "south": (0.0, -1.0), "east": (1.0, 0.0), "west": (-1.0, 0.0)}


def unit(angle):
    return np.array([math.cos(angle), math.sin(angle)])


def box(poly):
    (x0, y0), (x1, y1) = np.min(poly, axis=0), np.max(poly, axis=0)
    return x0, y0, x1, y1


def mouth_centre(slot):
    """Middle of the slot's open side."""
    x0, y0, x1, y1 = box(slot.polygon_m)
    return {"north": ((x0 + x1) / 2, y1), "south": ((x0 + x1) / 2, y0),
            "east": (x1, (y0 + y1) / 2), "west": (x0, (y0 + y1) / 2)}[slot.opening]


def circumradius(a, b, c):
    ab, bc, ca = np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c)
    cross = abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return math.inf if cross < 1e-14 else ab * bc * ca / (2 * cross)


def disc_hits_rect(cx, cy, r, rect):
    x0, y0, x1, y1 = rect
    dx, dy = max(x0 - cx, 0.0, cx - x1), max(y0 - cy, 0.0, cy - y1)
    return math.hypot(dx, dy) < r


def mouth(radius):
    """The geometric tests below are of manoeuvres that start in the aisle: the forward path to the mouth."""
    return ManoeuvreConfig(min_turn_radius_m=radius, forward_path="to_mouth")


def drives(m):
    return [s for s in m.segments if isinstance(s, Drive)]


def test_table1_has_the_paper_22_pairs():
    assert len(PAIRS) == 22
    assert [p for p in PAIRS if p[1] == "parallel"] == [(n, "parallel") for n in range(5, 11)]
    assert {n for n, s in PAIRS if s == "forward"} == {n for n, s in PAIRS if s == "backward"} == {1, 2, 3, 4, 11, 12, 13, 14}


@pytest.mark.parametrize("radius", RADII)
@pytest.mark.parametrize("number, way", PAIRS)
def test_manoeuvre_ends_at_the_target_pose(number, way, radius):
    slot = LOT.slot(number)
    m = plan_manoeuvre(slot, way, mouth(radius))
    assert (m.slot, m.way) == (number, way)
    x0, y0, x1, y1 = box(slot.polygon_m)
    centre = ((x0 + x1) / 2, (y0 + y1) / 2)
    assert (m.target.x_m, m.target.y_m) == pytest.approx(centre, abs=1e-12)
    assert m.target == slot.poses[way]
    last = drives(m)[-1].points[-1]
    assert tuple(last) == pytest.approx(centre, abs=1e-12)


@pytest.mark.parametrize("radius", RADII)
@pytest.mark.parametrize("number, way", PAIRS)
def test_segments_join_up_from_the_entry(number, way, radius):
    m = plan_manoeuvre(LOT.slot(number), way, mouth(radius))
    ds = drives(m)
    assert tuple(ds[0].points[0]) == pytest.approx((m.entry.x_m, m.entry.y_m), abs=1e-9)
    for a, b in zip(ds[:-1], ds[1:]):
        assert tuple(a.points[-1]) == pytest.approx(tuple(b.points[0]), abs=1e-12)
    # Unless it first turns on the spot, the robot sets off the way it faces at the entry (forward or
    # in reverse): the first chord is at most half a 1 cm arc step off the heading.
    first = ds[0]
    if not any(isinstance(s, Turn) for s in m.segments[: m.segments.index(first)]):
        motion = first.points[1] - first.points[0]
        facing = first.direction * motion / np.linalg.norm(motion)
        assert facing @ unit(m.entry.heading_rad) > math.cos(0.02)
    if radius > 0:
        assert not any(isinstance(s, Turn) for s in m.segments)        # a car does not turn on the spot


@pytest.mark.parametrize("number, way", PAIRS)
def test_car_like_manoeuvres_respect_the_minimum_radius(number, way):
    radius = 0.5
    m = plan_manoeuvre(LOT.slot(number), way, mouth(radius))
    smallest = math.inf
    for d in drives(m):
        p = d.points
        for i in range(len(p) - 2):
            smallest = min(smallest, circumradius(p[i], p[i + 1], p[i + 2]))
        # No cusp inside a drive: consecutive steps never turn by more than a right angle.
        steps = np.diff(p, axis=0)
        steps = steps[np.linalg.norm(steps, axis=1) > 1e-12]
        cos_turn = np.sum(steps[:-1] * steps[1:], axis=1) / np.linalg.norm(steps[:-1], axis=1) / np.linalg.norm(steps[1:], axis=1)
        assert np.all(cos_turn > 0.9)
    assert smallest >= radius - 1e-6
    assert smallest < radius + 0.01                 # the arcs really are that tight


@pytest.mark.parametrize("radius", RADII)
@pytest.mark.parametrize("number, way", PAIRS)
def test_entry_is_in_the_aisle_in_front_of_the_slot(number, way, radius):
    slot = LOT.slot(number)
    m = plan_manoeuvre(slot, way, mouth(radius))
    n = np.array(OUT[slot.opening])
    e = np.array([m.entry.x_m, m.entry.y_m])
    out_of_mouth = float((e - mouth_centre(slot)) @ n)
    assert 0 < out_of_mouth < 1.27                  # on the aisle side of the mouth, inside the 1.27 m aisle
    # Heading along the aisle, the way the robot drives past the slot.
    assert abs(unit(m.entry.heading_rad) @ n) < 1e-9
    assert unit(m.entry.heading_rad) @ np.array(OUT[slot.travel]) == pytest.approx(1.0)
    # The robot can stand there in any heading: its swing circle touches no wall and no other slot's car.
    ix0, iy0, ix1, iy1 = LOT.interior_m
    assert ix0 + SWING_RADIUS < e[0] < ix1 - SWING_RADIUS and iy0 + SWING_RADIUS < e[1] < iy1 - SWING_RADIUS
    for w in LOT.walls:
        assert not disc_hits_rect(*e, SWING_RADIUS, box(w))
    for other in LOT.slots:
        if other.number != number:
            assert not disc_hits_rect(*e, SWING_RADIUS, box(LOT.car_polygon(other.number)))


@pytest.mark.parametrize("number", [n for n, s in PAIRS if s == "forward"])
def test_perpendicular_entry_without_radius_is_the_approach(number):
    slot = LOT.slot(number)
    for way in ("forward", "backward"):
        m = plan_manoeuvre(slot, way, mouth(0.0))
        assert m.entry == slot.approach
    # The approach point: on the slot's axis, 0.635 m out from the mouth (the aisle's centre line).
    a = np.array([slot.approach.x_m, slot.approach.y_m])
    centre_of_mouth = np.array(mouth_centre(slot))
    assert a == pytest.approx(centre_of_mouth + 0.635 * np.array(OUT[slot.opening]), abs=1e-12)


@pytest.mark.parametrize("radius", RADII)
@pytest.mark.parametrize("number, way", [p for p in PAIRS if p[1] != "parallel"])
def test_forward_faces_into_the_slot_backward_faces_out(number, way, radius):
    slot = LOT.slot(number)
    m = plan_manoeuvre(slot, way, mouth(radius))
    out = np.array(OUT[slot.opening])
    want = -out if way == "forward" else out
    assert unit(m.target.heading_rad) == pytest.approx(want, abs=1e-12)
    # The heading the robot drives in with: the last drive's motion times its direction.
    last = drives(m)[-1]
    motion = last.points[-1] - last.points[-2]
    assert last.direction * motion / np.linalg.norm(motion) == pytest.approx(want, abs=1e-6)
    assert motion / np.linalg.norm(motion) == pytest.approx(-out, abs=1e-6)     # always moving into the slot
    if radius == 0:
        turn_in, drive_in, square_up = m.segments
        assert isinstance(turn_in, Turn) and isinstance(square_up, Turn)
        assert unit(turn_in.heading_rad) == pytest.approx(want, abs=1e-12)
        assert drive_in.direction == (1 if way == "forward" else -1)
        assert square_up.heading_rad == pytest.approx(m.target.heading_rad)


@pytest.mark.parametrize("radius", RADII)
@pytest.mark.parametrize("number", range(5, 11))
def test_parallel_reverses_in_and_ends_along_the_kerb(number, radius):
    slot = LOT.slot(number)
    m = plan_manoeuvre(slot, "parallel", mouth(radius))
    along = np.array(OUT[slot.travel])
    assert unit(m.target.heading_rad) == pytest.approx(along, abs=1e-12)
    reverse_in, pull_forward = drives(m)
    assert (reverse_in.direction, pull_forward.direction) == (-1, 1)
    # The reverse S starts beyond the slot (further along the aisle than its centre) and ends inside it.
    x0, y0, x1, y1 = box(slot.polygon_m)
    centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
    assert (reverse_in.points[0] - centre) @ along > 0
    end = reverse_in.points[-1]
    assert x0 < end[0] < x1 and y0 < end[1] < y1
    forward = pull_forward.points[-1] - pull_forward.points[0]
    assert forward / np.linalg.norm(forward) == pytest.approx(along, abs=1e-9)


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize("number, way, words", [
    (1, "parallel", ["slot 1", "perpendicular", "parallel"]),
    (14, "parallel", ["slot 14", "forward", "backward"]),
    (5, "forward", ["slot 5", "parallel", "forward"]),
    (10, "backward", ["slot 10", "backward"]),
])
def test_style_the_slot_does_not_allow_raises(number, way, words):
    with pytest.raises(ValueError) as info:
        plan_manoeuvre(LOT.slot(number), way)
    for w in words:
        assert w in str(info.value)


@pytest.mark.parametrize("way", ["sideways", "Forward", ""])
def test_unknown_style_raises(way):
    with pytest.raises(ValueError, match=f"unknown way of parking {way!r}") as info:
        plan_manoeuvre(LOT.slot(1), way)
    assert "forward" in str(info.value) and "parallel" in str(info.value)


@pytest.mark.parametrize("radius", [-0.1, math.nan, math.inf])
def test_bad_radius_raises(radius):
    with pytest.raises(ValueError, match="min_turn_radius_m"):
        plan_manoeuvre(LOT.slot(2), "forward", mouth(radius))


def test_radius_deeper_than_the_slot_raises():
    # Aisle centre line to the slot centre: 0.635 m + half of the 0.75 m depth = 1.01 m.
    plan_manoeuvre(LOT.slot(2), "forward", ManoeuvreConfig(min_turn_radius_m=1.0))
    with pytest.raises(ValueError, match="1.010"):
        plan_manoeuvre(LOT.slot(2), "forward", ManoeuvreConfig(min_turn_radius_m=1.02))


@pytest.mark.parametrize("number", [n for n, s in PAIRS if s == "forward"])
def test_forward_into_the_slot_ends_the_path_at_the_centre(number):
    # The default forward path runs into the slot (Section 4): its goal is the slot's centre, facing in through
    # the mouth; what is left of the manoeuvre is squaring up on the spot.
    slot = LOT.slot(number)
    m = plan_manoeuvre(slot, "forward")
    x0, y0, x1, y1 = box(slot.polygon_m)
    assert (m.entry.x_m, m.entry.y_m) == pytest.approx(((x0 + x1) / 2, (y0 + y1) / 2), abs=1e-12)
    assert unit(m.entry.heading_rad) @ np.array(OUT[slot.opening]) == pytest.approx(-1.0)
    assert [type(s) for s in m.segments] == [Turn] and m.segments[0].heading_rad == m.target.heading_rad
    # Backward parking is unchanged: its path ends in front of the slot.
    assert plan_manoeuvre(slot, "backward").entry == plan_manoeuvre(slot, "backward", mouth(0.0)).entry
    # A car-like radius ignores forward_path.
    car, car_mouth = plan_manoeuvre(slot, "forward", ManoeuvreConfig(min_turn_radius_m=0.5)), \
        plan_manoeuvre(slot, "forward", mouth(0.5))
    assert car.entry == car_mouth.entry and [d.points.tolist() for d in drives(car)] == \
        [d.points.tolist() for d in drives(car_mouth)]


# The facing-slot reading of a parallel path (issue 22), with Table 1's pairing written out here.
TABLE1_FACING = {5: 2, 6: 3, 7: 4, 8: 12, 9: 13, 10: 14}


@pytest.mark.parametrize("number", sorted(TABLE1_FACING))
def test_parallel_path_to_the_facing_slot_ends_where_its_backward_path_does(number):
    facing_config = ManoeuvreConfig(parallel_path="facing_slot")
    facing = parking.mission.facing_slot(LOT, number, "parallel", facing_config)
    assert facing.number == TABLE1_FACING[number]
    m = plan_manoeuvre(LOT.slot(number), "parallel", facing_config, facing)
    assert m.entry == plan_manoeuvre(facing, "backward").entry     # the facing slot's backward goal
    beyond = plan_manoeuvre(LOT.slot(number), "parallel")
    drive = m.segments[1]
    assert isinstance(m.segments[0], Turn) and isinstance(drive, Drive)
    assert drive.points[0] == pytest.approx([m.entry.x_m, m.entry.y_m])
    assert drive.points[-1] == pytest.approx([beyond.entry.x_m, beyond.entry.y_m])   # on to where the S begins
    assert len(m.segments) == len(beyond.segments) + 2 and m.target == beyond.target
    for a, b in zip(m.segments[2:], beyond.segments):
        assert type(a) is type(b) and (isinstance(a, Turn) and a == b or
                                       isinstance(a, Drive) and np.array_equal(a.points, b.points))


def test_facing_slot_reading_needs_the_facing_slot_and_leaves_perpendicular_slots_alone():
    facing_config = ManoeuvreConfig(parallel_path="facing_slot")
    with pytest.raises(ValueError, match="needs the facing slot"):
        plan_manoeuvre(LOT.slot(5), "parallel", facing_config)
    assert parking.mission.facing_slot(LOT, 2, "backward", facing_config) is None
    assert parking.mission.facing_slot(LOT, 5, "parallel", ManoeuvreConfig()) is None
    with pytest.raises(ValueError, match="parallel_path must be one of"):
        ManoeuvreConfig(parallel_path="somewhere")
