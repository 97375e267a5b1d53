"""parking.studies.generalisation: other lots (issue 11, part 5), checked against hand counts and bounds."""

import math

import numpy as np
import pandas as pd
import pytest

import parking
from parking.studies import generalisation as g


def test_the_paper_lot_has_table1s_22_pairs():
    pairs = g.lot_pairs(parking.load_lot())
    assert len(pairs) == 22  # Table 1's rows: 8 perpendicular slots twice, 6 parallel once
    assert pairs[:3] == [(1, "forward"), (1, "backward"), (2, "forward")] and (5, "parallel") in pairs


def test_sampled_pairs_are_a_fixed_subset():
    lot = parking.generate_lot(3)
    every = g.lot_pairs(lot)
    some = g.sample_pairs(lot, 3, seed=3)
    assert len(some) == 3 and set(some) <= set(every) and some == sorted(some, key=every.index)
    assert some == g.sample_pairs(lot, 3, seed=3)
    assert g.sample_pairs(lot, None, seed=3) == every == g.sample_pairs(lot, 10_000, seed=3)


def test_one_parking_on_a_generated_lot():
    lot = parking.generate_lot(0, size_m=7.0, slots=18, islands=1, resolution_px=664, m_per_px=None)
    record = g.generated_lot_record(lot, 0, 18, "backward")
    row = record.to_row()
    assert row["success"] is True and row["contacts"] == 0
    assert row["occupied"] == list(range(1, 18))  # a car in every other slot
    assert row["lot_seed"] == 0 and row["n_slots"] == 18 and row["kind"] == "perpendicular"
    # The robot drove at least the straight line from the entrance to the slot's centre.
    start, target = lot.start_pose, lot.slot(18).poses["backward"]
    assert row["driven_cm"] >= 100 * math.hypot(target.x_m - start.x_m, target.y_m - start.y_m)
    # and no less than the planned path (the manoeuvre comes on top of it, less what smoothing cut).
    assert row["driven_per_astar_length"] > 0.9
    empty = g.generated_lot_record(lot, 0, 18, "backward", occupied="none").to_row()
    assert empty["occupied"] == [] and empty["success"] is True


@pytest.mark.parametrize("row, mode", [
    ({"success": True}, ""),
    ({"success": False, "error": "ValueError: x"}, "raised"),
    ({"success": False, "failure": "no path from the start to the slot on the grid"}, "no path"),
    ({"success": False, "failure": "emergency stop in segment 0 (path): sonar: ...; position error 93 cm"},
     "sonar stop on the route"),
    ({"success": False, "failure": "emergency stop in segment 2 (parallel in): sonar"}, "sonar stop in the manoeuvre"),
    ({"success": False, "failure": "1 contact(s), first with wall 3 at t = 2 s"}, "contact"),
    ({"success": False, "failure": "did not finish the route within 300 s"}, "timed out"),
    ({"success": False, "failure": "heading error 6.0 deg"}, "not in the slot"),
])
def test_failure_modes(row, mode):
    assert g.failure_mode(row) == mode


def test_summary_by_hand():
    table = pd.DataFrame({
        "lot_seed": [1, 1, 2, 2], "slot": [1, 2, 1, 2], "way": ["parallel", "forward", "parallel", "forward"],
        "kind": ["parallel", "perpendicular", "parallel", "perpendicular"],
        "success": [True, True, False, True], "contacts": [0, 0, 2, 0], "line_crossings": [1, 0, 3, 2],
        "final_position_error_m": [0.01, 0.03, 0.5, 0.02], "final_heading_error_deg": [1.0, 2.0, 90.0, 3.0],
        "driven_per_astar_length": [1.2, 1.4, 9.0, 1.0], "tt_s_per_path_m": [3.0, 5.0, 99.0, 4.0],
        "pgt_ms": [10.0, 30.0, 5.0, 20.0], "failure": ["", "", "contact", ""], "error": ["", "", "", ""]})
    s = g.summary(table).iloc[0]
    assert (s.lots, s.runs, s.parked, s.success_pct) == (2, 4, 3, 75.0)
    assert (s.contacts, s.line_crossings) == (2, 6)  # totals over every run
    assert s.position_error_cm == pytest.approx(2.0) and s.driven_per_astar_length == pytest.approx(3.6 / 3, abs=1e-3)
    assert s.pgt_ms_median == 20.0
    by_kind = g.summary(table, "kind").set_index("kind")
    assert by_kind.loc["parallel", "success_pct"] == 50.0 and by_kind.loc["perpendicular", "success_pct"] == 100.0
    table["failure_mode"] = [g.failure_mode(r) for r in table.to_dict("records")]
    modes = g.failures(table)
    assert modes.to_dict("records")[0]["failure_mode"] == "contact" and modes.runs.sum() == 1


def test_bad_arguments():
    with pytest.raises(ValueError, match="occupied"):
        g.generalisation_records([0], occupied="half")
    with pytest.raises(ValueError, match="pairs_per_lot"):
        g.generalisation_records([0], pairs_per_lot=0)


def test_records_cover_the_lots_asked_for():
    records = g.generalisation_records([2, 5], pairs_per_lot=1)
    assert [r.labels["lot_seed"] for r in records] == [2, 5]
    assert all((r.run is None) == r.success for r in records)  # runs are kept to be drawn when they failed
    table = g.bins(g.frame(records))
    assert set(table.columns) >= {"failure_mode", "size_bin", "density_bin", "driven_per_astar_length"}
    assert np.all(table["n_slots"] >= 6)


def test_stopped_near_names_the_nearest_wall():
    lot = parking.load_lot()  # the island curb is lot.walls[5]: y in [-0.05, 0.05] from x = -2.62 to 1.35
    assert g.stopped_near(lot, "emergency stop in segment 0 (path): sonar: obstacle 0.13 m ahead at (0.50, 0.30) m, "
                               "t = 3.00 s") == "island"
    assert g.stopped_near(lot, "emergency stop in segment 0 (path): sonar: obstacle 0.13 m ahead at (2.40, 2.40) m, "
                               "t = 3.00 s") == "outer"
    assert g.stopped_near(lot, "heading error 6.0 deg") == ""
