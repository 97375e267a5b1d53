"""The paper's three scenarios (Section 4).

* Scenarios 1 and 2 (:func:`scenario`): cars in every slot but the free
  ones; the mission reads the rays, chooses the slot and parks.
* Scenario 3 (:func:`scenario3`): fourteen parkings from the entrance, each
  in the lowest free slot, the lot filling up behind the robot, then a
  fifteenth attempt that finds the lot full.
* :func:`scenarios_records` runs all three, scenario 3 once for each way of
  parking a perpendicular slot; :func:`choices` sets the slots chosen in
  scenarios 1 and 2 beside the paper's, and :func:`scenario3_summary`
  summarises each run of scenario 3.
"""

from __future__ import annotations

import pandas as pd

from parking.config import MissionConfig
from parking.mission.scenario import run_scenario
from parking.lot.model import Lot
from parking.studies.records import RunRecord, to_frame

#: The slot the paper's robot chooses in scenarios 1 (slots 1, 5, 10 free) and 2 (11, 12, 13 free), Section 4.
PAPER_CHOICE = {"1": 1, "2": 11}


def scenario_record(lot: Lot, free, way: str = "forward", config: MissionConfig = MissionConfig(), seed: int = 0,
                    name: str = "") -> RunRecord:
    """Scenario 1 or 2 as one record; ``way`` is how a perpendicular slot is parked."""
    free = sorted(int(n) for n in free)
    labels = dict(scenario=name, free=free)
    try:
        result = run_scenario(lot, free, way, seed, config)
    except Exception as exc:  # noqa: BLE001 - recorded, the sweep carries on
        record = RunRecord.from_error(None, None, exc, **labels)
        record.extra["lot_full"] = False
        return record
    return RunRecord.from_scenario(result, seed, **labels)


def scenario(lot: Lot, free, way: str = "forward", config: MissionConfig = MissionConfig(), seed: int = 0,
             name: str = "") -> dict:
    """Scenario 1 or 2 as one row (see :func:`scenario_record`)."""
    return scenario_record(lot, free, way, config, seed, name).to_row()


def scenario3_records(lot: Lot, way: str = "forward", config: MissionConfig = MissionConfig(),
                      seed: int = 0) -> list[RunRecord]:
    """Fourteen parkings into an emptying lot, then the attempt on the full lot; one record each."""
    records, parked = [], []
    for iteration in range(1, len(lot.slots) + 2):
        free = [s.number for s in lot.slots if s.number not in parked]
        record = scenario_record(lot, free, way, config, seed, name="3")
        record.extra["iteration"] = iteration
        records.append(record)
        if record.slot is None:
            break
        # The robot stays where it parked: from now on the rays see a car there.
        parked.append(int(record.slot))
    return records


def scenario3(lot: Lot, way: str = "forward", config: MissionConfig = MissionConfig(), seed: int = 0) -> pd.DataFrame:
    """Scenario 3 as a table (see :func:`scenario3_records`)."""
    return to_frame(scenario3_records(lot, way, config, seed))


def scenarios_records(lot: Lot, scenario1_free, scenario2_free, ways=("forward", "backward"),
                      config: MissionConfig = MissionConfig(), seed: int = 0) -> list[RunRecord]:
    """Scenarios 1 and 2 (parked forward), then scenario 3 once for each way in ``ways``; one record per attempt.

    Each record ends with its ``iteration`` (1 in scenarios 1 and 2) and its
    ``perpendicular_way``, how the run parks a perpendicular slot.
    """
    ways = list(ways)
    bad = [w for w in ways if w not in ("forward", "backward")]
    if bad or not ways:
        raise ValueError(f"ways: scenario 3 parks perpendicular slots forward or backward; got {ways!r}")
    records = [scenario_record(lot, scenario1_free, "forward", config, seed, name="1"),
               scenario_record(lot, scenario2_free, "forward", config, seed, name="2")]
    for record in records:
        record.extra.update(iteration=1, perpendicular_way="forward")
    for way in ways:
        for record in scenario3_records(lot, way, config, seed):
            record.extra["perpendicular_way"] = way
            records.append(record)
    return records


def choices(table: pd.DataFrame) -> pd.DataFrame:
    """Scenarios 1 and 2 of ``table`` (:func:`scenarios_records` as a frame), with the paper's choice beside ours."""
    chosen = table[table.scenario.isin(list(PAPER_CHOICE))].copy()
    chosen["paper_slot"] = chosen.scenario.map(PAPER_CHOICE)
    chosen["same_choice"] = chosen.slot == chosen.paper_slot
    return chosen


def scenario3_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Each run of scenario 3: attempts, parkings, contacts, the full lot reported, total TT, the slots in order."""
    s3 = table[table.scenario == "3"]
    summary = (s3.groupby("perpendicular_way")
               .agg(attempts=("iteration", "size"), parked=("success", "sum"), contacts=("contacts", "sum"),
                    full_lot_reported=("lot_full", "sum"), total_tt_min=("tt_min", "sum"))
               .reset_index())
    summary["slots_in_order"] = [",".join(str(int(n)) for n in s3[s3.perpendicular_way == w].slot.dropna())
                                 for w in summary.perpendicular_way]
    return summary


def facts(table: pd.DataFrame, lot: Lot, where: str = "table1.md#scenarios-1-and-2",
          where3: str = "table1.md#scenario-3") -> dict:
    """The paper's claims about its three scenarios, checked on ``table`` (:func:`scenarios_records` as a frame).

    ``claims``: one row per scenario for the book's findings table (claim, verdict, numbers, where).
    """
    from parking.studies.verdicts import judge

    rows = []
    for _, r in choices(table).iterrows():
        slot = "none" if pd.isna(r.slot) else int(r.slot)
        free = r.free if isinstance(r.free, str) else ", ".join(str(int(n)) for n in r.free)
        ok = bool(r.same_choice and r.success and r.contacts == 0)
        rows.append(dict(claim=f"Scenario {r.scenario}: with slots {free} free, the robot parks in slot "
                               f"{int(r.paper_slot)}, the closest free one (Section 4)",
                         verdict=judge({f"scenario {r.scenario}": ok}).word, where=where,
                         numbers=f"ours chooses slot {slot} and parks {'without' if r.contacts == 0 else 'with'} "
                                 f"contact ({'success' if r.success else 'failure'})"))
    s3 = table[table.scenario == "3"]
    numbers = [s.number for s in lot.slots]
    kinds = {s.number: s.kind for s in lot.slots}
    parts, ok = [], {}
    for way, runs in s3.groupby("perpendicular_way", sort=False):
        parked = runs[runs.success.astype(bool)]
        in_order = list(parked.slot.astype(int)) == numbers
        by_kind = list(parked.way) == [way if kinds[n] == "perpendicular" else "parallel" for n in numbers]
        ok[f"perpendicular slots {way}"] = in_order and by_kind and int(runs.contacts.sum()) == 0
        parts.append(f"{len(parked)} of {len(numbers)} parked with the perpendicular slots {way}, "
                     f"{int(runs.contacts.sum())} contacts")
    rows.append(dict(claim=f"Scenario 3: the robot parks {len(numbers)} times, each time in a slot not yet visited, "
                           f"the way its kind allows (Section 4)", verdict=judge(ok).word, where=where3,
                     numbers="; ".join(parts)))
    return {"claims": rows}
