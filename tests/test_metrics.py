"""Tests for parking.mission.metrics: TD, Eq. 10 and 11, heading error, and the Metrics record.

References are hand computations and closed forms: on a straight line driven
at constant speed v, the k-th position h k along the path is D_k = k h from
the start and was reached at t_k = k h / v, so F_D = n (n + 1) h / 2 and
F_t = sum D_k / V_k = sum k h / v.
"""

import math

import numpy as np
import pandas as pd
import pytest

from parking.lot.gridmap import PAPER_M_PER_PX
from parking.mission.metrics import TRAJECTORY_COLUMNS, compute, eq10_eq11, heading_error_deg, manhattan_length_m, path_length_m
from parking.lot.model import Pose

DT = 1 / 60


# --------------------------------------------------------------------------- lengths


@pytest.mark.parametrize("points, euclid, manhattan", [
    ([(0, 0), (3, 4)], 5.0, 7.0),
    ([(0, 0), (1, 0), (1, 2)], 3.0, 3.0),
    ([(1, 1), (0, 0), (1, 1)], 2 * math.sqrt(2), 4.0),          # out and back
    ([(0, 0), (-2, 0), (-2, -2), (0, -2), (0, 0)], 8.0, 8.0),   # a closed square
    ([(0.5, 0.5), (0.5, 0.5)], 0.0, 0.0),
    ([(2, 3)], 0.0, 0.0),
])
def test_path_lengths_by_hand(points, euclid, manhattan):
    xy = np.array(points, dtype=float)
    assert path_length_m(xy) == pytest.approx(euclid, abs=1e-12)
    assert manhattan_length_m(xy) == pytest.approx(manhattan, abs=1e-12)


def test_manhattan_is_never_shorter_and_at_most_sqrt2_longer():
    rng = np.random.default_rng(5)
    xy = np.cumsum(rng.normal(size=(200, 2)), axis=0)
    e, m = path_length_m(xy), manhattan_length_m(xy)
    assert e <= m <= math.sqrt(2) * e
    # An independent loop over the segments.
    assert e == pytest.approx(sum(math.dist(a, b) for a, b in zip(xy[:-1], xy[1:])), rel=1e-12)


# --------------------------------------------------------------------------- Eq. 10 and 11


def straight_run(length_m, v, heading=0.3, start=(0.4, -0.2), dt=DT):
    """Positions every dt along a straight line at speed v, ending exactly at length_m."""
    t = np.arange(0, length_m / v, dt)
    t = np.r_[t, length_m / v]
    s = v * t
    xy = np.column_stack([start[0] + s * math.cos(heading), start[1] + s * math.sin(heading)])
    return t, xy


@pytest.mark.parametrize("length, v, h", [(1.02, 0.4, 0.05), (1.005, 0.2, PAPER_M_PER_PX), (2.337, 0.75, 0.1)])
def test_eq10_eq11_straight_line_closed_form(length, v, h):
    t, xy = straight_run(length, v)
    n = math.floor(length / h)
    assert 0.05 < length / h - n < 0.95                  # well away from a sample on the last point
    f_d_driven_m, f_t_s = eq10_eq11(t, xy, step_m=h)
    assert f_d_driven_m == pytest.approx(n * (n + 1) * h / 2, rel=1e-9)
    assert f_t_s == pytest.approx(sum(k * h / v for k in range(1, n + 1)), rel=1e-9)
    assert f_t_s == pytest.approx(f_d_driven_m / v, rel=1e-9)


def test_eq10_eq11_default_step_is_the_paper_pixel():
    t, xy = straight_run(1.005, 0.2)
    assert eq10_eq11(t, xy) == eq10_eq11(t, xy, step_m=0.01075269)


def test_eq10_eq11_time_offset_does_not_matter():
    t, xy = straight_run(1.02, 0.4)
    assert eq10_eq11(t + 17.0, xy, step_m=0.05) == pytest.approx(eq10_eq11(t, xy, step_m=0.05), rel=1e-9)


def test_eq10_counts_distance_from_the_start_not_along_the_path():
    # Out 0.5 m east and 0.5 m back at 0.25 m/s; samples every 0.1 m of path, D_k the straight distance.
    v, h = 0.25, 0.1
    t = np.arange(0, 4.0 + 1e-12, DT)
    s = v * t
    x = np.where(s <= 0.5, s, 1.0 - s)
    f_d_driven_m, f_t_s = eq10_eq11(t, np.column_stack([x, np.zeros_like(x)]), step_m=h)
    d = [0.1, 0.2, 0.3, 0.4, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0]     # by hand
    assert f_d_driven_m == pytest.approx(sum(d), abs=1e-9)
    # V_k is the mean speed, 0.25 m/s all the way: F_t = sum D_k / 0.25.
    assert f_t_s == pytest.approx(sum(d) / v, abs=1e-9)


def run_with_pause(pause_at_m, pause_s, length_m=1.02, v=0.4, dt=DT):
    """Straight east at v, standing still (turning on the spot) for pause_s at pause_at_m."""
    before = np.arange(0, int(pause_at_m / v / dt) + 1) * dt
    reached = pause_at_m / v
    standing = reached + np.arange(0, int(round(pause_s / dt)) + 1) * dt
    after = reached + pause_s + np.arange(1, int((length_m - pause_at_m) / v / dt) + 1) * dt
    t = np.r_[before, standing, after]
    x = np.r_[v * before, np.full(len(standing), pause_at_m), pause_at_m + v * (after - reached - pause_s)]
    return t, np.column_stack([x, np.zeros_like(x)])


def pause_reference(xy, pause_at_m, pause_s, v, h):
    """F_D and F_t by hand: sample k, at s = k h, was reached at k h / v, plus the pause if beyond it."""
    n = math.floor(xy[-1, 0] / h + 1e-9)
    s = np.arange(1, n + 1) * h
    t = s / v + np.where(s > pause_at_m, pause_s, 0.0)
    return s.sum(), float(np.sum(s / (s / t)))


def test_standing_still_does_not_change_f_d():
    h, v = 0.05, 0.4
    t0, xy0 = straight_run(1.02, v, heading=0.0, start=(0.0, 0.0))
    t, xy = run_with_pause(0.5, 2.0)
    assert np.sum(np.diff(xy[:, 0]) == 0) >= 100              # really standing still for a while
    f_d0, f_t0 = eq10_eq11(t0, xy0, step_m=h)
    f_d_driven_m, f_t_s = eq10_eq11(t, xy, step_m=h)
    assert f_d_driven_m == pytest.approx(f_d0, rel=1e-9)
    # Sample 0.5 m is reached as the pause begins: the ten samples beyond it are 2 s later.
    ref_d, ref_t = pause_reference(xy, 0.5, 2.0, v, h)
    assert f_d_driven_m == pytest.approx(ref_d, rel=1e-9)
    assert f_t_s == pytest.approx(ref_t, rel=1e-9)
    assert f_t_s - f_t0 == pytest.approx(10 * 2.0, rel=1e-9)


def test_f_t_of_a_sample_just_after_standing_still():
    # The pause at 0.548 m; the next step reaches 0.5547 m, so the sample at 0.55 m lies in between.
    h, v = 0.05, 0.4
    t, xy = run_with_pause(0.548, 2.0)
    _, f_t_s = eq10_eq11(t, xy, step_m=h)
    _, ref_t = pause_reference(xy, 0.548, 2.0, v, h)
    assert f_t_s == pytest.approx(ref_t, rel=1e-6)


def test_eq10_eq11_degenerate_inputs():
    assert eq10_eq11(np.array([0.0]), np.array([[1.0, 2.0]])) == (0.0, 0.0)
    assert eq10_eq11(np.array([0.0, 1.0]), np.array([[0.0, 0.0], [0.005, 0.0]])) == (0.0, 0.0)  # < one pixel
    for bad in (0.0, -0.01, math.nan):
        with pytest.raises(ValueError, match="step_m"):
            eq10_eq11(np.array([0.0, 1.0]), np.array([[0.0, 0.0], [1.0, 0.0]]), step_m=bad)


# --------------------------------------------------------------------------- headings


@pytest.mark.parametrize("theta_deg, target_deg, expected", [
    (359, 1, 2), (1, 359, 2), (180, 0, 180), (-170, 170, 20), (730, 0, 10), (0, -725, 5), (45, 45, 0),
    (90, -90, 180), (-90, 0, 90),
])
def test_heading_error_wraps(theta_deg, target_deg, expected):
    assert heading_error_deg(math.radians(theta_deg), math.radians(target_deg)) == pytest.approx(expected, abs=1e-9)


# --------------------------------------------------------------------------- the record


def test_compute_on_a_hand_made_trajectory():
    # Straight east from (0, 0) at 0.5 m/s for 2 s, ending 3 cm short of the target and 2 degrees off.
    t = np.arange(0, 121) * DT
    x = 0.5 * t
    rows = {"t_s": t, "x_m": x, "y_m": np.zeros_like(t), "theta_rad": np.full_like(t, math.radians(2.0)),
            "v_m_s": np.full_like(t, 0.5), "omega_rad_s": np.zeros_like(t), "error_to_goal_m": 1.03 - x,
            "segment": np.zeros(len(t), dtype=int)}
    trajectory = pd.DataFrame(rows, columns=list(TRAJECTORY_COLUMNS))
    m = compute(trajectory, Pose(1.03, 0.0, 0.0), pgt_s=0.0125, energy_j=1.5, braking_j=0.25,
                contacts=2, line_crossings=3)
    assert m.driven_cm == pytest.approx(100.0, rel=1e-9)
    assert m.driven_manhattan_cm == pytest.approx(100.0, rel=1e-9)
    assert m.tt_min == pytest.approx(2.0 / 60, rel=1e-12)
    assert m.pgt_ms == pytest.approx(12.5)
    assert m.final_position_error_m == pytest.approx(0.03, abs=1e-12)
    assert m.final_heading_error_deg == pytest.approx(2.0, abs=1e-9)
    n = math.floor(1.0 / PAPER_M_PER_PX)
    assert m.f_d_driven_m == pytest.approx(n * (n + 1) * PAPER_M_PER_PX / 2, rel=1e-9)
    assert m.f_t_s == pytest.approx(m.f_d_driven_m / 0.5, rel=1e-9)
    assert (m.energy_j, m.braking_j, m.contacts, m.line_crossings) == (1.5, 0.25, 2, 3)


def test_trajectory_columns():
    assert TRAJECTORY_COLUMNS == ("t_s", "x_m", "y_m", "theta_rad", "v_m_s", "omega_rad_s", "error_to_goal_m", "segment")


def test_eq10_on_a_planned_path_by_hand():
    from parking.mission.metrics import eq10_path
    # An L: 1 m east, 1 m north; positions 0.5 m apart at (0.5, 0), (1, 0), (1, 0.5), (1, 1).
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert eq10_path(xy, step_m=0.5) == pytest.approx(0.5 + 1.0 + math.sqrt(1.25) + math.sqrt(2.0))
    assert eq10_path(xy[:1], step_m=0.5) == 0.0
