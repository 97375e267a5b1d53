"""The sweeps of "Beyond the paper" on one or two slots, against expectations that do not come from the sweep code."""

import math

import numpy as np
import pandas as pd
import pytest

import parking
from parking.studies import sweeps, table1
from parking.studies.records import to_frame


def steps(path):
    return np.abs(np.diff(np.asarray(path), axis=0))


@pytest.fixture(scope="module")
def connectivity_records(lot):
    return sweeps.heuristics_records(lot, slots=[7], heuristics=["diagonal"], connectivities=[4, 8])


def test_connectivity_4_takes_no_diagonal_step_and_is_no_shorter(connectivity_records):
    four, eight = connectivity_records
    assert (four.labels, eight.labels) == ({"heuristic": "diagonal", "connectivity": 4},
                                           {"heuristic": "diagonal", "connectivity": 8})
    s4, s8 = steps(four.run.plan.cells.path), steps(eight.run.plan.cells.path)
    assert (s4.sum(axis=1) == 1).all(), "a 4-connected path moves one row or one column per step"
    assert (s8.sum(axis=1) == 2).any(), "the 8-connected path to slot 7 takes diagonal steps"
    # Path lengths in cells by hand: 1 per straight step, sqrt(2) per diagonal one.
    cm_per_cell = 100 * parking.lot.gridmap.PAPER_M_PER_PX
    assert four.astar_length_cm == pytest.approx(len(s4) * cm_per_cell)
    hand8 = ((s8.sum(axis=1) == 1).sum() + math.sqrt(2) * (s8.sum(axis=1) == 2).sum()) * cm_per_cell
    assert eight.astar_length_cm == pytest.approx(hand8)
    assert four.astar_length_cm > eight.astar_length_cm
    # The goal is down the open north aisle: the 4-connected path is a monotone staircase, as long as the
    # Manhattan distance between its end cells.
    (r0, c0), (r1, c1) = four.run.plan.cells.path[0], four.run.plan.cells.path[-1]
    assert len(s4) == abs(r1 - r0) + abs(c1 - c0)


def test_rows_carry_the_sweep_labels_first(connectivity_records):
    frame = to_frame(connectivity_records)
    assert list(frame.columns[:4]) == ["heuristic", "connectivity", "slot", "way"]
    assert list(frame.way) == ["parallel", "parallel"] and list(frame.occupied) == [[1, 2, 3, 4, 5, 6]] * 2


def test_a_sweep_point_that_raises_is_an_error_row_and_the_rest_carry_on(lot, monkeypatch):
    real = table1.park

    def flaky(lot_, slot, way, **kw):
        if slot == 4:
            raise RuntimeError("the simulator fell over")
        return real(lot_, slot, way, **kw)

    monkeypatch.setattr(table1, "park", flaky)
    found = sweeps.heuristics_records(lot, slots=[4, 1], heuristics=["manhattan"], connectivities=[4])
    frame = pd.DataFrame([r.to_row() for r in found])
    assert list(frame.slot) == [4, 1]
    assert frame.error[0] == "RuntimeError: the simulator fell over" and not frame.success[0]
    assert frame.error[1] == "" and bool(frame.success[1])
    assert frame.heuristic.tolist() == ["manhattan"] * 2 and frame.connectivity.tolist() == [4, 4]


def test_weight_smooth_zero_returns_the_input_path(lot):
    (record,) = sweeps.smoothing_records(lot, slots=[1], weight_smooth_values=[0.0], weight_data_values=[0.3])
    plan = record.run.plan
    np.testing.assert_array_equal(plan.smoothed.path, plan.cells.path)
    assert record.labels == {"weight_smooth": 0.0, "weight_data": 0.3}
    assert record.measured["smoothed_length_cm"] == pytest.approx(record.astar_length_cm)
    assert record.measured["pinned_share"] == 0 and record.measured["smoother_converged"]
    # The raw path to slot 1's centre (the forward path runs into the slot) is made of grid steps: its
    # sharpest turn is 45 degrees between a straight step and a diagonal one, over their mean length
    # (1 + sqrt 2) / 2 cells; its clearance from the camera's obstacles is at least the inflation radius
    # less one cell.
    cell = parking.lot.gridmap.PAPER_M_PER_PX
    assert record.measured["max_curvature_per_m"] == pytest.approx((math.pi / 4) / ((1 + math.sqrt(2)) / 2 * cell))
    assert record.measured["min_clearance_cm"] >= 29.7 - 100 * parking.lot.gridmap.PAPER_M_PER_PX


def test_ways_sweep_labels_the_radius_and_parks_every_way(lot):
    found = sweeps.ways_records(lot, turn_radii_m=[0.0], slots=[1])
    assert [(r.slot, r.way, r.labels) for r in found] == [(1, "forward", {"min_turn_radius_m": 0.0}),
                                                          (1, "backward", {"min_turn_radius_m": 0.0})]


def test_summaries_by_hand():
    table = pd.DataFrame({
        "heuristic": ["zero", "zero", "manhattan", "manhattan"], "connectivity": [8, 8, 8, 8],
        "slot": [1, 2, 1, 2], "way": ["forward"] * 4, "success": [True, True, True, False],
        "pgt_ms": [4.0, 6.0, 1.0, 3.0], "expanded": [100, 300, 10, 30],
        "astar_length_cm": [100.0, 200.0, 110.0, 200.0], "driven_cm": [120.0, 220.0, 130.0, 50.0],
        "tt_min": [1.0, 2.0, 1.5, 0.1]})
    s = sweeps.heuristics_summary(table).set_index("heuristic")
    assert s.loc["manhattan", "max_excess_path_pct"] == pytest.approx(10.0)
    assert s.loc["zero", "max_excess_path_pct"] == 0
    assert s.loc["manhattan", "mean_driven_cm"] == 130.0, "means are over the runs that parked"
    assert s.loc["manhattan", "median_pgt_ms"] == 2.0 and s.loc["zero", "mean_expanded"] == 200
    assert (s.loc["manhattan", "failed_slots"], s.loc["zero", "failed_slots"]) == ("2", "")
    assert (s.loc["manhattan", "succeeded"], s.loc["manhattan", "runs"]) == (1, 2)


def test_smoothing_summary_omega_by_hand():
    table = pd.DataFrame({
        "weight_smooth": [0.95, 0.5], "weight_data": [0.1, 0.1], "slot": [1, 1], "way": ["forward"] * 2,
        "success": [True, True], "contacts": [0, 1], "smoother_converged": [False, True],
        "pinned_share": [1.0, 0.2], "smoothed_length_cm": [100.0, 90.0], "astar_length_cm": [100.0, 100.0],
        "max_curvature_per_m": [3.0, 1.0], "min_clearance_cm": [30.0, 29.0], "tt_min": [1.0, 1.0]})
    s = sweeps.smoothing_summary(table).set_index("weight_smooth")
    assert s.loc[0.95, "omega"] == pytest.approx(2.0) and s.loc[0.5, "omega"] == pytest.approx(1.1)
    assert (s.loc[0.95, "runs_diverged"], s.loc[0.5, "runs_diverged"]) == (1, 0)
    assert s.loc[0.5, "contacts"] == 1


@pytest.mark.parametrize("call, match", [
    (lambda lot: sweeps.sweep_frame("speed", lot), "unknown sweep 'speed'"),
    (lambda lot: sweeps.heuristics_records(lot, slots=[15]), r"slots: slot 15 is not in lot"),
    (lambda lot: sweeps.heuristics_records(lot, slots=[1], heuristics=[]), "heuristics: give at least one"),
    (lambda lot: sweeps.summary("ways ", pd.DataFrame()), "unknown sweep"),
])
def test_bad_input_is_a_value_error(lot, call, match):
    with pytest.raises(ValueError, match=match):
        call(lot)


def test_a_bad_sweep_value_names_the_field(lot):
    with pytest.raises(ValueError, match="heuristic"):
        sweeps.heuristics_records(lot, slots=[1], heuristics=["octagonal"])
