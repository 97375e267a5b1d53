"""Metrics of a parking run (Section 3.3 and Table 1 of the paper).

Each field of :class:`Metrics` is a quantity of :mod:`parking.quantities`,
which gives its unit and definition; the record's columns and the command
line's keys are these names.

* TD, travelled distance. Four readings, because the paper's is ambiguous:
  the length of the path the robot drove (``driven_cm``), the same path measured
  with the Manhattan metric (``driven_manhattan_cm``, "TD ... measured using
  Manhattan distance"), Eq. 10 taken literally on the driven path (``f_d_driven_m``),
  and Eq. 10 on the planned, smoothed path the robot was given (``f_d_path_m``),
  the "static index ... of the optimal path" and "distance on a path" of
  Sections 3.3 and 4, which Table 1's TD is compared with
  (:mod:`parking.studies.table1`).
* Eq. 10, F_D = sum over k of D_k, with D_k the distance of the k-th position
  from the start. The positions are taken one grid cell apart along the
  driven path, the steps of the A* path the paper evaluates it on; F_D is in
  metres. The cell is the lot camera's pixel: the paper's Eq. 8 scale
  (0.01075269 m) for the paper's lot, the lot's own ``camera.m_per_px`` for
  any other (so a lot seen at another scale sums over its own grid's steps).
* Eq. 11, F_t = sum over k of D_k / V_k, with V_k the robot's average speed
  from the start to the k-th position (distance driven over time taken); F_t
  is in seconds. The k = 0 term (0 / 0) is left out.
* TT, travel time (minutes of simulated time); PGT, path generation time (the
  CPU time of A* plus smoothing, in milliseconds).
* The mechanical energy the wheels delivered, from the simulated forces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from parking.geometry import wrap_angle
from parking.lot.gridmap import PAPER_M_PER_PX

TRAJECTORY_COLUMNS = ("t_s", "x_m", "y_m", "theta_rad", "v_m_s", "omega_rad_s", "error_to_goal_m", "segment")


@dataclass(frozen=True)
class Metrics:
    driven_cm: float
    driven_manhattan_cm: float
    f_d_driven_m: float
    f_t_s: float
    tt_min: float
    pgt_ms: float
    energy_j: float
    braking_j: float
    final_position_error_m: float
    final_heading_error_deg: float
    contacts: int                # touches of a wall or a parked car
    line_crossings: int
    f_d_path_m: float = math.nan # Eq. 10 on the planned, smoothed path (m); NaN when there was none


def path_length_m(xy: np.ndarray) -> float:
    d = np.diff(np.asarray(xy, dtype=float), axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum()) if len(d) else 0.0


def manhattan_length_m(xy: np.ndarray) -> float:
    d = np.diff(np.asarray(xy, dtype=float), axis=0)
    return float(np.abs(d).sum()) if len(d) else 0.0


def eq10_eq11(t_s: np.ndarray, xy: np.ndarray, step_m: float = PAPER_M_PER_PX) -> tuple[float, float]:
    """(F_D in m, F_t in s) of Eq. 10 and 11 over positions ``step_m`` apart along the driven path."""
    t_s, xy = np.asarray(t_s, dtype=float), np.asarray(xy, dtype=float)
    if not (step_m > 0):
        raise ValueError(f"step_m must be > 0; got {step_m}")
    if len(xy) < 2:
        return 0.0, 0.0
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(xy, axis=0).T))]
    s_k = np.arange(1, int(s[-1] / step_m) + 1) * step_m
    if len(s_k) == 0:
        return 0.0, 0.0
    # Arc length never falls, and stays flat while the robot stands or turns on the spot: a position
    # is reached between the last row before it and the first row at or past it, so a pause before
    # it counts in the time it took.
    j = np.searchsorted(s, s_k, side="left")
    i = j - 1
    frac = (s_k - s[i]) / (s[j] - s[i])
    x_k = xy[i, 0] + frac * (xy[j, 0] - xy[i, 0])
    y_k = xy[i, 1] + frac * (xy[j, 1] - xy[i, 1])
    t_k = t_s[i] + frac * (t_s[j] - t_s[i]) - t_s[0]
    d_k = np.hypot(x_k - xy[0, 0], y_k - xy[0, 1])
    v_k = s_k / t_k
    return float(d_k.sum()), float((d_k / v_k).sum())


def eq10_path(xy: np.ndarray, step_m: float = PAPER_M_PER_PX) -> float:
    """F_D (m) of Eq. 10 over positions ``step_m`` apart along a path (a polyline, no times needed)."""
    xy = np.asarray(xy, dtype=float)
    return eq10_eq11(np.arange(len(xy), dtype=float), xy, step_m)[0]


def heading_error_deg(theta_rad: float, target_rad: float) -> float:
    return abs(math.degrees(wrap_angle(theta_rad - target_rad)))


def compute(trajectory: pd.DataFrame, target, pgt_s: float, energy_j: float, braking_j: float,
            contacts: int, line_crossings: int, step_m: float = PAPER_M_PER_PX, path_xy=None) -> Metrics:
    """The metrics of one run from its trajectory and what the world counted.

    ``path_xy`` is the planned, smoothed path the robot was given (its first
    segment); ``f_d_path_m`` is Eq. 10 on it (NaN without one).
    ``step_m`` is Eq. 10-11's step, the grid cell of the lot's camera (the
    mission passes ``lot.camera.m_per_px``; the default is the paper's Eq. 8 scale).
    """
    xy = trajectory[["x_m", "y_m"]].to_numpy()
    t = trajectory["t_s"].to_numpy()
    f_d_driven_m, f_t_s = eq10_eq11(t, xy, step_m)
    last = trajectory.iloc[-1]
    return Metrics(
        driven_cm=100 * path_length_m(xy),
        driven_manhattan_cm=100 * manhattan_length_m(xy),
        f_d_driven_m=f_d_driven_m,
        f_t_s=f_t_s,
        tt_min=float(t[-1] - t[0]) / 60,
        pgt_ms=1e3 * pgt_s,
        energy_j=energy_j,
        braking_j=braking_j,
        final_position_error_m=math.hypot(last.x_m - target.x_m, last.y_m - target.y_m),
        final_heading_error_deg=heading_error_deg(last.theta_rad, target.heading_rad),
        contacts=contacts,
        line_crossings=line_crossings,
        f_d_path_m=eq10_path(path_xy, step_m) if path_xy is not None else math.nan,
    )


def curvature_per_m(xy: np.ndarray) -> np.ndarray:
    """Turning angle per metre at each interior vertex of a polyline (rad/m): |delta heading| / mean segment length."""
    xy = np.asarray(xy, dtype=float)
    d = np.diff(xy, axis=0)
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length > 1e-12
    d, length = d[keep], length[keep]
    if len(d) < 2:
        return np.zeros(0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    turn = np.abs(np.angle(np.exp(1j * np.diff(heading))))
    return turn / ((length[1:] + length[:-1]) / 2)
