"""PID control and a path follower: pose in, body speed and turn rate out (Section 3.2).

The paper drives the Pioneer along the smoothed A* path "controlled by a PID
controller". This module knows nothing of pymunk: it turns a measured pose
into a command (v, omega), which :func:`parking.sim.robot.wheel_speeds` turns into
wheel speeds.

A route is a list of segments (:mod:`parking.sim.route`): :class:`Drive` follows
a polyline forward or in reverse, :class:`Turn` turns on the spot.

Two loops act on a :class:`Drive`. The heading loop is a PID on the angle
between the robot's direction of travel and a look-ahead point on the
polyline, which it turns into a turn rate. The polyline is extended past its
end along its last direction, so close to the end the look-ahead point stays
ahead and the heading stays well defined. The speed loop is a PID on the
distance still to go along the polyline, which it turns into a speed capped
at the cruise speed. The robot slows as the heading error grows, and turns
on the spot when the error exceeds 90 degrees. With a minimum turning radius
the turn rate is capped at ``|v| / radius``, and the robot never turns on the
spot.
"""

from __future__ import annotations

import math
import numpy as np

from parking.config import ControlConfig, PIDGains
from parking.geometry import wrap_angle
from parking.sim.route import Drive, Turn, resample


class PID:
    """A discrete PID controller: error in, output out, with an anti-windup clamp and output limit."""

    def __init__(self, gains: PIDGains, output_limit: float = math.inf):
        self.gains, self.output_limit = gains, output_limit
        self.reset()

    def reset(self) -> None:
        self.integral = 0.0
        self._last_error: float | None = None

    def update(self, error: float, dt_s: float) -> float:
        g = self.gains
        # min(max(value, -limit), limit), as comparisons (the same values, fewer calls).
        limit = g.integral_limit
        integral = self.integral + error * dt_s
        if -limit > integral:
            integral = -limit
        if limit < integral:
            integral = limit
        self.integral = integral
        last = self._last_error
        derivative = 0.0 if last is None else (error - last) / dt_s
        self._last_error = error
        out = g.kp * error + g.ki * integral + g.kd * derivative
        limit = self.output_limit
        if -limit > out:
            out = -limit
        if limit < out:
            out = limit
        return out


class _Track:
    """A polyline with arc length and a forward-only projection for the follower."""

    def __init__(self, points: np.ndarray, spacing_m: float = 0.02):
        pts = resample(points, spacing_m)
        self.x, self.y = pts[:, 0].tolist(), pts[:, 1].tolist()
        self.s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(pts, axis=0).T))].tolist()
        self.length_m = self.s[-1]
        dx, dy = pts[-1] - pts[-2]
        norm = math.hypot(dx, dy)
        self.end_dir = (dx / norm, dy / norm)
        self.index = 0  # segment the robot was last projected on
        # Each segment's direction vector, its squared length and its length, computed once
        # (elementwise, as project computed them on every call: the same values).
        d = np.diff(pts, axis=0)
        seg2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        self._bx, self._by, self._seg2 = d[:, 0].tolist(), d[:, 1].tolist(), seg2.tolist()
        self._seg = np.sqrt(seg2).tolist()

    def project(self, x: float, y: float, window: int = 6) -> float:
        """Arc length of the point on the polyline nearest (x, y), searching forward from the last one.

        The robot moves less than a point spacing per step, so a few segments
        ahead of the last projection suffice. Past the last point the polyline
        continues along its final direction, so the value can exceed the
        length (the robot has overshot).
        """
        xs, ys, ss, bxs, bys, seg2s = self.x, self.y, self.s, self._bx, self._by, self._seg2
        last = len(xs) - 1
        best_d2, best_s, best_i = math.inf, 0.0, self.index
        for i in range(self.index, min(self.index + window, last)):
            ax, ay = xs[i], ys[i]
            bx, by = bxs[i], bys[i]
            u = ((x - ax) * bx + (y - ay) * by) / seg2s[i]
            if u < 0.0:
                u = 0.0
            elif u > 1.0 and i != last - 1:
                u = 1.0
            px, py = ax + u * bx - x, ay + u * by - y
            d2 = px * px + py * py
            if d2 < best_d2:
                best_d2, best_i = d2, i
                best_s = ss[i] + u * self._seg[i]
        self.index = best_i
        return best_s

    def point_at(self, s: float) -> tuple[float, float]:
        """The point at arc length s, along the final direction beyond the end."""
        if s >= self.length_m:
            extra = s - self.length_m
            return self.x[-1] + extra * self.end_dir[0], self.y[-1] + extra * self.end_dir[1]
        ss, xs, ys = self.s, self.x, self.y
        i, last = self.index, len(ss) - 2
        while i < last and ss[i + 1] < s:
            i += 1
        seg = ss[i + 1] - ss[i]
        u = (s - ss[i]) / seg if seg > 0 else 0.0
        return xs[i] + u * (xs[i + 1] - xs[i]), ys[i] + u * (ys[i + 1] - ys[i])


class Follower:
    """Drives a route of :class:`Drive` and :class:`Turn` segments; call :meth:`command` every step."""

    def __init__(self, route, config: ControlConfig = ControlConfig(), min_turn_radius_m: float = 0.0):
        route = list(route)
        if not route:
            raise ValueError("the route has no segments")
        if not (math.isfinite(min_turn_radius_m) and min_turn_radius_m >= 0):
            raise ValueError(f"min_turn_radius_m must be a finite number >= 0; got {min_turn_radius_m}")
        if min_turn_radius_m > 0 and any(isinstance(seg, Turn) for seg in route):
            raise ValueError("a route with a minimum turning radius cannot turn on the spot")
        self.route, self.config, self.min_turn_radius_m = route, config, min_turn_radius_m
        self.heading_pid = PID(config.heading, config.max_turn_rate_rad_s)
        self.speed_pid = PID(config.speed, config.cruise_speed_m_s)
        self.index = 0
        self._track: _Track | None = None
        self._settle = 0
        self._v = 0.0           # the commanded speed, ramped at max_accel_m_s2
        self._start_segment()

    @property
    def done(self) -> bool:
        return self.index >= len(self.route)

    @property
    def segment(self):
        return None if self.done else self.route[self.index]

    def _start_segment(self) -> None:
        self.heading_pid.reset()
        self.speed_pid.reset()
        self._settle = 0
        seg = self.segment
        self._track = _Track(seg.points) if isinstance(seg, Drive) else None

    def _next(self) -> None:
        self.index += 1
        if not self.done:
            self._start_segment()

    def command(self, pose: tuple[float, float, float], dt_s: float) -> tuple[float, float]:
        """(v m/s, omega rad/s) for the measured pose; (0, 0) once the route is done."""
        if self.index >= len(self.route):
            return 0.0, 0.0
        seg, cfg = self.route[self.index], self.config
        x, y, theta = pose
        if isinstance(seg, Turn):
            error = wrap_angle(seg.heading_rad - theta)
            if abs(error) < cfg.heading_tolerance_rad:
                self._settle += 1
                if self._settle >= 3:
                    self._next()
                    return self.command(pose, dt_s)
                return 0.0, 0.0
            self._settle = 0
            omega = self.heading_pid.update(error, dt_s)
            # Never so slow that the last fraction of a degree takes seconds.
            if abs(omega) < 0.05:
                omega = math.copysign(0.05, error)
            self._v = 0.0
            return 0.0, omega

        track, sign = self._track, seg.direction
        s = track.project(x, y)
        to_go = track.length_m - s
        if abs(to_go) < cfg.position_tolerance_m:
            self._next()
            return self.command(pose, dt_s) if not self.done else (0.0, 0.0)
        tx, ty = track.point_at(s + cfg.lookahead_m)
        travel_heading = theta if sign > 0 else theta + math.pi
        error = wrap_angle(math.atan2(ty - y, tx - x) - travel_heading)
        omega = self.heading_pid.update(error, dt_s)
        cruise = cfg.manoeuvre_speed_m_s if seg.speed_m_s is None else seg.speed_m_s
        speed = min(self.speed_pid.update(to_go, dt_s), cruise)
        # Crawl rather than creep exponentially over the last centimetres; back up after an overshoot.
        speed = math.copysign(max(abs(speed), 0.02), to_go)
        if self.min_turn_radius_m == 0:
            speed *= max(0.0, math.cos(error))
        step = cfg.max_accel_m_s2 * dt_s
        v = sign * speed
        # min(max(v, last - step), last + step), as comparisons (the same values, fewer calls).
        lo, hi = self._v - step, self._v + step
        if lo > v:
            v = lo
        if hi < v:
            v = hi
        self._v = v
        if self.min_turn_radius_m > 0:
            limit = abs(v) / self.min_turn_radius_m
            omega = min(max(omega, -limit), limit)
        return v, omega
