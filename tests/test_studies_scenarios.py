"""parking.studies.scenarios against the paper's text (Section 4) and hand-made tables."""

import pandas as pd
import pytest

from parking.studies import records, scenarios


@pytest.mark.parametrize("free, chosen", [([1, 5, 10], 1), ([11, 12, 13], 11)], ids=["scenario1", "scenario2"])
def test_scenarios_1_and_2_choose_the_papers_slot(lot, free, chosen):
    # Section 4: "the robot chooses slot 1" (slots 1, 5, 10 free) and slot 11 (11, 12, 13 free).
    row = scenarios.scenario(lot, free, "forward", name="x")
    assert row["slot"] == chosen and row["way"] == "forward"
    assert row["sensed_free"] == free and row["free"] == free
    assert row["success"] and row["contacts"] == 0 and row["lot_full"] is False and row["error"] == ""
    assert row["occupied"] == [n for n in range(1, 15) if n not in free]


def test_a_full_lot_is_reported_not_driven(lot):
    record = scenarios.scenario_record(lot, [], "backward", name="full")
    assert record.slot is None and record.run is None and record.metrics is None
    assert record.extra["lot_full"] is True and "full" in record.failure
    row = record.to_row()
    assert row["lot_full"] is True and row["sensed_free"] == [] and not row["success"]


def test_a_run_that_raises_is_recorded(lot, monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("camera unplugged")

    monkeypatch.setattr(scenarios, "run_scenario", boom)
    record = scenarios.scenario_record(lot, [2, 3], name="1")
    assert record.error == "RuntimeError: camera unplugged" and record.extra["lot_full"] is False
    assert record.labels == {"scenario": "1", "free": [2, 3]}
    # Scenario 3 cannot fill the lot past a run that raised: it records the one attempt and stops.
    assert [r.error for r in scenarios.scenario3_records(lot)] == ["RuntimeError: camera unplugged"]


def test_scenario3_fills_the_lot_in_number_order_then_reports_it_full(lot):
    table = scenarios.scenario3(lot, "backward")
    assert len(table) == 15 and list(table.iteration) == list(range(1, 16))
    parked, last = table.iloc[:14], table.iloc[14]
    assert list(parked.slot.astype(int)) == list(range(1, 15))
    kinds = {s.number: s.kind for s in lot.slots}
    assert list(parked.way) == ["backward" if kinds[n] == "perpendicular" else "parallel" for n in range(1, 15)]
    assert parked.success.all() and (parked.contacts == 0).all()
    # Each attempt sees the cars the earlier ones left: the free slots are those above the last one parked.
    assert [list(f) for f in parked.free] == [list(range(k, 15)) for k in range(1, 15)]
    assert bool(last.lot_full) and last.free == [] and last.sensed_free == []


def test_scenarios_records_label_every_attempt(lot, monkeypatch):
    calls = []

    def fake(lot_, free, way="forward", config=None, seed=0, name=""):
        calls.append((name, way))
        record = records.RunRecord(None if name == "3" else 1, way, labels=dict(scenario=name, free=list(free)))
        record.extra["lot_full"] = name == "3"
        return record

    monkeypatch.setattr(scenarios, "scenario_record", fake)
    out = scenarios.scenarios_records(lot, [1], [11], ways=["backward", "forward"])
    assert calls == [("1", "forward"), ("2", "forward"), ("3", "backward"), ("3", "forward")]
    assert [(r.extra["iteration"], r.extra["perpendicular_way"]) for r in out] == \
        [(1, "forward"), (1, "forward"), (1, "backward"), (1, "forward")]
    with pytest.raises(ValueError, match="ways"):
        scenarios.scenarios_records(lot, [1], [11], ways=["parallel"])


def test_choices_set_the_papers_slot_beside_ours():
    t = pd.DataFrame(dict(scenario=["1", "2", "3"], slot=[1.0, 12.0, 1.0]))
    c = scenarios.choices(t)
    assert list(c.paper_slot) == [1, 11] and list(c.same_choice) == [True, False]


def test_scenario3_summary_by_hand():
    t = pd.DataFrame(dict(
        scenario=["1", "3", "3", "3", "3", "3"],
        perpendicular_way=["forward", "forward", "forward", "forward", "backward", "backward"],
        iteration=[1, 1, 2, 3, 1, 2], slot=[1, 2, 1, None, 1, None], success=[True, True, False, False, True, False],
        contacts=[5, 0, 2, None, 0, None], lot_full=[False, False, False, True, False, True],
        tt_min=[9.0, 0.5, 0.25, None, 1.0, None]))
    s = scenarios.scenario3_summary(t).set_index("perpendicular_way")
    assert s.loc["forward", "attempts"] == 3 and s.loc["forward", "parked"] == 1
    assert s.loc["forward", "contacts"] == 2 and s.loc["forward", "full_lot_reported"] == 1
    assert s.loc["forward", "total_tt_min"] == 0.75 and s.loc["forward", "slots_in_order"] == "2,1"
    assert s.loc["backward", "slots_in_order"] == "1" and s.loc["backward", "attempts"] == 2


def test_facts_give_each_scenarios_claim_its_verdict(lot):
    numbers = [s.number for s in lot.slots]
    kinds = {s.number: s.kind for s in lot.slots}
    s3 = [dict(scenario="3", perpendicular_way="forward", slot=n, success=True, contacts=0,
               way="forward" if kinds[n] == "perpendicular" else "parallel") for n in numbers]
    t = pd.DataFrame([dict(scenario="1", free=[1, 5, 10], slot=1.0, success=True, contacts=0),
                      dict(scenario="2", free=[11, 12, 13], slot=12.0, success=True, contacts=0), *s3])
    rows = scenarios.facts(t, lot)["claims"]
    assert [r["verdict"] for r in rows] == ["holds", "fails", "holds"]
    assert rows[1]["claim"].startswith("Scenario 2: with slots 11, 12, 13 free, the robot parks in slot 11")
    assert rows[1]["numbers"] == "ours chooses slot 12 and parks without contact (success)"
    assert rows[2]["numbers"] == "14 of 14 parked with the perpendicular slots forward, 0 contacts"
    # A parking in the wrong order, or the wrong way, fails scenario 3.
    t.loc[t.index[2], "way"] = "backward"
    assert scenarios.facts(t, lot)["claims"][2]["verdict"] == "fails"
