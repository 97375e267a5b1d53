"""parameter_table: the provenance table is the configuration's own fields, read back independently."""

import dataclasses
from collections import Counter

import pytest

import parking
from parking.config import PIDGains
from parking.studies import parameters


def _numeric_fields(config):
    """(class name, parameter) of every number in a MissionConfig, walked here without the module's help."""
    out = []

    def walk(obj):
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            if isinstance(value, PIDGains):
                out.extend((type(obj).__name__, f"{f.name}.{g.name}") for g in dataclasses.fields(value))
            elif dataclasses.is_dataclass(value):
                walk(value)
            elif isinstance(value, (int, float)):   # bool is an int: a switch is a parameter too
                out.append((type(obj).__name__, f.name))

    walk(config)
    return out


@pytest.fixture(scope="module")
def table(lot):
    return parameters.parameter_table(parking.MissionConfig(), lot)


def test_columns(table):
    assert list(table.columns) == ["group", "parameter", "value", "unit", "source"]


def test_the_datasheet_length(table):
    row = table[(table.group == "robot (Pioneer3DX)") & (table.parameter == "length_m")]
    assert len(row) == 1
    assert row.value.iloc[0] == "0.455" and row.unit.iloc[0] == "m"
    assert "Pioneer 3-DX datasheet" in row.source.iloc[0]


def test_every_numeric_field_appears_exactly_once(table):
    expected = Counter(_numeric_fields(parking.MissionConfig()))
    config_rows = table[table.group != "world (pymunk)"]
    found = Counter((g.split("(")[1].rstrip(")"), p) for g, p in zip(config_rows.group, config_rows.parameter))
    assert found == expected
    assert max(expected.values()) == 1
    # The names of choices are not numbers and are left out.
    assert not {"heuristic", "algorithm"} & set(table.parameter)
    # The three constants that became ManoeuvreConfig fields are there, in metres.
    man = table[table.group == "manoeuvres (ManoeuvreConfig)"].set_index("parameter")
    for name, value in (("parallel_arc_radius_m", "0.5"), ("parallel_offset_m", "0.34"), ("parallel_settle_m", "0.1")):
        assert man.loc[name, "value"] == value and man.loc[name, "unit"] == "m"


def test_pid_gains_have_units_and_sources_per_gain(table):
    ctl = table[table.group == "controller (ControlConfig)"].set_index("parameter")
    assert ctl.loc["heading.kp", "unit"] == "1/s" and ctl.loc["heading.ki", "unit"] == "1/s²"
    assert ctl.loc["heading.integral_limit", "unit"] == "rad·s" and ctl.loc["speed.integral_limit", "unit"] == "m·s"
    assert ctl.loc["heading.kp", "value"] == "4" and ctl.loc["heading.kd", "value"] == "0.15"
    assert "tuned" in ctl.loc["heading.kp", "source"] and "tuned" in ctl.loc["heading.kd", "source"]
    assert ctl.loc["heading.ki", "source"] == "ours" and ctl.loc["speed.kp", "source"] == "ours"


def test_values_follow_the_config(lot):
    config = parking.MissionConfig(robot=parking.Pioneer3DX(length_m=0.5), sim=parking.SimConfig(dt_s=1 / 120))
    t = parameters.parameter_table(config, lot).set_index("parameter")
    assert t.loc["length_m", "value"] == "0.5"
    assert t.loc["dt_s", "value"] == f"{1 / 120:.6g}" == "0.00833333"


def test_pymunk_rows_come_from_a_world(table, lot):
    world = parking.World(lot, [3])
    pm = table[table.group == "world (pymunk)"].set_index("parameter")
    assert pm.loc["solver iterations", "value"] == str(world.space.iterations) == "20"
    assert float(pm.loc["wall and car friction", "value"]) == world.car_shapes[3].friction
    assert float(pm.loc["robot body friction", "value"]) == world.robot.shape.friction
    assert float(pm.loc["elasticity of every shape", "value"]) == 0.0


def test_bad_input():
    with pytest.raises(ValueError, match="MissionConfig"):
        parameters.parameter_table(parking.Pioneer3DX())


def test_a_field_without_metadata_is_named(monkeypatch):
    @dataclasses.dataclass(frozen=True)
    class Bare:
        speed_m_s: float = 1.0

    monkeypatch.setitem(parameters.GROUPS, Bare, "bare")
    with pytest.raises(ValueError, match=r"Bare\.speed_m_s has no 'unit'"):
        parameters._rows(Bare())
