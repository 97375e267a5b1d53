"""Tests for parking.sim.robot: the Pioneer 3-DX as a pymunk body driven by two wheels.

Every test puts one Robot in its own empty, gravity-free pymunk.Space and
steps it the way parking.sim.world.World does: ``apply_wheels`` then ``Space.step``.
References are analytic: differential-drive kinematics, the datasheet
dimensions, the kinetic energy of a uniform plate, the friction limit.
"""

import math

import numpy as np
import pymunk
import pytest

from parking.config import Pioneer3DX, RobotDynamics
from parking.sim.robot import Robot, WheelState, circle_radius_m, wheel_speeds
from parking.vehicle import footprint_m, footprint_world
from parking.lot.model import Pose

GEOM = Pioneer3DX()
DYN = RobotDynamics()
DT = 1 / 60
R_WHEEL = 0.0975           # datasheet: 195 mm wheels
TRACK = 0.33
MAX_W = 1.2 / R_WHEEL      # 1.2 m/s rim speed
MAX_DW = 1.0 / R_WHEEL     # 1.0 m/s^2 rim acceleration
# The longest any wheel needs to reach a speed from rest (12.3 rad/s at 10.3 rad/s^2): 1.2 s.
RAMP_STEPS = int(math.ceil(MAX_W / MAX_DW / DT)) + 2


def make(pose=Pose(0.0, 0.0, 0.0)):
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    return space, Robot(space, pose)


def drive(space, robot, left, right, steps, dt=DT):
    """Step with constant commands; return the poses after every step, (steps, 3)."""
    out = np.empty((steps, 3))
    for k in range(steps):
        robot.apply_wheels(left, right, dt)
        space.step(dt)
        out[k] = robot.pose
    return out


def fit_circle(xy):
    """Least-squares (Kasa) circle through the points: centre x, centre y, radius."""
    x, y = xy[:, 0], xy[:, 1]
    a = np.column_stack([x, y, np.ones_like(x)])
    c, *_ = np.linalg.lstsq(a, x * x + y * y, rcond=None)
    cx, cy = c[0] / 2, c[1] / 2
    return cx, cy, math.sqrt(c[2] + cx * cx + cy * cy)


def test_config_is_the_datasheet_robot():
    # The constants the analytic references below use.
    assert GEOM.wheel_radius_m == R_WHEEL and GEOM.axle_track_m == TRACK
    assert DYN.max_wheel_speed_m_s == 1.2 and DYN.max_wheel_accel_m_s2 == 1.0 and DYN.mass_kg == 9.0


# --------------------------------------------------------------------------- straight line


@pytest.mark.parametrize("w, heading", [(5.0, 0.0), (8.0, 0.7), (-6.0, 2.5), (12.0, -1.9)])
def test_equal_wheels_drive_straight_along_the_heading(w, heading):
    space, robot = make(Pose(0.3, -0.2, heading))
    poses = drive(space, robot, w, w, RAMP_STEPS + 120)
    ux, uy = math.cos(heading), math.sin(heading)
    dx, dy = poses[:, 0] - 0.3, poses[:, 1] + 0.2
    lateral = -uy * dx + ux * dy
    along = ux * dx + uy * dy
    assert np.max(np.abs(lateral)) < 1e-9
    assert np.max(np.abs(poses[:, 2] - heading)) < 1e-12
    assert np.all(np.sign(np.diff(along)) == np.sign(w))          # always moving the commanded way
    # After the ramp the body moves at the rim speed r * w, along the heading.
    vx, vy = robot.body.velocity
    assert vx * ux + vy * uy == pytest.approx(R_WHEEL * w, rel=1e-9)
    assert abs(-uy * vx + ux * vy) < 1e-9
    assert robot.body.angular_velocity == pytest.approx(0.0, abs=1e-12)
    per_step = np.diff(along[-60:])
    np.testing.assert_allclose(per_step, R_WHEEL * w * DT, rtol=1e-9)


# --------------------------------------------------------------------------- circles


@pytest.mark.parametrize("left, right", [(4.0, 8.0), (8.0, 4.0), (-2.0, 6.0), (0.0, 3.0), (10.0, 11.0), (-7.0, -3.0)])
def test_unequal_wheels_drive_the_analytic_circle(left, right):
    expected = TRACK / 2 * (right + left) / (right - left)      # signed: > 0 turns left
    assert circle_radius_m(left, right) == pytest.approx(expected, rel=1e-12)
    space, robot = make()
    drive(space, robot, left, right, RAMP_STEPS)                 # both wheels at speed now
    x0, y0, th0 = robot.pose
    omega = R_WHEEL * (right - left) / TRACK
    steps = int(2 * math.pi / abs(omega) / DT) + 1               # one full lap (or more points)
    poses = drive(space, robot, left, right, steps)
    cx, cy, radius = fit_circle(poses[:, :2])
    assert radius == pytest.approx(abs(expected), rel=0.01)
    # The centre lies a signed radius to the left of the heading at the start of the lap (to within
    # half a step of travel: each step moves along the chord, whose direction is the heading).
    v = R_WHEEL * abs(right + left) / 2
    ex, ey = x0 - expected * math.sin(th0), y0 + expected * math.cos(th0)
    assert math.hypot(cx - ex, cy - ey) < 0.01 * abs(expected) + v * DT / 2
    # Speed and turn rate of differential-drive kinematics.
    vx, vy = robot.body.velocity
    assert math.hypot(vx, vy) == pytest.approx(v, rel=0.01)
    assert robot.body.angular_velocity == pytest.approx(omega, rel=1e-6)
    assert robot.wheels.slip_steps == 0


@pytest.mark.parametrize("w", [3.0, -5.0, 12.0])
def test_turn_on_the_spot_keeps_the_centre_still(w):
    space, robot = make(Pose(-0.4, 1.1, 0.3))
    poses = drive(space, robot, -w, w, RAMP_STEPS + 240)
    assert np.max(np.hypot(poses[:, 0] + 0.4, poses[:, 1] - 1.1)) < 1e-9
    assert robot.body.angular_velocity == pytest.approx(2 * R_WHEEL * w / TRACK, rel=1e-9)
    assert math.isinf(circle_radius_m(2.0, 2.0))
    assert circle_radius_m(-w, w) == 0.0


def test_wheel_speeds_inverts_the_kinematics():
    # v = r (wL + wR) / 2, omega = r (wR - wL) / track, by hand for v = 0.3, omega = 0.5.
    left, right = wheel_speeds(0.3, 0.5)
    assert left == pytest.approx((0.3 - 0.5 * 0.165) / 0.0975, rel=1e-12)
    assert right == pytest.approx((0.3 + 0.5 * 0.165) / 0.0975, rel=1e-12)


# --------------------------------------------------------------------------- limits


@pytest.mark.parametrize("left, right", [(100.0, 100.0), (-100.0, -100.0), (100.0, -100.0), (100.0, 40.0)])
def test_speed_limit(left, right):
    space, robot = make()
    for _ in range(RAMP_STEPS + 200):
        robot.apply_wheels(left, right, DT)
        space.step(DT)
        w = robot.wheels
        assert abs(w.left_rad_s) <= MAX_W * (1 + 1e-12) and abs(w.right_rad_s) <= MAX_W * (1 + 1e-12)
        assert math.hypot(*robot.body.velocity) <= 1.2 * (1 + 1e-9)
    # Saturated: the wheels run at the limit in the commanded direction.
    assert robot.wheels.left_rad_s == pytest.approx(math.copysign(MAX_W, left))
    if abs(right) >= MAX_W:
        assert robot.wheels.right_rad_s == pytest.approx(math.copysign(MAX_W, right))


def test_acceleration_limit():
    space, robot = make()
    commands = [(100.0, 100.0)] * 90 + [(-100.0, 100.0)] * 90 + [(0.0, -100.0)] * 90 + [(3.0, 3.0)] * 90
    last = (0.0, 0.0)
    max_change = 0.0
    for left, right in commands:
        robot.apply_wheels(left, right, DT)
        space.step(DT)
        now = (robot.wheels.left_rad_s, robot.wheels.right_rad_s)
        change = max(abs(now[0] - last[0]), abs(now[1] - last[1]))
        assert change <= MAX_DW * DT * (1 + 1e-9)
        max_change = max(max_change, change)
        last = now
    assert max_change == pytest.approx(MAX_DW * DT, rel=1e-9)      # the limit is reached, not undershot
    assert last == pytest.approx((3.0, 3.0))                          # small commands are reached exactly


# --------------------------------------------------------------------------- tyres


def test_no_side_slip_lateral_velocity_cancelled_within_the_friction_limit():
    heading = 0.6
    space, robot = make(Pose(0.0, 0.0, heading))
    v_side = 1.0
    nx, ny = -math.sin(heading), math.cos(heading)      # the robot's left
    robot.body.velocity = (v_side * nx, v_side * ny)
    decel = DYN.tyre_friction * DYN.gravity_m_s2          # mu g: the most friction can do
    lateral = [v_side]
    for _ in range(30):
        robot.apply_wheels(0.0, 0.0, DT)
        space.step(DT)
        vx, vy = robot.body.velocity
        lateral.append(vx * nx + vy * ny)
        assert abs(vx * math.cos(heading) + vy * math.sin(heading)) < 1e-12   # no longitudinal motion
    lateral = np.array(lateral)
    # Each step removes mu g dt of sideways speed until it is gone, never more.
    expected = np.maximum(v_side - decel * DT * np.arange(len(lateral)), 0.0)
    np.testing.assert_allclose(lateral, expected, atol=1e-9)
    slipping = int(math.ceil(v_side / (decel * DT))) - 1   # steps that needed more than friction gives
    assert robot.wheels.slip_steps == slipping
    assert robot.pose[2] == pytest.approx(heading, abs=1e-12)


# --------------------------------------------------------------------------- footprint


def test_footprint_geometry():
    fp = footprint_m()
    assert fp.shape == (8, 2)
    np.testing.assert_allclose(fp.max(axis=0) - fp.min(axis=0), [0.455, 0.381], atol=1e-12)
    np.testing.assert_allclose(fp.max(axis=0), -fp.min(axis=0), atol=1e-12)     # centred on the axle
    assert np.all(np.hypot(fp[:, 0], fp[:, 1]) <= 0.267 + 1e-12)
    # Convex and counter-clockwise: every turn along the outline is a strict left turn.
    edges = np.roll(fp, -1, axis=0) - fp
    cross = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    assert np.all(cross > 0)
    area = 0.5 * np.sum(fp[:, 0] * np.roll(fp[:, 1], -1) - np.roll(fp[:, 0], -1) * fp[:, 1])
    assert 0 < area < 0.455 * 0.381


def test_footprint_world_is_the_rotated_outline():
    fp = footprint_m()
    pose = (1.0, -2.0, math.pi / 2)                   # rotate 90 degrees: (x, y) -> (-y, x)
    world = footprint_world(pose)
    np.testing.assert_allclose(world, np.column_stack([1.0 - fp[:, 1], -2.0 + fp[:, 0]]), atol=1e-12)
    np.testing.assert_allclose(footprint_world(Pose(*pose)), world, atol=0)


def test_footprint_rejects_an_impossible_swing_radius():
    with pytest.raises(ValueError, match="swing_radius_m"):
        footprint_m(Pioneer3DX(swing_radius_m=0.2))


# --------------------------------------------------------------------------- energy


def polygon_moment(mass, pts):
    """Moment of inertia of a uniform polygonal plate about the origin (its centroid here)."""
    x, y = pts[:, 0], pts[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    return mass / 6 * np.sum(cross * (x * x + x * xn + xn * xn + y * y + y * yn + yn * yn)) / np.sum(cross)


def test_energy_straight_ramp_is_the_kinetic_energy_and_cruising_costs_nothing():
    space, robot = make()
    w = 8.0
    drive(space, robot, w, w, RAMP_STEPS)
    v = R_WHEEL * w
    assert robot.wheels.energy_j == pytest.approx(0.5 * 9.0 * v * v, rel=1e-9)
    assert robot.wheels.braking_j == pytest.approx(0.0, abs=1e-12)
    before = robot.wheels.energy_j
    drive(space, robot, w, w, 300)
    assert robot.wheels.energy_j - before == pytest.approx(0.0, abs=1e-9)
    # Stopping takes the same energy out again (the motors brake, they do not regenerate).
    drive(space, robot, 0.0, 0.0, RAMP_STEPS)
    assert robot.wheels.braking_j == pytest.approx(0.5 * 9.0 * v * v, rel=1e-9)


@pytest.mark.parametrize("dt, rel", [(1 / 60, 0.02), (1 / 600, 0.002)])
def test_energy_of_a_turning_ramp_includes_the_rotation(dt, rel):
    space, robot = make()
    left, right = 4.0, 8.0
    drive(space, robot, left, right, int(math.ceil(RAMP_STEPS * DT / dt)), dt)
    v = R_WHEEL * (left + right) / 2
    omega = R_WHEEL * (right - left) / TRACK
    inertia = polygon_moment(9.0, footprint_m())
    kinetic = 0.5 * 9.0 * v * v + 0.5 * inertia * omega * omega
    assert 0.5 * inertia * omega * omega > 0.05 * kinetic        # the rotational part matters here
    # While the turn rate still grows after the left wheel has reached its speed, that wheel holds
    # back (negative work); what the wheels delivered net is the kinetic energy.
    net = robot.wheels.energy_j - robot.wheels.braking_j
    assert net == pytest.approx(kinetic, rel=rel)
    assert robot.wheels.braking_j < 0.02 * kinetic


def cruise_energy_per_second(dt):
    space, robot = make()
    drive(space, robot, 4.0, 8.0, int(math.ceil(RAMP_STEPS * DT / dt)), dt)
    before = robot.wheels.energy_j, robot.wheels.braking_j
    drive(space, robot, 4.0, 8.0, int(round(1 / dt)), dt)
    return robot.wheels.energy_j - before[0], robot.wheels.braking_j - before[1]


def test_cruising_on_a_circle_costs_next_to_nothing_and_less_with_a_smaller_step():
    # No losses are modelled, so cruising should cost nothing. The only cost is a first-order
    # artefact of the time step: the heading turns in Space.step but the velocity does not, and the
    # wheels restore the lost speed every step.
    v = R_WHEEL * 6.0
    kinetic = 0.5 * 9.0 * v * v
    coarse, braking = cruise_energy_per_second(1 / 60)
    fine, _ = cruise_energy_per_second(1 / 120)
    assert braking == pytest.approx(0.0, abs=1e-12)
    assert 0 <= coarse < 0.03 * kinetic
    assert fine / coarse == pytest.approx(0.5, abs=0.05)


# --------------------------------------------------------------------------- a wall


def test_pushing_against_a_wall_does_not_pass_through_and_spins_the_wheels():
    space, robot = make()
    face, thickness = 1.0, 0.5
    wall = pymunk.Poly(space.static_body, [(face, -1.0), (face + thickness, -1.0), (face + thickness, 1.0), (face, 1.0)])
    wall.friction = 0.7
    space.add(wall)
    poses = drive(space, robot, 100.0, 100.0, 240)
    front = poses[:, 0] + 0.455 / 2
    assert np.all(front < face + thickness)                   # never through the wall
    assert np.all(poses[:, 0] < face)                         # the centre never reaches it
    assert front.max() > face - 0.01                          # it did reach the wall
    # Pressed against the wall, the robot stands still while its wheels turn at full speed.
    assert math.hypot(*robot.body.velocity) < 0.01
    assert robot.wheels.left_rad_s == pytest.approx(MAX_W)
    slip_then = robot.wheels.slip_steps
    drive(space, robot, 100.0, 100.0, 60)
    assert robot.wheels.slip_steps - slip_then == 60           # every step hits the friction limit
    assert slip_then > 0


def test_wheel_state_starts_at_rest():
    space, robot = make()
    assert robot.wheels == WheelState()
    assert robot.body.mass == 9.0
    assert robot.pose == (0.0, 0.0, 0.0)
