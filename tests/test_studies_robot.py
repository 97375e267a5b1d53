"""The robot chapter's studies on one or two parkings, against expectations worked out independently."""

import math

import numpy as np
import pandas as pd
import pytest

import parking
from parking.sim.route import Turn
from parking.studies import robot

DEFAULT = parking.MissionConfig()
# The step response of the heading loop is the forward parking's turn on the spot at the slot's mouth: the
# earlier reading of where the forward path ends (the default path now runs into the slot, with no such turn).
MOUTH = parking.MissionConfig(manoeuvre=parking.ManoeuvreConfig(forward_path="to_mouth"))


@pytest.fixture(scope="module")
def slot1(lot):
    """Slot 1, forward, every other slot occupied, at the default configuration."""
    return robot.parkings(lot, pairs=[(1, "forward")], config=MOUTH).records[0]


def test_turn_settles_on_the_commanded_heading(slot1):
    run = slot1.run
    turn = next(s for s in run.manoeuvre.segments if isinstance(s, Turn))
    response = robot.turn_response(run)
    # The turn starts from the entry heading (the path ends along it): a quarter turn to face slot 1.
    expected_deg = math.degrees(abs(parking.wrap_angle(turn.heading_rad - run.manoeuvre.entry.heading_rad)))
    assert expected_deg == pytest.approx(90.0)
    assert abs(response.error_deg[0]) == pytest.approx(expected_deg, abs=1.0)
    # It ends within the controller's tolerance of the commanded heading, without overshoot at the default gains.
    assert abs(response.error_deg[-1]) <= math.degrees(DEFAULT.control.heading_tolerance_rad)
    assert response.overshoot_deg == 0.0
    assert response.t_s[0] == 0.0 and response.t_s[-1] > 0.0
    # Never faster than the turn-rate cap.
    assert np.abs(response.omega_rad_s).max() <= DEFAULT.control.max_turn_rate_rad_s + 1e-9


def test_overshoot_by_hand():
    def resp(err):
        err = np.asarray(err, dtype=float)
        return robot.TurnResponse(np.arange(len(err), dtype=float), err, np.zeros(len(err)), "t")

    assert resp([90, 40, -2.5, -1, 0]).overshoot_deg == 2.5
    assert resp([-90, -10, 3, 0]).overshoot_deg == 3.0
    assert resp([45, 10, 1, 0.2]).overshoot_deg == 0.0


def test_damping_ratio_by_hand():
    # v/L = 0.4 / 0.12 = 10/3; kp = 1, kd = 0: zeta = sqrt(kp L / v) / 2 = sqrt(0.3) / 2.
    assert robot.damping_ratio(1.0, 0.0, 0.4, 0.12) == pytest.approx(math.sqrt(0.3) / 2)
    # The defaults: (4 + 0.15 * 10/3) / (2 sqrt(4 * 10/3 * 1.15)) = 4.5 / (2 sqrt(46/3)).
    assert robot.damping_ratio(4.0, 0.15, 0.4, 0.12) == pytest.approx(4.5 / (2 * math.sqrt(46 / 3)))


def test_tracking_against_a_dense_twin(slot1):
    run = slot1.run
    measured = robot.tracking(run)
    tr = run.trajectory
    driven = tr[tr.segment == 0][["x_m", "y_m"]].to_numpy()
    plan = np.asarray(run.plan.smoothed_m)
    # The plan sampled every 0.1 mm along each of its segments; the nearest sample of each driven point.
    dense = np.vstack([np.linspace(a, b, max(2, int(np.hypot(*(b - a)) / 1e-4) + 1)) for a, b in zip(plan, plan[1:])])
    d = np.array([np.hypot(*(dense - p).T).min() for p in driven[::5]])
    assert d.max() <= measured["path_max_m"] + 1e-4
    assert measured["path_max_m"] >= measured["path_rms_m"] >= 0.0
    assert measured["manoeuvre_max_m"] < DEFAULT.max_position_error_m


def test_timestep_agrees_within_a_centimetre(lot, slot1):
    step = robot.timestep(lot, 1 / 120, base=[slot1])
    row = step["runs"].iloc[0]
    assert step["fine"][0].run.config.sim.dt_s == 1 / 120
    assert row["success (default)"] and row["success (fine)"]
    assert row["final position difference (mm)"] < 10.0
    summary = step["summary"].iloc[0]
    assert summary["default step (s)"] == "1/60" and summary["fine step (s)"] == "1/120"
    assert summary["succeed (fine)"] == 1


def test_car_like_radius(lot):
    subset = [(2, "forward"), (5, "parallel"), (11, "forward")]
    by_radius = robot.car_like(lot, [0.5], pairs=subset)
    assert list(by_radius) == [0.0, 0.5]
    assert all(r.success for r in by_radius[0.0]), "turning on the spot parks every one"
    assert not all(r.success for r in by_radius[0.5]), "a 0.5 m turning radius fails some"
    for r in by_radius[0.5]:
        assert not any(isinstance(s, Turn) for s in r.run.manoeuvre.segments), "a car never turns on the spot"
    tables = robot.radius_tables(by_radius)
    failed = {(r.slot, r.way) for r in by_radius[0.5] if not r.success}
    assert set(zip(tables["failures"].slot, tables["failures"]["way of parking"])) == failed
    assert list(tables["summary"].succeed) == [3, 3 - len(failed)]
    assert robot.failed_examples(by_radius[0.5], (2, "forward"))[0] in failed


def test_tuning_marks_default_and_best(lot):
    sweep = robot.tuning(lot, [(1, "forward")], [4.0], [0.0, 0.15], config=MOUTH)
    s = sweep.summary
    assert list(s["default"]) == [False, True]
    assert s["best tracking"].sum() == 1
    best = s[s["best tracking"]].iloc[0]
    assert best["worst cross-track / best"] == 1.0
    assert "turn to 90 deg: time (s)" in s.columns
    assert len(sweep.runs) == 2 and set(sweep.runs.parking) == {"1 forward"}
    # The derivative term divides the gain on the spot (omega = kp e / (1 + kd)): the turn takes longer.
    assert s["turn to 90 deg: time (s)"].iloc[1] > s["turn to 90 deg: time (s)"].iloc[0]


def test_td_correlation_by_hand():
    paper = pd.DataFrame({"slot": [1, 2, 3, 4], "way": ["forward"] * 4, "paper_td_cm": [400.0, 600.0, 800.0, 1000.0],
                          "paper_tt_min": [1.0, 2.0, 3.0, 4.0]})
    both = paper.assign(driven_cm=paper.paper_td_cm / 2, driven_manhattan_cm=[500.0, 300.0, 100.0, 50.0],
                        f_d_driven_m=paper.paper_td_cm, f_t_s=[4.0, 3.0, 2.0, 1.0], tt_min=paper.paper_tt_min / 4)
    c = robot.td_correlation(both).set_index("our reading")
    assert c.loc["distance driven (driven_cm)", "Spearman rho"] == 1.0 and c.loc["distance driven (driven_cm)", "median paper / ours"] == 2.0
    assert c.loc["distance driven, Manhattan (driven_manhattan_cm)", "Spearman rho"] == -1.0
    assert c.loc["F_D, Eq. 10 driven (f_d_driven_m)", "median paper / ours"] == 1.0
    assert c.loc["TT (tt_min)", "median paper / ours"] == 4.0 and c.loc["F_t, Eq. 11 (f_t_s)", "Spearman rho"] == -1.0


def test_scenarios(lot):
    t = robot.scenarios_table(lot, {"scenario 1": [1, 5, 10], "full": []}).set_index("scenario")
    assert t.loc["scenario 1", "rays report free"] == "1 5 10" and t.loc["scenario 1", "chosen slot"] == 1
    assert t.loc["full", "chosen slot"] == "– (lot full)" and t.loc["full", "success"] == "–"


def test_bad_input(lot):
    with pytest.raises(ValueError, match="forward parking"):
        robot.tuning(lot, [(8, "parallel")], [4.0], [0.15])
    with pytest.raises(ValueError, match="turning radius"):
        robot.car_like(lot, [-0.5], base=[])
    with pytest.raises(ValueError, match="repeats"):
        robot.parkings(lot, repeats=0)
