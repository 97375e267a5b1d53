"""Figures 4 and 5 of the paper (Section 4): position and position error against time.

Figure 4 is the forward parking of scenario 1 (slots 1, 5 and 10 free; the
robot chooses slot 1), Figure 5 that of scenario 2 (slots 11, 12 and 13 free;
slot 11). Our copy of the paper has only the captions, so these functions
give the quantities the captions name, from the scenario's run:

* :func:`figure_records`: the two scenario runs, one record each;
* :func:`segment_ends`: when each part of the route ends (the dotted lines);
* :func:`summary`: one row per figure, the book's table;
* :func:`shape`: the features of the curves the book describes.
"""

from __future__ import annotations

import pandas as pd

from ..config import MissionConfig
from ..scene import Lot
from .records import RunRecord
from .scenarios import scenario_record

#: The paper's Figures 4 and 5: which slots are free (scenarios 1 and 2).
PAPER_FIGURES = {"figure4": [1, 5, 10], "figure5": [11, 12, 13]}


def figure_records(lot: Lot, scenarios: dict = PAPER_FIGURES, config: MissionConfig = MissionConfig(),
                   seed: int = 0) -> dict[str, RunRecord]:
    """The forward parking of each scenario (``{figure name: free slots}``) as a record with its run.

    A figure needs its run: a run that raised, or a full lot, is an error here.
    """
    out = {}
    for name, free in scenarios.items():
        record = scenario_record(lot, free, "forward", config, seed, name=name)
        if record.error:
            raise RuntimeError(f"{name}: the scenario with free slots {free} raised {record.error}")
        if record.run is None:
            raise ValueError(f"{name}: no slot to park in with free slots {free}: {record.failure}")
        out[name] = record
    return out


def segment_ends(run) -> pd.Series:
    """The simulated time (s) at which each segment of the route ends: 0 is the planned path, then the manoeuvre's."""
    return run.trajectory.groupby("segment").t_s.max()


def summary(records: dict[str, RunRecord]) -> pd.DataFrame:
    """One row per figure: the slot chosen, success, travel time, and when and how the position error falls.

    ``largest_rise_m`` is the largest rise of the error above its lowest value
    so far (0 when it never grows); ``time_to_5cm_s`` when it first falls to 5 cm.
    """
    rows = []
    for name, record in records.items():
        run = record.run
        traj = run.trajectory
        error = traj.error_to_goal_m
        ends = segment_ends(run)
        rows.append(dict(figure=name, free=list(record.labels["free"]), slot=record.slot, way=record.way,
                         success=run.success, tt_s=run.sim_time_s, start_error_m=float(error.iloc[0]),
                         path_end_s=float(ends.loc[0]), turned_s=float(ends.loc[1]), in_slot_s=float(ends.loc[2]),
                         largest_rise_m=float((error - error.cummin()).max()),
                         time_to_5cm_s=float(traj.t_s[error <= 0.05].min()),
                         final_error_m=run.metrics.final_position_error_m))
    return pd.DataFrame(rows)


def _span(values) -> float:
    return float(values.max() - values.min()) if len(values) else 0.0


def shape(run) -> dict:
    """What the book says of a figure's curves, measured (m): how far each coordinate moves in each part.

    ``path_y_span_m``/``drive_in_x_span_m``: how much y changes along the
    planned path and x on the drive into the slot; ``turn_error_span_m``: how
    much the error changes during the turn on the spot; ``x_beyond_target_m``:
    how far x goes past the target's x; ``final_x_offset_m``: where x ends
    from it.
    """
    traj = run.trajectory
    path, turn, drive_in = (traj[traj.segment == k] for k in (0, 1, 2))
    goal_x = run.manoeuvre.target.x_m
    return dict(path_y_span_m=_span(path.y_m), drive_in_x_span_m=_span(drive_in.x_m),
                turn_error_span_m=_span(turn.error_to_goal_m), x_beyond_target_m=float(traj.x_m.max() - goal_x),
                final_x_offset_m=float(abs(traj.x_m.iloc[-1] - goal_x)))
