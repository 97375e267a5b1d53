"""Tests for parking.mission.scenario: the parking runs of Table 1 and the paper's scenarios.

Each full run takes about 0.1 s; runs used by several tests are cached. The
success criteria are re-checked here from the trajectory with our own
geometry (the Pioneer's 0.455 x 0.381 m rectangle, which contains its
chamfered outline, inside the slot's rectangle) rather than trusted from
the run's own verdict.
"""

import functools
import math

import numpy as np
import pandas as pd
import pytest

import parking
from parking import LotFull, MissionConfig, SimConfig, choose_slot, park, run_scenario
from parking.mission.metrics import TRAJECTORY_COLUMNS

LOT = parking.load_lot("paper")
PAIRS = parking.table1_pairs(LOT)
ALL = tuple(range(1, 15))
HALF_LENGTH, HALF_WIDTH = 0.455 / 2, 0.381 / 2
NOISY = MissionConfig(gps_sigma_m=0.01, gyro_sigma_rad=0.01)
FINE = MissionConfig(sim=SimConfig(dt_s=1 / 120))


def others(number):
    return tuple(n for n in ALL if n != number)


@functools.lru_cache(maxsize=None)
def run(number, way, config=MissionConfig(), seed=0):
    return park(LOT, number, way, occupied=others(number), seed=seed, config=config)


def final_pose(r):
    last = r.trajectory.iloc[-1]
    return float(last.x_m), float(last.y_m), float(last.theta_rad)


def rectangle_corners(x, y, theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([(x + c * dx - s * dy, y + s * dx + c * dy)
                     for dx, dy in ((HALF_LENGTH, HALF_WIDTH), (-HALF_LENGTH, HALF_WIDTH),
                                    (-HALF_LENGTH, -HALF_WIDTH), (HALF_LENGTH, -HALF_WIDTH))])


def inside_box(points, polygon):
    (x0, y0), (x1, y1) = np.min(polygon, axis=0), np.max(polygon, axis=0)
    return bool(np.all((points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0) & (points[:, 1] <= y1)))


def angle_error_deg(a, b):
    d = (a - b) % (2 * math.pi)
    return math.degrees(min(d, 2 * math.pi - d))


# --------------------------------------------------------------------------- Table 1


def test_table1_pairs_are_the_paper_rows():
    assert len(PAIRS) == 22
    assert PAIRS[:2] == [(1, "forward"), (1, "backward")]
    assert [p for p in PAIRS if p[0] in (5, 6, 7, 8, 9, 10)] == [(n, "parallel") for n in range(5, 11)]


@pytest.mark.parametrize("number, way", PAIRS)
def test_every_table1_pair_parks_from_the_entrance_in_a_full_lot(number, way):
    r = run(number, way)
    assert r.success, r.failure
    assert r.failure == ""
    assert (r.slot, r.way, r.occupied) == (number, way, others(number))
    assert r.contacts == [] and r.metrics.contacts == 0
    # The run started at the entrance.
    first = r.trajectory.iloc[0]
    assert (first.x_m, first.y_m, first.theta_rad) == pytest.approx(LOT.start_pose.as_tuple(), abs=1e-9)
    # Our own check of where it ended.
    slot = LOT.slot(number)
    x, y, theta = final_pose(r)
    (x0, y0), (x1, y1) = slot.polygon_m.min(axis=0), slot.polygon_m.max(axis=0)
    assert math.hypot(x - (x0 + x1) / 2, y - (y0 + y1) / 2) <= 0.05
    target = slot.poses[way]
    assert angle_error_deg(theta, target.heading_rad) <= 5.0
    assert inside_box(rectangle_corners(x, y, theta), slot.polygon_m)
    assert inside_box(parking.footprint_world((x, y, theta)), slot.polygon_m)
    # And it stopped there: the last rows are at rest.
    tail = r.trajectory.iloc[-3:]
    assert np.all(np.abs(tail.v_m_s) < 1e-3) and np.all(np.abs(tail.omega_rad_s) < 1e-3)


def test_parking_order_follows_the_slot_numbers_within_each_group():
    # The lot is laid out so that travelled distance grows with the number inside each group.
    td = {(n, s): run(n, s).metrics.driven_cm for n, s in PAIRS}
    for group in ((1, 2, 3, 4), (5, 6, 7), (8, 9, 10), (11, 12, 13, 14)):
        way = "parallel" if group[0] in range(5, 11) else "forward"
        values = [td[(n, way)] for n in group]
        assert values == sorted(values), f"group {group}: {values}"


# --------------------------------------------------------------------------- scenarios


@pytest.mark.parametrize("free, chosen", [((1, 5, 10), 1), ((11, 12, 13), 11), ((10, 5), 5), ((14,), 14)])
def test_scenarios_choose_the_lowest_free_slot_and_park(free, chosen):
    result = run_scenario(LOT, free=list(free))
    assert result.free == tuple(sorted(free))
    assert {n for n, taken in result.readings.items() if not taken} == set(free)
    assert result.slot == chosen
    assert result.way == ("parallel" if 5 <= chosen <= 10 else "forward")
    assert result.run is not None and result.run.success, result.run.failure
    assert result.run.slot == chosen
    assert set(result.run.occupied) == set(ALL) - set(free)


def test_scenario_preference_backward():
    result = run_scenario(LOT, free=[3, 4], way="backward")
    assert (result.slot, result.way) == (3, "backward")
    assert result.run.success


def test_full_lot_gives_no_slot_and_no_run():
    result = run_scenario(LOT, free=[])
    assert result.slot is None and result.way is None and result.run is None
    assert result.readings == {n: True for n in ALL}


def test_scenario_with_an_unknown_free_slot_raises():
    with pytest.raises(ValueError, match="15"):
        run_scenario(LOT, free=[15])


# --------------------------------------------------------------------------- choose_slot


@pytest.mark.parametrize("readings, way, expected", [
    ({1: True, 2: False, 5: False}, "forward", (2, "forward")),
    ({1: True, 2: False, 5: False}, "backward", (2, "backward")),
    ({**{n: True for n in ALL}, 5: False, 11: False}, "forward", (5, "parallel")),
    ({**{n: True for n in ALL}, 14: False}, "backward", (14, "backward")),
    ({n: False for n in ALL}, "forward", (1, "forward")),
    ({12: False, 9: True, 3: False}, "forward", (3, "forward")),        # the order of the dict does not matter
])
def test_choose_slot_by_hand(readings, way, expected):
    assert choose_slot(LOT, readings, way) == expected


def test_choose_slot_full_and_bad_preference():
    with pytest.raises(LotFull, match="full"):
        choose_slot(LOT, {n: True for n in ALL})
    with pytest.raises(LotFull):
        choose_slot(LOT, {})
    with pytest.raises(ValueError, match="way"):
        choose_slot(LOT, {1: False}, way="parallel")


# --------------------------------------------------------------------------- park() errors


def test_park_in_an_occupied_slot_raises():
    with pytest.raises(ValueError, match="slot 3 is occupied"):
        park(LOT, 3, "forward", occupied=(1, 3, 7))


@pytest.mark.parametrize("number", [0, 15, -1, "3", 2.0, None])
def test_park_in_a_slot_that_does_not_exist_raises(number):
    with pytest.raises(ValueError, match=r"slot .* 1 to 14"):
        park(LOT, number, "forward")


@pytest.mark.parametrize("number, way, words", [(5, "forward", ["slot 5", "parallel"]),
                                                  (2, "parallel", ["slot 2", "perpendicular"]),
                                                  (2, "diagonal", ["diagonal"])])
def test_park_with_a_style_the_slot_does_not_allow_raises(number, way, words):
    with pytest.raises(ValueError) as info:
        park(LOT, number, way)
    assert all(w in str(info.value) for w in words)


def test_park_with_unknown_occupied_slots_raises():
    with pytest.raises(ValueError, match=r"occupied: slot 20 is not in lot"):
        park(LOT, 1, "forward", occupied=(20,))


# --------------------------------------------------------------------------- time step


@pytest.mark.parametrize("number, way", [(1, "forward"), (8, "parallel"), (14, "backward")])
def test_halving_the_time_step_changes_nothing_material(number, way):
    coarse, fine = run(number, way), run(number, way, FINE)
    assert coarse.success and fine.success, (coarse.failure, fine.failure)
    assert np.diff(fine.trajectory.t_s.to_numpy()) == pytest.approx(1 / 120)
    (xa, ya, _), (xb, yb, _) = final_pose(coarse), final_pose(fine)
    assert math.hypot(xa - xb, ya - yb) <= 0.01
    assert fine.metrics.driven_cm == pytest.approx(coarse.metrics.driven_cm, rel=0.01)


# --------------------------------------------------------------------------- noise


def test_noisy_run_is_deterministic_for_a_seed():
    a = run(1, "forward", NOISY, seed=0)
    b = park(LOT, 1, "forward", occupied=others(1), seed=0, config=NOISY)
    pd.testing.assert_frame_equal(a.trajectory, b.trajectory, check_exact=True)
    c = run(1, "forward", NOISY, seed=1)
    assert len(c.trajectory) != len(a.trajectory) or not np.array_equal(
        c.trajectory[["x_m", "y_m"]].to_numpy(), a.trajectory[["x_m", "y_m"]].to_numpy())


def test_noisy_run_still_parks():
    for seed in (0, 1):
        r = run(1, "forward", NOISY, seed=seed)
        assert r.success, r.failure
        assert r.seed == seed


def test_noise_free_runs_do_not_depend_on_the_seed():
    a, b = run(2, "backward"), run(2, "backward", seed=5)
    pd.testing.assert_frame_equal(a.trajectory, b.trajectory, check_exact=True)


def test_noise_changes_the_trajectory():
    clean, noisy = run(1, "forward"), run(1, "forward", NOISY)
    assert len(clean.trajectory) != len(noisy.trajectory) or not np.array_equal(
        clean.trajectory.x_m.to_numpy(), noisy.trajectory.x_m.to_numpy())


# --------------------------------------------------------------------------- the trajectory


@pytest.mark.parametrize("number, way", [(1, "forward"), (6, "parallel"), (13, "backward")])
def test_trajectory_columns_time_and_travel_time(number, way):
    r = run(number, way)
    tr = r.trajectory
    assert tuple(tr.columns) == TRAJECTORY_COLUMNS
    t = tr.t_s.to_numpy()
    assert t[0] == 0.0
    assert np.all(np.diff(t) > 0)
    np.testing.assert_allclose(np.diff(t), 1 / 60, rtol=1e-6)
    assert r.metrics.tt_min == pytest.approx(t[-1] / 60, rel=1e-12)
    # The other columns against our own computations from the same rows.
    xy = tr[["x_m", "y_m"]].to_numpy()
    target = LOT.slot(number).poses[way]
    np.testing.assert_allclose(tr.error_to_goal_m, np.hypot(xy[:, 0] - target.x_m, xy[:, 1] - target.y_m), atol=1e-12)
    assert r.metrics.driven_cm == pytest.approx(100 * sum(math.dist(a, b) for a, b in zip(xy[:-1], xy[1:])), rel=1e-9)
    segments = tr.segment.to_numpy()
    assert segments[0] == 0 and np.all(np.diff(segments) >= 0)          # segments are driven in order
    assert segments[-1] == 1 + len(r.manoeuvre.segments)                 # path + manoeuvre, all done
    assert np.all(np.abs(tr.v_m_s) <= 0.4 + 1e-6)                        # never above the cruise speed
    assert r.sim_time_s == pytest.approx(t[-1], abs=1e-9)                 # the last row is the final pose
