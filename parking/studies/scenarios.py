"""The paper's three scenarios (Section 4).

* Scenarios 1 and 2 (:func:`scenario`): cars in every slot but the free
  ones; the mission reads the rays, chooses the slot and parks.
* Scenario 3 (:func:`scenario3`): fourteen parkings from the entrance, each
  in the lowest free slot, the lot filling up behind the robot, then a
  fifteenth attempt that finds the lot full.
"""

from __future__ import annotations

import pandas as pd

from ..config import MissionConfig
from ..mission import run_scenario
from ..scene import Lot
from .records import RunRecord, to_frame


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
