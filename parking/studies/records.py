"""One run record: the only code that turns a parking, a scenario or a failure into a table row.

Every study builds its tables from :class:`RunRecord`\\ s, so a column means
the same thing in every CSV of ``data/results``. A record keeps the
:class:`~parking.mission.scenario.ParkingRun` it came from (``record.run``), so a
notebook can draw a parking it has tabulated without driving it again.

Lists (the occupied slots, the free slots) stay lists in records and frames.
Only :func:`write_frame` and :func:`read_frame` turn them into the CSV's
comma-separated text and back.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import pandas as pd

from parking.mission.metrics import Metrics
from parking.io import write_csv

#: Columns that measure the computer rather than the robot: they differ between two runs.
WALL_CLOCK_COLUMNS = ("pgt_ms", "real_time_factor", "wall_time_s")
#: Columns that hold lists of slot numbers.
LIST_COLUMNS = ("occupied", "free", "sensed_free", "found_occupied", "lying")


@dataclass
class RunRecord:
    """One row: the parking asked for, its outcome and its measures.

    ``labels`` are the study's own columns that come before the run's (the
    sweep's parameters, the scenario's name); ``measured`` are what a study's
    ``measure(run)`` added, and ``extra`` the columns that come last (a
    scenario's ``lot_full``, its iteration). A run that raised has ``error``
    set and no metrics.
    """

    slot: int | None
    way: str | None
    success: bool = False
    failure: str = ""
    error: str = ""
    occupied: list = field(default_factory=list)
    seed: int | list = 0
    metrics: Metrics | None = None
    emergency_stop: str = ""
    real_time_factor: float = math.nan
    sim_time_s: float = math.nan
    wall_time_s: float = math.nan
    astar_length_cm: float = math.nan
    expanded: int = 0
    labels: dict = field(default_factory=dict)
    measured: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)
    run: object = field(default=None, repr=False, compare=False)

    @classmethod
    def from_run(cls, run, measure=None, **labels) -> RunRecord:
        """The record of a finished :class:`~parking.mission.scenario.ParkingRun`; ``measure(run) -> dict`` adds columns."""
        return cls(run.slot, run.way, bool(run.success), run.failure, "", list(run.occupied), run.seed, run.metrics,
                   run.emergency_stop, run.real_time_factor, run.sim_time_s, run.wall_time_s,
                   100 * run.plan.astar_length_m, int(run.plan.cells.expanded), dict(labels),
                   dict(measure(run)) if measure is not None else {}, {}, run)

    @classmethod
    def from_error(cls, slot, way, exc: BaseException, **labels) -> RunRecord:
        """The record of a run that raised: the sweep records it and carries on."""
        return cls(slot, way, error=f"{type(exc).__name__}: {exc}", labels=dict(labels))

    @classmethod
    def from_scenario(cls, result, seed=0, **labels) -> RunRecord:
        """The record of a :class:`~parking.mission.scenario.ScenarioResult`: the last attempt, or a full lot."""
        labels["sensed_free"] = [n for n, taken in sorted(result.readings.items()) if not taken]
        if result.slot is None:
            return cls(None, None, failure=result.full, labels=labels, extra={"lot_full": True})
        record = cls.from_run(result.run, **labels)
        record.seed = seed          # the mission derives each attempt's noise seeds from this one
        record.extra["lot_full"] = False
        return record

    def to_row(self) -> dict:
        """The record as one flat dict, in the column order of the project's CSVs."""
        row = dict(self.labels)
        row.update(slot=self.slot, way=self.way, success=self.success, failure=self.failure)
        if self.metrics is None:
            row["error"] = self.error
            row.update(self.extra)
            return row
        row.update(occupied=list(self.occupied), seed=self.seed)
        row.update(asdict(self.metrics))
        row.update(emergency_stop=self.emergency_stop, real_time_factor=self.real_time_factor,
                   sim_time_s=self.sim_time_s, wall_time_s=self.wall_time_s, astar_length_cm=self.astar_length_cm,
                   expanded=self.expanded)
        row.update(self.measured)
        row["error"] = ""
        row.update(self.extra)
        return row


def to_frame(records) -> pd.DataFrame:
    """Records as a DataFrame, one row each; list columns hold lists."""
    return pd.DataFrame([r.to_row() for r in records])


def _joined(value):
    if isinstance(value, (list, tuple)):
        return ",".join(map(str, value))
    return value


def _split(text) -> list[int]:
    if not isinstance(text, str):
        return [] if text is None or (isinstance(text, float) and math.isnan(text)) else [int(text)]
    return [int(part) for part in text.split(",") if part]


def write_frame(frame: pd.DataFrame, path) -> Path:
    """Write a table of records as CSV, atomically; list cells become comma-separated slot numbers."""
    out = frame.copy()
    for column in LIST_COLUMNS:
        if column in out:
            out[column] = out[column].map(_joined)
    return write_csv(out, path)


def read_frame(path) -> pd.DataFrame:
    """Read a table written by :func:`write_frame`; list columns come back as lists of slot numbers."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such results table: {path}")
    lists = [c for c in LIST_COLUMNS if c in pd.read_csv(path, nrows=0).columns]
    frame = pd.read_csv(path, dtype={c: str for c in lists}, keep_default_na=True)
    for column in lists:
        frame[column] = frame[column].map(_split)
    return frame


def strip_wall_clock(frame: pd.DataFrame) -> pd.DataFrame:
    """The table without the columns that time the computer: what must be identical between two runs."""
    return frame.drop(columns=[c for c in WALL_CLOCK_COLUMNS if c in frame.columns])
