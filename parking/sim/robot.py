"""The Pioneer 3-DX as a pymunk rigid body with two driven wheels (Section 3 of the paper).

The paper drives VREP's Pioneer 3-DX model; this is its stand-in for a 2-D
physics world. The body is one dynamic pymunk shape: the 455 x 381 mm
datasheet rectangle with its corners chamfered so that no point lies further
than the datasheet's 26.7 cm swing radius from the axle centre, about which
the robot turns (the real body's front and rear are rounded for the same
reason). The axle passes through the centre of mass.

The two wheels are commanded in angular velocity (rad/s). Each physics step,
:meth:`Robot.apply_wheels` computes the ground forces of the two wheels as
the impulses that bring the body to the velocity the wheels roll at: their
mean rim speed along the heading, their difference over the track as turn
rate, and no sideways velocity (the lateral friction of the tyres). Each
impulse is bounded by what the tyre can transmit (friction times its share of
the weight, times the step), so a robot pushing against a wall spins its
wheels rather than pushing through. Contacts with the world are then resolved
by pymunk in ``Space.step``. The work each wheel's ground force does on the
robot is accumulated: the mechanical energy the motors delivered.

Commands are clipped to the wheel speed limit and slewed at the acceleration
limit before they reach the wheels, as the Pioneer's motor controller does.

Speed: the body's state is read and written through Chipmunk's own functions
(pymunk's cffi ``lib``, pinned with pymunk 7.4.0), the calls pymunk's
properties make, without the ``Vec2d`` objects and Python wrappers around
them; the values are the same doubles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


import pymunk
from pymunk._chipmunk_cffi import lib as _cp

from parking.config import Pioneer3DX, RobotDynamics
from parking.lot.model import Pose
from parking.vehicle import footprint_m

ROBOT_COLLISION_TYPE = 1
# Chipmunk's accessors, called every step.
_get_position, _get_angle = _cp.cpBodyGetPosition, _cp.cpBodyGetAngle
_get_velocity, _get_angular_velocity = _cp.cpBodyGetVelocity, _cp.cpBodyGetAngularVelocity
_set_velocity, _set_angular_velocity = _cp.cpBodySetVelocity, _cp.cpBodySetAngularVelocity


def wheel_speeds(v_m_s: float, omega_rad_s: float, robot: Pioneer3DX = Pioneer3DX()) -> tuple[float, float]:
    """(left, right) wheel angular velocities (rad/s) for a body speed and turn rate."""
    half = robot.axle_track_m / 2
    return (v_m_s - omega_rad_s * half) / robot.wheel_radius_m, (v_m_s + omega_rad_s * half) / robot.wheel_radius_m


def circle_radius_m(left_rad_s: float, right_rad_s: float, robot: Pioneer3DX = Pioneer3DX()) -> float:
    """Radius of the circle the axle centre drives at constant wheel speeds: (track/2)(wR+wL)/(wR-wL)."""
    if right_rad_s == left_rad_s:
        return math.inf
    return robot.axle_track_m / 2 * (right_rad_s + left_rad_s) / (right_rad_s - left_rad_s)


@dataclass(slots=True)
class WheelState:
    """What the drive did in the last step and in total."""

    left_rad_s: float = 0.0            # wheel angular velocities after limits
    right_rad_s: float = 0.0
    energy_j: float = 0.0              # work the wheels' ground forces did on the robot, positive part
    braking_j: float = 0.0             # work they took out of it (the motors do not regenerate)
    slip_steps: int = 0                # steps in which a tyre force hit its friction limit


class Robot:
    """A Pioneer 3-DX in a pymunk space, driven through :meth:`apply_wheels`."""

    def __init__(self, space: pymunk.Space, pose: Pose, robot: Pioneer3DX = Pioneer3DX(),
                 dynamics: RobotDynamics = RobotDynamics()):
        self.geometry, self.dynamics = robot, dynamics
        outline = [tuple(p) for p in footprint_m(robot)]
        moment = pymunk.moment_for_poly(dynamics.mass_kg, outline)
        self.body = pymunk.Body(dynamics.mass_kg, moment)
        self.body.position = (pose.x_m, pose.y_m)
        self.body.angle = pose.heading_rad
        self.shape = pymunk.Poly(self.body, outline)
        self.shape.collision_type = ROBOT_COLLISION_TYPE
        self.shape.friction = 0.5
        self.shape.elasticity = 0.0
        space.add(self.body, self.shape)
        self.wheels = WheelState()
        self._max_w = dynamics.max_wheel_speed_m_s / robot.wheel_radius_m
        self._max_dw = dynamics.max_wheel_accel_m_s2 / robot.wheel_radius_m
        # Each tyre carries half the weight; this is the largest impulse per step it can transmit.
        self._tyre_force_n = dynamics.tyre_friction * dynamics.mass_kg * dynamics.gravity_m_s2 / 2
        # Constants read every step, kept as plain floats (pymunk's properties cross into C each time).
        self._mass, self._moment = self.body.mass, self.body.moment
        self._r, self._track = robot.wheel_radius_m, robot.axle_track_m
        self._cp_body = self.body._body   # the Chipmunk body behind self.body

    def __getstate__(self) -> dict:
        # The Chipmunk pointer does not pickle; pymunk's body does, and gives it back.
        state = self.__dict__.copy()
        del state["_cp_body"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._cp_body = self.body._body

    @property
    def pose(self) -> tuple[float, float, float]:
        b = self._cp_body
        p = _get_position(b)
        return p.x, p.y, _get_angle(b)

    def state(self) -> tuple[float, float, float, float, float, float]:
        """(x, y, heading, vx, vy, omega): the pose and the velocities, as pymunk's properties give them."""
        b = self._cp_body
        p, vel = _get_position(b), _get_velocity(b)
        return p.x, p.y, _get_angle(b), vel.x, vel.y, _get_angular_velocity(b)

    def apply_wheels(self, left_cmd_rad_s: float, right_cmd_rad_s: float, dt_s: float, state=None) -> None:
        """Limit the wheel commands, then apply the wheels' ground impulses for one step of ``dt_s``.

        ``state`` is :meth:`state`, when the caller has just read it (it is read here otherwise).
        """
        w = self.wheels
        step = self._max_dw * dt_s
        max_w = self._max_w
        # min(max(cmd, -max_w), max_w) and the slew limit, as comparisons (the same values, fewer calls).
        left = -max_w if -max_w > left_cmd_rad_s else left_cmd_rad_s
        if max_w < left:
            left = max_w
        right = -max_w if -max_w > right_cmd_rad_s else right_cmd_rad_s
        if max_w < right:
            right = max_w
        old = w.left_rad_s
        lo, hi = old - step, old + step
        left = lo if lo > left else left
        w.left_rad_s = s_left = hi if hi < left else left
        old = w.right_rad_s
        lo, hi = old - step, old + step
        right = lo if lo > right else right
        w.right_rad_s = s_right = hi if hi < right else right

        b = self._cp_body
        if state is None:
            state = self.state()
        _x, _y, theta, vx, vy, omega = state
        r, track = self._r, self._track
        s_left, s_right = r * s_left, r * s_right  # rim speeds
        c, s = math.cos(theta), math.sin(theta)
        v_long, v_lat = c * vx + s * vy, -s * vx + c * vy
        m, inertia = self._mass, self._moment
        # Impulses that make the body roll exactly as the wheels do.
        j_long = m * ((s_right + s_left) / 2 - v_long)
        h_turn = inertia * ((s_right - s_left) / track - omega)
        j_right = j_long / 2 + h_turn / track
        j_left = j_long / 2 - h_turn / track
        j_lat = -m * v_lat
        # Friction circle per tyre: its longitudinal impulse and its half of the lateral one together
        # may not exceed what friction transmits in one step; beyond that the tyre slips.
        limit = self._tyre_force_n * dt_s
        lat_left = lat_right = j_lat / 2
        total_left, total_right = math.hypot(j_left, lat_left), math.hypot(j_right, lat_right)
        if total_left > limit:
            j_left, lat_left = j_left * limit / total_left, lat_left * limit / total_left
        if total_right > limit:
            j_right, lat_right = j_right * limit / total_right, lat_right * limit / total_right
        if total_left > limit or total_right > limit:
            w.slip_steps += 1
        j_lat = lat_left + lat_right
        # Work done on the body by each wheel's ground force: impulse times the contact point's speed
        # along the heading, averaged over the step (before and after the impulse).
        v_left_before = v_long - omega * track / 2
        v_right_before = v_long + omega * track / 2
        dv_long = (j_left + j_right) / m
        domega = (j_right - j_left) * track / 2 / inertia
        v_left_after = v_left_before + dv_long - domega * track / 2
        v_right_after = v_right_before + dv_long + domega * track / 2
        work = j_left * (v_left_before + v_left_after) / 2
        if work >= 0:
            w.energy_j += work
        else:
            w.braking_j -= work
        work = j_right * (v_right_before + v_right_after) / 2
        if work >= 0:
            w.energy_j += work
        else:
            w.braking_j -= work
        # Apply the impulses; pymunk then integrates the step and resolves contacts.
        _set_velocity(b, (vx + (c * (j_left + j_right) - s * j_lat) / m,
                           vy + (s * (j_left + j_right) + c * j_lat) / m))
        _set_angular_velocity(b, omega + domega)
