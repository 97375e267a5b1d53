"""Tests for parking.sim.control: PID, angle wrapping, resampling and the path follower.

The follower is driven on a pure kinematic unicycle integrated here
(x += v cos(theta) dt, y += v sin(theta) dt, theta += omega dt): no pymunk,
so what is tested is the controller alone.
"""

import math

import numpy as np
import pytest

from parking.config import ControlConfig, PIDGains
from parking.sim.control import PID, Follower
from parking.geometry import wrap_angle
from parking.sim.route import Drive, Turn, resample

CFG = ControlConfig()
DT = 1 / 60


def unicycle(route, pose, min_turn_radius_m=0.0, config=CFG, dt=DT, max_steps=20_000):
    """Run the follower on a kinematic unicycle; return (follower, final pose, commands, poses)."""
    follower = Follower(route, config, min_turn_radius_m)
    x, y, th = pose
    commands, poses = [], [(x, y, th)]
    for _ in range(max_steps):
        if follower.done:
            break
        v, w = follower.command((x, y, th), dt)
        commands.append((v, w))
        x, y, th = x + v * math.cos(th) * dt, y + v * math.sin(th) * dt, th + w * dt
        poses.append((x, y, th))
    return follower, (x, y, th), np.array(commands), np.array(poses)


def distance_to_polyline(p, pts):
    best = math.inf
    for a, b in zip(pts[:-1], pts[1:]):
        ab = b - a
        u = min(max(float((p - a) @ ab / (ab @ ab)), 0.0), 1.0)
        best = min(best, float(np.linalg.norm(p - (a + u * ab))))
    return best


# --------------------------------------------------------------------------- PID


def test_pid_hand_computed_sequence():
    # kp = 2, ki = 0.5, kd = 0.1, integral clamp 0.3, output limit 5, dt = 0.1.
    pid = PID(PIDGains(kp=2.0, ki=0.5, kd=0.1, integral_limit=0.3), output_limit=5.0)
    errors = [1.0, 2.0, 2.0, -1.0, 0.0]
    # e=1:  I = 0.1;               D = 0 (no previous error)  -> 2 + 0.05 + 0     = 2.05
    # e=2:  I = 0.3 (0.1 + 0.2);   D = (2 - 1)/0.1 = 10       -> 4 + 0.15 + 1     = 5.15 -> limit 5
    # e=2:  I = 0.5 -> clamp 0.3;  D = 0                      -> 4 + 0.15         = 4.15
    # e=-1: I = 0.3 - 0.1 = 0.2;   D = (-1 - 2)/0.1 = -30     -> -2 + 0.1 - 3     = -4.9
    #       (without the clamp I would be 0.4 and the output -4.8)
    # e=0:  I = 0.2;               D = (0 + 1)/0.1 = 10       -> 0 + 0.1 + 1      = 1.1
    expected = [2.05, 5.0, 4.15, -4.9, 1.1]
    out = [pid.update(e, 0.1) for e in errors]
    assert out == pytest.approx(expected, abs=1e-12)
    assert pid.integral == pytest.approx(0.2, abs=1e-12)


def test_pid_output_limit_is_symmetric_and_reset_forgets():
    pid = PID(PIDGains(kp=10.0), output_limit=1.5)
    assert pid.update(-3.0, 0.1) == -1.5
    assert pid.update(3.0, 0.1) == 1.5
    assert pid.update(0.1, 0.1) == pytest.approx(1.0)
    d = PID(PIDGains(kp=0.0, kd=1.0))
    d.update(5.0, 0.1)
    d.reset()
    assert d.update(1.0, 0.1) == 0.0                    # no derivative kick after a reset
    assert d.update(2.0, 0.1) == pytest.approx(10.0)    # (2 - 1) / 0.1
    assert d.integral == pytest.approx(0.3)             # 0.1 + 0.2; without the reset it would be 0.8
    i = PID(PIDGains(kp=0.0, ki=1.0, integral_limit=0.25))
    assert [i.update(-1.0, 0.1) for _ in range(4)] == pytest.approx([-0.1, -0.2, -0.25, -0.25])


# --------------------------------------------------------------------------- angles


@pytest.mark.parametrize("angle, expected", [
    (0.0, 0.0), (math.pi / 2, math.pi / 2), (3 * math.pi / 2, -math.pi / 2), (-3 * math.pi / 2, math.pi / 2),
    (2 * math.pi, 0.0), (7.0, 7.0 - 2 * math.pi), (-7.0, -7.0 + 2 * math.pi), (math.pi, math.pi),
    (3 * math.pi, math.pi), (100.0, 100.0 - 32 * math.pi),
])
def test_wrap_angle(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-12)


def test_wrap_angle_range_over_many_angles():
    angles = np.linspace(-20, 20, 4001)
    wrapped = np.array([wrap_angle(a) for a in angles])
    assert np.all((wrapped > -math.pi) & (wrapped <= math.pi + 1e-15))
    k = (angles - wrapped) / (2 * math.pi)
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)      # differs by whole turns only


def test_wrap_angle_minus_pi_is_pi():
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)


# --------------------------------------------------------------------------- resample


@pytest.mark.parametrize("points, spacing", [
    ([(0, 0), (1, 0), (1, 0.5)], 0.1),        # 1.5 m: an exact number of steps
    ([(0, 0), (1.05, 0)], 0.1),               # 1.05 m: 11 steps of 0.0955 m
    ([(0, 0), (0, 0), (2, 2), (2, 2), (3, 0)], 0.07),   # duplicates
])
def test_resample_keeps_ends_and_spacing(points, spacing):
    pts = np.array(points, dtype=float)
    out = resample(pts, spacing)
    np.testing.assert_array_equal(out[0], pts[0])
    np.testing.assert_allclose(out[-1], pts[-1], atol=1e-12)
    length = sum(math.dist(a, b) for a, b in zip(points[:-1], points[1:]))
    n = math.ceil(length / spacing - 1e-9)
    assert len(out) == n + 1
    # Evenly spaced along the polyline: arc length between samples is length / n <= spacing.
    # (On a straight run the chord is the arc; at a corner the chord is shorter.)
    chords = np.hypot(*np.diff(out, axis=0).T)
    assert np.all(chords <= length / n + 1e-9)
    assert np.all(chords > 0)
    for p in out:
        assert distance_to_polyline(p, pts[np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)]]) < 1e-9


def test_resample_straight_line_is_uniform():
    out = resample(np.array([(0.0, 0.0), (0.0, 1.0)]), 0.25)
    np.testing.assert_allclose(out, [(0, 0), (0, 0.25), (0, 0.5), (0, 0.75), (0, 1.0)], atol=1e-12)


# --------------------------------------------------------------------------- follower


END_TOLERANCE = CFG.position_tolerance_m + 0.003


def test_follower_drives_a_straight_line():
    follower, (x, y, th), cmds, poses = unicycle([Drive([(0.0, 0.0), (2.0, 0.0)])], (0.0, 0.0, 0.0))
    assert follower.done
    assert math.hypot(x - 2.0, y) < END_TOLERANCE
    assert np.max(np.abs(poses[:, 1])) < 1e-9
    assert np.all(cmds[:, 0] >= 0) and np.max(cmds[:, 0]) == pytest.approx(CFG.manoeuvre_speed_m_s)
    # Speed ramps at the follower's acceleration limit (the last command, the stop at the end, excepted).
    assert np.all(np.abs(np.diff(np.r_[0.0, cmds[:-1, 0]])) <= CFG.max_accel_m_s2 * DT + 1e-12)
    assert tuple(cmds[-1]) == (0.0, 0.0)
    assert follower.command((x, y, th), DT) == (0.0, 0.0)


def test_follower_drives_an_l_shaped_polyline():
    pts = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)])
    follower, (x, y, th), cmds, poses = unicycle([Drive(pts, speed_m_s=0.3)], (0.0, 0.0, 0.0))
    assert follower.done
    assert math.hypot(x - 1.0, y - 1.0) < END_TOLERANCE
    assert wrap_angle(th - math.pi / 2) == pytest.approx(0.0, abs=0.05)
    assert np.max(np.abs(cmds[:, 0])) <= 0.3 + 1e-12
    # It follows the polyline, cutting the corner by no more than the look-ahead.
    assert max(distance_to_polyline(p, pts) for p in poses[:, :2]) < CFG.lookahead_m


def test_follower_reverses_along_a_line():
    follower, (x, y, th), cmds, poses = unicycle([Drive([(0.0, 0.0), (-1.0, 0.0)], direction=-1)], (0.0, 0.0, 0.0))
    assert follower.done
    assert math.hypot(x + 1.0, y) < END_TOLERANCE
    assert np.all(cmds[:, 0] <= 0) and np.min(cmds[:, 0]) < -0.1      # backwards all the way
    assert np.max(np.abs(poses[:, 2])) < 1e-9                          # still facing east


def test_follower_starting_off_the_line_converges_to_it():
    follower, (x, y, th), _, poses = unicycle([Drive([(0.0, 0.1), (3.0, 0.1)])], (0.0, -0.1, 0.4))
    assert follower.done
    assert math.hypot(x - 3.0, y - 0.1) < END_TOLERANCE
    assert np.max(np.abs(poses[-60:, 1] - 0.1)) < 0.005


@pytest.mark.parametrize("start, goal", [(0.0, math.pi / 2), (0.3, -2.5), (-3.0, 3.0), (1.0, 1.0 + 0.3)])
def test_turn_ends_within_heading_tolerance_without_moving(start, goal):
    follower, (x, y, th), cmds, _ = unicycle([Turn(goal)], (0.5, 0.5, start))
    assert follower.done
    assert abs(wrap_angle(th - goal)) < CFG.heading_tolerance_rad
    assert (x, y) == (0.5, 0.5)
    assert np.all(cmds[:, 0] == 0) and np.max(np.abs(cmds[:, 1])) <= CFG.max_turn_rate_rad_s
    # The short way round: never turns against the error.
    assert np.all(np.sign(cmds[:, 1][cmds[:, 1] != 0]) == np.sign(wrap_angle(goal - start)))


def test_route_of_drives_and_turns_is_driven_in_order():
    route = [Drive([(0.0, 0.0), (1.0, 0.0)], name="a"), Turn(math.pi / 2, "b"), Drive([(1.0, 0.0), (1.0, 0.8)], name="c"),
             Turn(math.pi, "d"), Drive([(1.0, 0.8), (1.5, 0.8)], direction=-1, name="e")]
    follower, (x, y, th), _, _ = unicycle(route, (0.0, 0.0, 0.0))
    assert follower.done and follower.index == len(route) and follower.segment is None
    assert math.hypot(x - 1.5, y - 0.8) < END_TOLERANCE
    assert abs(wrap_angle(th - math.pi)) < 0.05


def test_turn_with_minimum_radius_raises():
    with pytest.raises(ValueError, match="on the spot"):
        Follower([Drive([(0, 0), (1, 0)]), Turn(1.0)], CFG, min_turn_radius_m=0.5)
    Follower([Drive([(0, 0), (1, 0)]), Turn(1.0)], CFG, min_turn_radius_m=0.0)   # fine without one


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_bad_minimum_radius_raises(bad):
    with pytest.raises(ValueError, match="min_turn_radius_m"):
        Follower([Drive([(0, 0), (1, 0)])], CFG, min_turn_radius_m=bad)


def test_bad_routes_and_segments_raise():
    with pytest.raises(ValueError, match="no segments"):
        Follower([], CFG)
    with pytest.raises(ValueError, match="N >= 2"):
        Drive([(0.0, 0.0)])
    with pytest.raises(ValueError, match="finite"):
        Drive([(0.0, 0.0), (math.nan, 1.0)])
    with pytest.raises(ValueError, match="direction"):
        Drive([(0.0, 0.0), (1.0, 0.0)], direction=0)


def quarter_circle(radius, n=60, lead_in=0.0):
    a = np.linspace(0, math.pi / 2, n)
    arc = np.column_stack([radius * np.sin(a), radius * (1 - np.cos(a))])
    return np.vstack([[-lead_in, 0.0], arc]) if lead_in else arc


@pytest.mark.parametrize("route, start, radius", [
    ([Drive([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)])], (0.0, 0.0, 0.0), 0.5),          # a corner too sharp
    ([Drive(quarter_circle(1.0, lead_in=0.4))], (-0.4, 0.0, 0.0), 0.8),             # an arc it can drive
    ([Drive([(0.0, 0.0), (-1.0, 0.0), (-1.0, -1.0)], direction=-1)], (0.0, 0.0, 0.0), 0.5),   # in reverse
    ([Drive([(0.0, 0.0), (2.0, 0.3)])], (0.0, 0.0, 1.0), 0.3),                       # starting askew
])
def test_minimum_radius_bounds_the_turn_rate_at_every_step(route, start, radius):
    follower, _, cmds, poses = unicycle(route, start, min_turn_radius_m=radius)
    assert follower.done
    v, w = cmds[:, 0], cmds[:, 1]
    assert np.all(np.abs(w) <= np.abs(v) / radius + 1e-12)
    assert np.all((v != 0) | (w == 0))                        # never turns on the spot
    # The driven path's curvature, from the integrated poses: |dtheta / ds| <= 1 / radius.
    ds = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    dth = np.abs(np.diff(poses[:, 2]))
    moving = ds > 1e-9
    assert np.all(dth[moving] <= ds[moving] / radius + 1e-12)
    assert np.all(dth[~moving] == 0)


def test_minimum_radius_arc_is_driven_to_its_end():
    follower, (x, y, th), _, poses = unicycle([Drive(quarter_circle(1.0, lead_in=0.4))], (-0.4, 0.0, 0.0),
                                              min_turn_radius_m=0.8)
    assert math.hypot(x - 1.0, y - 1.0) < END_TOLERANCE + 0.01
    # Close to the arc of radius 1 about (0, 1) once on it.
    on_arc = poses[(poses[:, 0] > 0.1) & (poses[:, 1] < 0.9)]
    assert np.max(np.abs(np.hypot(on_arc[:, 0], on_arc[:, 1] - 1.0) - 1.0)) < 0.03
