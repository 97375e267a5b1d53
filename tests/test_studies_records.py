"""parking.studies.records: rows of runs, errors and scenarios; lists survive a CSV round trip."""

import math

import pandas as pd
import pytest

import parking
from parking.mission.metrics import Metrics
from parking.studies import records

METRICS = Metrics(driven_cm=120.5, driven_manhattan_cm=130.25, f_d_driven_m=99.0, f_t_s=800.0, tt_min=0.25, pgt_ms=1.5, energy_j=2.0,
                  braking_j=1.5, final_position_error_m=0.01, final_heading_error_deg=0.5, contacts=0,
                  line_crossings=2)


def _records():
    done = records.RunRecord(4, "forward", True, "", "", [1, 2, 3], 7, METRICS, "", 12.0, 15.0, 1.25, 141.9, 133,
                             labels=dict(scenario="3", free=[4, 5]), measured=dict(turn_deg=90.0),
                             extra=dict(lot_full=False))
    empty = records.RunRecord(1, "backward", True, "", "", [], 0, METRICS, labels=dict(scenario="3", free=[1]),
                              extra=dict(lot_full=False))
    failed = records.RunRecord.from_error(2, "forward", ValueError("no road"), scenario="x", free=[2])
    return [done, empty, failed]


def test_to_row_puts_labels_first_and_extra_last():
    row = _records()[0].to_row()
    keys = list(row)
    assert keys[:6] == ["scenario", "free", "slot", "way", "success", "failure"]
    assert keys[6:8] == ["occupied", "seed"] and keys[-3:] == ["turn_deg", "error", "lot_full"]
    assert row["contacts"] == 0 and row["astar_length_cm"] == 141.9 and row["occupied"] == [1, 2, 3]


def test_an_error_row_has_the_error_and_no_metrics():
    row = records.RunRecord.from_error(2, "forward", ValueError("no road"), sweep="a").to_row()
    assert row == dict(sweep="a", slot=2, way="forward", success=False, failure="", error="ValueError: no road")


def test_write_then_read_gives_back_lists_and_the_same_values(tmp_path):
    frame = records.to_frame(_records())
    path = records.write_frame(frame, tmp_path / "sub" / "t.csv")
    text = path.read_text().splitlines()
    assert '"1,2,3"' in text[1] and text[0].startswith("scenario,free,slot,way")
    back = records.read_frame(path)
    assert list(back.columns) == list(frame.columns)
    assert list(back.occupied[:2]) == [[1, 2, 3], []] and list(back.free) == [[4, 5], [1], [2]]
    assert back.occupied[2] == []                                # an error row has no occupied slots
    for column in ("slot", "driven_cm", "f_d_driven_m", "tt_min", "turn_deg", "expanded", "seed"):
        pd.testing.assert_series_equal(back[column].iloc[:2], frame[column].iloc[:2], check_dtype=False)
    assert list(back.error.fillna("")) == ["", "", "ValueError: no road"]
    assert math.isnan(back.driven_cm[2])


def test_read_frame_of_a_missing_file_names_it(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        records.read_frame(tmp_path / "nope.csv")


def test_strip_wall_clock_drops_the_computers_columns():
    frame = records.to_frame(_records()[:1])
    stripped = records.strip_wall_clock(frame)
    assert set(frame.columns) - set(stripped.columns) == {"pgt_ms", "real_time_factor", "wall_time_s"}


def test_from_run_of_a_real_parking(lot):
    run = parking.park(lot, 2, "backward", occupied=[1])
    record = records.RunRecord.from_run(run, measure=lambda r: {"n_rows": len(r.trajectory)}, sweep="s")
    assert record.run is run and (record.slot, record.way, record.occupied) == (2, "backward", [1])
    assert record.astar_length_cm == pytest.approx(100 * run.plan.astar_length_m)
    row = record.to_row()
    assert row["sweep"] == "s" and row["n_rows"] == len(run.trajectory) and row["success"] == run.success
    assert row["driven_cm"] == run.metrics.driven_cm and row["contacts"] == run.metrics.contacts
