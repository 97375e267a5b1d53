"""Tests for parking.sim.world: the pymunk world built from the lot.

References are the lot's own geometry (walls, slot rectangles, painted lines)
and what the robot was made to do: drive straight into a wall, a car, or
over paint.
"""

import math
import re

import numpy as np
import pytest

from parking.config import SimConfig
from parking.lot.model import Pose
from parking.sim.world import CAR_COLLISION_TYPE, LINE_COLLISION_TYPE, WALL_COLLISION_TYPE, World

HALF_LENGTH, HALF_WIDTH = 0.455 / 2, 0.381 / 2


def static_shapes(world, collision_type):
    return [s for s in world.space.shapes if s.body is world.space.static_body and s.collision_type == collision_type]


def vertex_set(poly):
    return sorted((round(float(x), 9), round(float(y), 9)) for x, y in poly)


def shape_vertices(shape):
    return vertex_set([(v.x, v.y) for v in shape.get_vertices()])


def rect(poly):
    (x0, y0), (x1, y1) = np.min(poly, axis=0), np.max(poly, axis=0)
    return x0, y0, x1, y1


def wall_at(lot, x, y):
    """Indices of the lot's walls whose rectangle contains (x, y)."""
    return [i for i, w in enumerate(lot.walls) if rect(w)[0] <= x <= rect(w)[2] and rect(w)[1] <= y <= rect(w)[3]]


def push(world, steps, w=100.0):
    """Drive straight at full command for ``steps``; return the poses."""
    poses = []
    for _ in range(steps):
        world.step(w, w)
        poses.append(world.robot.pose)
    return np.array(poses)


# --------------------------------------------------------------------------- construction


@pytest.mark.parametrize("occupied", [(), (1, 5, 10), tuple(range(1, 15))])
def test_world_has_walls_cars_and_painted_lines(lot, occupied):
    world = World(lot, occupied)
    walls = static_shapes(world, WALL_COLLISION_TYPE)
    assert len(walls) == len(lot.walls) == 6          # four outer walls, the west one split by the gap, the curb
    assert sorted(shape_vertices(s) for s in walls) == sorted(vertex_set(w) for w in lot.walls)
    assert not any(s.sensor for s in walls)

    cars = static_shapes(world, CAR_COLLISION_TYPE)
    assert len(cars) == len(occupied)
    in_slot = []
    for car in cars:
        assert not car.sensor
        pts = np.array([(v.x, v.y) for v in car.get_vertices()])
        holders = [s.number for s in lot.slots
                   if np.all((pts >= rect(s.polygon_m)[:2]) & (pts <= rect(s.polygon_m)[2:]))]
        assert len(holders) == 1                       # a car lies inside exactly one slot
        in_slot.append(holders[0])
        # The size of a parked car, its long side along the slot's long side.
        size = np.ptp(pts, axis=0)
        slot_size = np.ptp(lot.slot(holders[0]).polygon_m, axis=0)
        assert sorted(size) == pytest.approx(sorted([0.455, 0.381]))
        assert (size[0] > size[1]) == (slot_size[0] > slot_size[1])
    assert sorted(in_slot) == sorted(occupied)

    lines = static_shapes(world, LINE_COLLISION_TYPE)
    assert len(lines) == len(lot.lines) == 32         # three sides per slot, a shared side painted once
    assert all(s.sensor for s in lines)
    assert sorted(shape_vertices(s) for s in lines) == sorted(vertex_set(p) for p in lot.lines)

    dynamic = [b for b in world.space.bodies if b.body_type == b.DYNAMIC]
    assert dynamic == [world.robot.body]
    assert world.robot.pose == pytest.approx(lot.start_pose.as_tuple())
    assert world.space.gravity == (0.0, 0.0)


def test_step_advances_the_clock_by_dt(lot):
    world = World(lot, (), sim=SimConfig(dt_s=0.02))
    for _ in range(50):
        world.step(0.0, 0.0)
    assert world.time_s == pytest.approx(1.0, rel=1e-12)
    assert world.robot.pose == pytest.approx(lot.start_pose.as_tuple(), abs=1e-12)   # at rest, nothing moves


# --------------------------------------------------------------------------- contacts


@pytest.mark.parametrize("start, probe", [
    (Pose(1.8, 2.0, math.pi / 2), (1.8, 2.66)),            # north outer wall, from the north aisle
    (Pose(-2.0, 0.65, -math.pi / 2), (-2.0, 0.0)),         # the island curb, from the north aisle
    (Pose(2.2, -1.0, 0.0), (2.66, -1.0)),                  # east outer wall
])
def test_driving_into_a_wall_records_one_wall_contact_and_stops(lot, start, probe):
    (expected_index,) = wall_at(lot, *probe)
    world = World(lot, (), start)
    poses = push(world, 300)
    contacts = world.log.contacts
    assert len(contacts) == 1                             # one continuous push: one new touch
    c = contacts[0]
    assert (c.what, c.index) == ("wall", expected_index)
    assert 0 < c.time_s < 300 / 60
    # The robot's centre never reaches the wall, and it ends pressed against it, standing still.
    x0, y0, x1, y1 = rect(lot.walls[expected_index])
    heading = np.array([math.cos(start.heading_rad), math.sin(start.heading_rad)])
    direction = tuple(np.round(heading).astype(int))
    near_face = {(0, 1): y0, (0, -1): y1, (1, 0): x0, (-1, 0): x1}[direction]
    # Distance still to go from the centre to the near face, along the heading: always positive.
    to_face = (near_face - poses[:, 0 if direction[0] else 1]) * (direction[0] + direction[1])
    assert np.all(to_face > 0)
    assert math.hypot(*world.robot.body.velocity) < 0.01
    assert world.robot.wheels.slip_steps > 0
    assert world.log.line_crossings == 0


@pytest.mark.parametrize("start, probe", [
    (Pose(1.8, 2.0, math.pi / 2), (1.8, 2.66)),            # north outer wall, 8 cm thick
    (Pose(-2.0, 0.65, -math.pi / 2), (-2.0, 0.0)),         # island curb, 10 cm thick
])
def test_pushing_into_a_wall_keeps_the_footprint_on_the_near_side(lot, start, probe):
    (index,) = wall_at(lot, *probe)
    x0, y0, x1, y1 = rect(lot.walls[index])
    world = World(lot, (), start)
    poses = push(world, 300)
    front = poses[:, :2] @ [math.cos(start.heading_rad), math.sin(start.heading_rad)] + HALF_LENGTH
    if start.heading_rad > 0:   # heading north: the wall's far face is its north face
        far = y1
    else:                       # heading south
        far = -y0
    assert front.max() < far, f"the robot's front is {100 * (front.max() - far):.1f} cm past the wall's far face"


def test_driving_into_a_parked_car_records_a_car_contact(lot):
    # Slot 2 holds a car; the robot drives north at it from the north aisle.
    slot = lot.slot(2)
    cx = float(np.mean(rect(slot.polygon_m)[::2]))
    world = World(lot, (2,), Pose(cx, 1.2, math.pi / 2))
    poses = push(world, 240)
    assert [(c.what, c.index) for c in world.log.contacts] == [("car", 2)]
    car_south = rect(lot.car_polygon(2))[1]
    assert np.all(poses[:, 1] < car_south)
    assert math.hypot(*world.robot.body.velocity) < 0.01


# --------------------------------------------------------------------------- paint


def test_driving_over_a_slot_line_counts_a_crossing_but_no_contact(lot):
    # From inside slot 1 east into slot 2, across the painted line they share at x = -0.70.
    y = float(np.mean(rect(lot.slot(1).polygon_m)[1::2]))
    x_start = -1.025
    world = World(lot, (), Pose(x_start, y, 0.0))
    while world.robot.pose[0] < -0.42:
        world.step(3.0, 3.0)
    for _ in range(90):
        world.step(0.0, 0.0)
    x_end, y_end, _ = world.robot.pose
    assert x_end > -0.5 and y_end == pytest.approx(y, abs=1e-9)
    # Which painted lines the swept body overlapped, from the lot's geometry.
    bx0, bx1, by0, by1 = x_start - HALF_LENGTH, x_end + HALF_LENGTH, y - HALF_WIDTH, y + HALF_WIDTH
    expected = {i for i, p in enumerate(lot.lines)
                if rect(p)[0] < bx1 and rect(p)[2] > bx0 and rect(p)[1] < by1 and rect(p)[3] > by0}
    assert len(expected) == 1                           # the line slots 1 and 2 share, painted once
    assert all(rect(lot.lines[i])[0] < -0.70 < rect(lot.lines[i])[2] for i in expected)
    assert world.log.lines_crossed == expected
    assert world.log.line_crossings == len(expected)
    assert world.log.contacts == []
    # Paint does not slow the robot: it drove the whole way.
    assert x_end - x_start > 0.5


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize("occupied, named", [((0, 3, 15), "occupied: slot 0 is not in lot"),
                                             ((99,), "occupied: slot 99 is not in lot"),
                                             ((-1, 14), "occupied: slot -1 is not in lot")])
def test_unknown_occupied_slots_raise_and_are_named(lot, occupied, named):
    with pytest.raises(ValueError, match=re.escape(named)):
        World(lot, occupied)


def test_occupied_repeats_are_merged(lot):
    assert World(lot, (3, 3, 1)).occupied == (1, 3)


@pytest.mark.parametrize("dt", [0.0, -1 / 60, 0.2, math.nan, math.inf])
def test_bad_time_step_raises(lot, dt):
    with pytest.raises(ValueError, match="dt_s"):
        World(lot, (), sim=SimConfig(dt_s=dt))


def test_largest_allowed_time_step_is_accepted(lot):
    world = World(lot, (), sim=SimConfig(dt_s=0.1))
    before = world.robot.pose
    world.step(0.0, 0.0)
    # One step of 0.1 s: the clock advances by it and a robot commanded to stand still stays put.
    assert world.time_s == pytest.approx(0.1)
    assert world.robot.pose == pytest.approx(before, abs=1e-9)

