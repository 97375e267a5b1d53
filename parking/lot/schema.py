"""The lot file's schema: what a ``data/scenes/*.toml`` file may say, field by field.

Declared once, with pydantic (field types, ranges, allowed words); the JSON
Schema published as ``data/scenes/lot.schema.json`` is generated from it.
A pydantic error becomes one line that names the element and the key. What a
field-by-field schema cannot say (overlapping slots, a start pose on the
island) is checked by :mod:`parking.lot.checks`.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

from parking.errors import LotError
from parking.paths import SCENES
from parking.validation import reason, shown

# Lengths beyond this (metres) are not a parking lot, and their products overflow the geometry checks.
MAX_COORDINATE_M = 1e6
# The largest camera image a lot may ask for (px a side): 8192^2 RGB pixels are 200 MB.
MAX_RESOLUTION_PX = 8192


# ---------------------------------------------------------------- the lot file's schema
# Declared once, with pydantic: field types, ranges and allowed words. The JSON
# Schema published as data/scenes/lot.schema.json is generated from these
# classes (:func:`write_lot_schema`; a test keeps the file in step with them).
# What a field-by-field schema cannot say (slots that overlap, walls the camera
# does not see, a start pose on the island) is checked in :func:`_build`.


def _finite(description: str, **bounds):
    return Field(description=description, allow_inf_nan=False, **bounds)


Metres = Annotated[float, _finite("metres", ge=-MAX_COORDINATE_M, le=MAX_COORDINATE_M)]
PositiveMetres = Annotated[float, _finite("metres, > 0", gt=0, le=MAX_COORDINATE_M)]
Side = Literal["east", "north", "west", "south"]


def _ordered_rect(rect: list[float]) -> list[float]:
    x0, y0, x1, y1 = rect
    if not (x0 < x1 and y0 < y1):
        raise ValueError(f"'rect_m' must be [x_min, y_min, x_max, y_max] with min < max, got {rect}")
    return rect


Rect = Annotated[list[Metres], Field(min_length=4, max_length=4,
                                     description="[x_min, y_min, x_max, y_max] in metres, min < max"),
                 AfterValidator(_ordered_rect)]


class _Schema(BaseModel):
    # strict: 1.0 is not a slot number, true is not a length; an integer is a length.
    model_config = ConfigDict(strict=True, extra="forbid", frozen=True)


class CameraFile(_Schema):
    """[camera]: Eq. 8, scene = offset - scaling * image (per axis, after the flip)."""

    resolution_px: int = Field(ge=8, le=MAX_RESOLUTION_PX, description="image size, px a side")
    m_per_px: PositiveMetres = Field(description="Eq. 8's scaling factor, metres per pixel")
    offset_m: Metres = Field(description="Eq. 8's offset, metres (the same on both axes)")


class BoundaryFile(_Schema):
    """[boundary]: the outer walls, a square whose outer faces are at +-half_size_m."""

    half_size_m: PositiveMetres
    wall_thickness_m: PositiveMetres


class EntranceFile(_Schema):
    """[entrance]: a gap in one outer wall, and the robot's start pose."""

    wall: Side
    centre_m: Metres = Field(description="along the wall: y for west/east walls, x for north/south")
    width_m: PositiveMetres
    start_pose: Annotated[list[Metres], Field(min_length=3, max_length=3,
                                              description="[x_m, y_m, heading_rad]")]


class LinesFile(_Schema):
    """[lines]: painted slot demarcation, centred on every slot side except its opening."""

    width_m: PositiveMetres


class ParkedCarFile(_Schema):
    """[parked_car]: what an occupied slot holds, centred, its long side along the slot's."""

    length_m: PositiveMetres
    width_m: PositiveMetres


class ApproachFile(_Schema):
    """[approach]: how far in front of a slot's mouth its approach point lies."""

    distance_m: PositiveMetres


class WallFile(_Schema):
    """[[walls]]: an interior wall (an island's curb, say)."""

    name: str | None = None
    rect_m: Rect


class SlotFile(_Schema):
    """[[slots]]: one numbered parking slot."""

    number: int = Field(description="1 to the number of slots, each once; low numbers are nearer the entrance")
    kind: Literal["perpendicular", "parallel"]
    rect_m: Rect
    opening: Side = Field(description="the side the robot enters through (no line is painted there)")
    travel: Side = Field(description="the direction the robot drives past the opening")


class LotFile(_Schema):
    """A parking lot file, one of the TOML files in data/scenes. All lengths are metres in the scene frame
    (x east, y north); headings are radians, counter-clockwise from east."""

    model_config = ConfigDict(title="parking lot", json_schema_extra={
        "$schema": "https://json-schema.org/draft/2020-12/schema"})

    name: str
    description: str = ""
    camera: CameraFile
    boundary: BoundaryFile
    entrance: EntranceFile
    lines: LinesFile
    parked_car: ParkedCarFile
    approach: ApproachFile
    walls: list[WallFile] = []
    slots: list[SlotFile]


LOT_SCHEMA = SCENES / "lot.schema.json"


def lot_json_schema() -> dict:
    """The JSON Schema of a lot file, as published in ``data/scenes/lot.schema.json``.

    An editor that reads TOML against a JSON Schema (Taplo, "Even Better TOML")
    validates a lot file as it is typed when the file's first line is
    ``#:schema ./lot.schema.json`` (or the schema is mapped to ``data/scenes/*.toml``).
    """
    return LotFile.model_json_schema()


def write_lot_schema(path: str | Path = LOT_SCHEMA) -> Path:
    """Write :func:`lot_json_schema` as JSON: ``python -c "import parking.lot.schema as s; s.write_lot_schema()"``."""
    import json

    path = Path(path)
    path.write_text(json.dumps(lot_json_schema(), indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


_TABLES = ("camera", "boundary", "entrance", "lines", "parked_car", "approach")


def _element(loc: tuple, raw: dict) -> tuple[str, tuple]:
    """Where in the file an error lies ('[camera]', 'slot 5', '[[walls]] #1', 'lot file') and the rest of its loc."""
    if len(loc) >= 2 and loc[0] in _TABLES:
        return f"[{loc[0]}]", loc[1:]
    if len(loc) >= 2 and loc[0] in ("slots", "walls") and isinstance(loc[1], int):
        entries = raw.get(loc[0])
        entry = entries[loc[1]] if isinstance(entries, list) and loc[1] < len(entries) else None
        if loc[0] == "slots" and isinstance(entry, dict) and type(entry.get("number")) is int and loc[2:3] != ("number",):
            return f"slot {entry['number']}", loc[2:]
        return f"[[{loc[0]}]] #{loc[1] + 1}", loc[2:]
    return "lot file", loc


def _message(error: dict, raw: dict) -> str:
    """One pydantic error as one line that names the element and the key."""
    where, rest = _element(tuple(error["loc"]), raw)
    keys = [k for k in rest if isinstance(k, str)]
    items = [k for k in rest if isinstance(k, int)]
    key = repr(keys[0]) if keys else ""
    what = f"{key} item {items[0] + 1}" if key and items else key
    kind = error["type"]
    if kind == "missing":
        return f"{where}: missing key {key}"
    if kind == "extra_forbidden":
        return f"{where}: unknown key(s) {key}"
    if kind == "value_error":
        return f"{where}: {error['ctx']['error']}"
    if kind.startswith(("greater_than", "less_than")) and abs(next(iter(error["ctx"].values()))) == MAX_COORDINATE_M:
        return f"{where}: {what} must be at most {MAX_COORDINATE_M:g} in size, got {shown(error.get('input'))}"
    return f"{where}: {what} {reason(error)}" if what else f"{where} {reason(error)}"


def _misspelt(error: dict, errors: list[dict], raw: dict) -> str:
    """With a missing key, the unknown keys of the same element: a misspelt key is both at once.

    pydantic reports the missing key and the unknown one as two errors; the
    first alone ("missing key 'opening'") hides that the file does say
    ``openning``. Each unknown key is named, with the missing key it is
    closest to (difflib) when there is one.
    """
    parent = tuple(error["loc"][:-1])
    missing = [e["loc"][-1] for e in errors if e["type"] == "missing" and tuple(e["loc"][:-1]) == parent]
    unknown = [e["loc"][-1] for e in errors if e["type"] == "extra_forbidden" and tuple(e["loc"][:-1]) == parent]
    if not unknown:
        return ""
    parts = []
    for key in unknown:
        close = difflib.get_close_matches(str(key), [str(m) for m in missing], n=1, cutoff=0.6)
        parts.append(f"{key!r}" + (f" (a misspelling of {close[0]!r}?)" if close else ""))
    return "; unknown key(s) " + ", ".join(parts)


def parse_lot_file(raw) -> LotFile:
    """Validate a lot file's contents (the parsed TOML) against the schema; LotError names the first problem.

    A missing key is named together with the unknown keys beside it (a misspelt key is both).
    """
    if not isinstance(raw, dict):
        raise LotError(f"lot file must be a table, got {type(raw).__name__}")
    try:
        return LotFile.model_validate(raw)
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        first = errors[0]
        extra = _misspelt(first, errors, raw) if first["type"] == "missing" else ""
        raise LotError(_message(first, raw) + extra) from None
