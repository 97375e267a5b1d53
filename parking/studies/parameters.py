"""The provenance table of the robot chapter: every number a run is built from (Section 3.2).

The paper's robot is a Pioneer 3-DX in VREP; ours is a pymunk model whose
numbers live in :mod:`parking.config`. Each configuration field carries its
unit and the source of its value as field metadata, and :func:`parameter_table`
reads them from there, so the book's table is never retyped: a new field, or
a changed default, shows up in the table by itself.
"""

from __future__ import annotations

import dataclasses

import pandas as pd

from parking.config import (
    ControlConfig, ManoeuvreConfig, MissionConfig, Pioneer3DX, PlannerConfig, RobotDynamics, SafetyConfig, SimConfig,
)
from parking.lot.model import Lot, load_lot
from parking.sim.world import World

#: The table's name of each configuration's group of rows.
GROUPS = {Pioneer3DX: "robot", RobotDynamics: "drive", SimConfig: "world", ControlConfig: "controller",
          ManoeuvreConfig: "manoeuvres", PlannerConfig: "planner", SafetyConfig: "safety", MissionConfig: "mission"}
COLUMNS = ("group", "parameter", "value", "unit", "source")


def _group(record) -> str:
    return f"{GROUPS[type(record)]} ({type(record).__name__})"


def _meta(record, f: dataclasses.Field, key: str):
    if key not in f.metadata:
        raise ValueError(f"{type(record).__name__}.{f.name} has no {key!r} in its field metadata (parking/config.py)")
    return f.metadata[key]


def _rows(record) -> list[dict]:
    """One row per numeric (or boolean) field of ``record``; a PID field gives one row per gain."""
    group = _group(record)
    rows = []
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if type(value) in GROUPS:        # a configuration inside this one: its own group, listed later
            continue
        if isinstance(value, str):       # a choice by name (heuristic, algorithm), not a number
            continue
        unit, source = _meta(record, f, "unit"), _meta(record, f, "source")
        if dataclasses.is_dataclass(value):   # a PID's gains: a unit per gain, a source per gain or for all
            if not isinstance(unit, dict):
                raise ValueError(f"{type(record).__name__}.{f.name}: a PID field needs a unit for each gain")
            sources = f.metadata.get("sources", {})
            for g in dataclasses.fields(value):
                if g.name not in unit:
                    raise ValueError(f"{type(record).__name__}.{f.name}: no unit for gain {g.name!r}")
                rows.append(dict(group=group, parameter=f"{f.name}.{g.name}", value=getattr(value, g.name),
                                 unit=unit[g.name], source=sources.get(g.name, source)))
            continue
        rows.append(dict(group=group, parameter=f.name, value=value, unit=unit, source=source))
    return rows


def _pymunk_rows(config: MissionConfig, lot: Lot) -> list[dict]:
    """The settings of the physics world that are not configuration: read from a built :class:`World`."""
    world = World(lot, [lot.slots[0].number], None, config.robot, config.dynamics, config.sim)
    car = next(iter(world.car_shapes.values()))
    group = "world (pymunk)"
    return [
        dict(group=group, parameter="solver iterations", value=world.space.iterations, unit="–",
             source="ours (parking/sim/world.py)"),
        dict(group=group, parameter="wall and car friction", value=car.friction, unit="–",
             source="ours (parking/sim/world.py)"),
        dict(group=group, parameter="robot body friction", value=world.robot.shape.friction, unit="–",
             source="ours (parking/sim/robot.py)"),
        dict(group=group, parameter="elasticity of every shape", value=world.robot.shape.elasticity, unit="–",
             source="ours: no bounce"),
    ]


def _format(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def parameter_table(config: MissionConfig = MissionConfig(), lot: Lot | str = "paper") -> pd.DataFrame:
    """Every parameter of the robot, the world and the controller: group, parameter, value, unit, source.

    One row per numeric field of every configuration inside ``config`` (in
    the order of :class:`~parking.config.MissionConfig`'s fields, the
    mission's own fields last), a PID field giving one row per gain; fields
    that hold a name (the planner's heuristic and algorithm) are left out.
    Then the pymunk settings of a world built from ``config`` on ``lot``.
    Values are text, floats to 6 significant digits, as the book shows them.
    """
    if not isinstance(config, MissionConfig):
        raise ValueError(f"config must be a MissionConfig; got {type(config).__name__}")
    lot = load_lot(lot) if not isinstance(lot, Lot) else lot
    rows = []
    for f in dataclasses.fields(config):
        part = getattr(config, f.name)
        if type(part) in GROUPS:
            rows += _rows(part)
    rows += _rows(config) + _pymunk_rows(config, lot)
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    table["value"] = [_format(v) for v in table["value"]]
    return table
