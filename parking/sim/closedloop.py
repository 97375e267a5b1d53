"""The closed loop of Section 3.2: sense, control, actuate, step the physics, until the route is done.

The controller (:mod:`parking.sim.control`) runs at its own fixed rate, a whole
number of physics steps. On top of it sit two things the paper's robot does
not have, both off by default in the paper's runs except the first:

* the sonar hold (:class:`parking.config.SafetyConfig`): an echo closer than
  the braking distance plus a margin holds the robot; an echo that stays for
  ``hold_s`` ends the leg with an emergency stop;
* wheel-speed noise: relative Gaussian noise on each wheel's command, fresh
  at every control step (``MissionConfig.wheel_speed_sigma``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from parking.config import MissionConfig
from parking.sim.control import Follower
from parking.sim.robot import wheel_speeds
from parking.sim.route import Drive
from parking.lot.model import Pose
from parking.sim.sensors import PoseSensor, SonarRing
from parking.sim.world import World


@dataclass
class Leg:
    """What one stretch of driving recorded: rows of :data:`parking.mission.metrics.TRAJECTORY_COLUMNS`."""

    rows: list
    done: bool
    emergency_stop: str
    wall_s: float


def drive_route(world: World, follower: Follower, sensor: PoseSensor, config: MissionConfig, target: Pose,
                rng: np.random.Generator, sonar: SonarRing | None) -> Leg:
    """Step the world under the follower until the route is done and the robot rests, or the sonar stops it."""
    robot = world.robot
    dt = config.sim.dt_s
    # The controller's period, a whole number of physics steps (at least one).
    every = max(1, round(1.0 / (config.control.rate_hz * dt)))
    control_dt = every * dt
    max_steps = int(math.ceil(config.sim.max_time_s / dt))
    safety, wheel_sigma = config.safety, config.wheel_speed_sigma
    tx, ty = target.x_m, target.y_m
    rows = []
    append = rows.append
    settle = 0
    left = right = 0.0
    stop = ""
    blocked_since = None
    # Read once per step: the robot's state (which World.step reuses for the wheels) and what only
    # changes when the follower is asked for a command.
    robot_state, world_step, command, measure = robot.state, world.step, follower.command, sensor.measure
    cos, sin, hypot = math.cos, math.sin, math.hypot
    done = follower.done
    index = follower.index
    brake2, margin, cone = 2 * safety.brake_decel_m_s2, safety.margin_m, safety.cone_deg
    may_turn_on_spot = not config.manoeuvre.min_turn_radius_m > 0
    t_wall = time.perf_counter()
    for step in range(max_steps):
        state = robot_state()
        x, y, theta, vx, vy, omega = state
        v = vx * cos(theta) + vy * sin(theta)
        append((world.time_s, x, y, theta, v, omega, hypot(x - tx, y - ty), index))
        if done or stop:
            # Let the wheels come to rest before the leg ends.
            if abs(v) < 1e-3 and abs(omega) < 1e-3:
                settle += 1
                if settle >= 3:
                    break
        if step % every == 0:
            if stop:
                v_cmd = omega_cmd = 0.0
            else:
                v_cmd, omega_cmd = command(measure(x, y, theta), control_dt)
                done, index = follower.done, follower.index
                if sonar is not None and abs(v_cmd) > 1e-9:
                    speed = max(abs(v), abs(v_cmd))
                    reach = speed * speed / brake2 + margin
                    direction = 1 if v_cmd > 0 else -1
                    echo = sonar.echo_within(direction, cone, reach, (x, y, theta))
                    if echo is not None:
                        # Hold: no travel towards the echo; a robot that may turn on the spot keeps turning.
                        v_cmd = 0.0
                        if not may_turn_on_spot:
                            omega_cmd = 0.0
                        if blocked_since is None:
                            blocked_since = world.time_s
                        elif world.time_s - blocked_since >= safety.hold_s:
                            stop = (f"sonar: obstacle {echo:.3f} m {'ahead' if direction > 0 else 'behind'} "
                                    f"at ({x:.2f}, {y:.2f}) m, t = {world.time_s:.2f} s")
                            omega_cmd = 0.0
                    else:
                        blocked_since = None
            left, right = wheel_speeds(v_cmd, omega_cmd, config.robot)
            if wheel_sigma > 0:
                noise = rng.standard_normal(2)
                left *= 1.0 + wheel_sigma * noise[0]
                right *= 1.0 + wheel_sigma * noise[1]
        world_step(left, right, state)
    return Leg(rows, follower.done, stop, time.perf_counter() - t_wall)


def back_out(world: World, run, config: MissionConfig, seed) -> None:
    """After an emergency stop inside a manoeuvre, drive back out the way the robot came in.

    The robot retraces the positions it drove since the segment it was stopped
    in began (``run`` is the :class:`parking.mission.scenario.ParkingRun` that stopped),
    in the other direction, which brings it back to where that segment started
    (in the aisle), a path already known to be free.
    """
    traj = run.trajectory
    segment = run.manoeuvre.segments[run.stopped_in_segment - 1] if run.stopped_in_segment >= 1 else None
    if not isinstance(segment, Drive):
        return
    stretch = traj[traj.segment == run.stopped_in_segment][["x_m", "y_m"]].to_numpy()[::-1]
    keep = np.r_[True, np.hypot(*np.diff(stretch, axis=0).T) > 1e-4] if len(stretch) > 1 else np.array([True])
    stretch = stretch[keep]
    if len(stretch) < 2:
        return
    follower = Follower([Drive(stretch, -segment.direction, name="back out")], config.control,
                        config.manoeuvre.min_turn_radius_m)
    sensor = PoseSensor(world.robot, config.gps_sigma_m, config.gyro_sigma_rad, seed)
    drive_route(world, follower, sensor, config, run.manoeuvre.target, np.random.default_rng(seed), None)
