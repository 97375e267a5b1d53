"""The parking lot as data: load, validate and describe a lot file.

Implements the scene of Section 3 of Celebi et al. (2021): walls and painted
slot lines (3.1), fourteen numbered slots, 1-4 and 11-14 perpendicular and
5-10 parallel (3.2), and an entrance that the slot numbering is ordered from.
The lot file (``data/scenes/*.toml``) is the single source of geometry; the
top-view image and the physics world are both derived from the ``Lot``
returned here.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

from parking.errors import LotError, SlotError
from parking.geometry import wrap_angle
from parking.paths import SCENES
from parking.validation import reason, shown

SLOT_KINDS = ("perpendicular", "parallel")
# Ways of parking each kind allows (Section 3.2).
WAYS_OF_PARKING = {"perpendicular": ("forward", "backward"), "parallel": ("parallel",)}
WAYS = ("forward", "backward", "parallel")
# Unit vectors of the compass sides, in the scene frame (x east, y north).
SIDES = {"east": (1.0, 0.0), "north": (0.0, 1.0), "west": (-1.0, 0.0), "south": (0.0, -1.0)}
# Overlap area (m^2) below which two polygons only touch: slots share edges.
_AREA_TOLERANCE_M2 = 1e-9


@dataclass(frozen=True)
class Pose:
    """A pose in the scene frame: position in metres, heading in radians counter-clockwise from east.

    It unpacks and converts like the tuple ``(x_m, y_m, heading_rad)``
    (``x, y, h = pose``, ``np.asarray(pose)``), so that every function that
    takes a pose as a tuple takes the package's own ``Pose`` too.
    """

    x_m: float
    y_m: float
    heading_rad: float

    def __post_init__(self):
        for name in ("x_m", "y_m", "heading_rad"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.x_m, self.y_m, self.heading_rad)

    def __iter__(self):
        return iter(self.as_tuple())

    def __len__(self) -> int:
        return 3

    def __array__(self, dtype=None, copy=None):
        return np.array(self.as_tuple(), dtype=dtype)


@dataclass(frozen=True)
class Slot:
    """One parking slot.

    ``polygon_m`` is a (4, 2) array of (x, y) corners, counter-clockwise.
    ``poses`` maps each way of parking the slot allows to the robot's target
    pose (centre of the slot, heading for that way). ``approach`` is where the
    planner's path ends: in front of the slot's mouth, heading along the
    direction of travel.
    """

    number: int
    kind: str
    polygon_m: np.ndarray = field(repr=False)
    opening: str
    travel: str
    poses: dict[str, Pose]
    approach: Pose

    @property
    def centre_m(self) -> tuple[float, float]:
        c = self.polygon_m.mean(axis=0)
        return (float(c[0]), float(c[1]))

    @property
    def ways_of_parking(self) -> tuple[str, ...]:
        return WAYS_OF_PARKING[self.kind]


@dataclass(frozen=True)
class Camera:
    """The lot's top-view camera: Eq. 8's scaling and offset for an image ``resolution_px`` a side.

    The paper's camera is 512 px at 0.01075269 m/px with a 2.74 m offset
    (``data/scenes/paper_lot.toml``); another lot states its own.
    """

    resolution_px: int
    m_per_px: float
    offset_m: float

    @property
    def view_m(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) in metres of the floor the image covers, pixel edges included."""
        from parking.lot.gridmap import GridMap  # Eq. 8 lives there; gridmap does not import the scene

        frame = GridMap(np.zeros((1, 1), np.uint8), self.m_per_px, self.offset_m)
        edge = self.resolution_px - 0.5
        (x0, y1), (x1, y0) = frame.to_world(np.array([[-0.5, -0.5], [edge, edge]]))
        return float(x0), float(y0), float(x1), float(y1)


@dataclass(frozen=True)
class Lot:
    """A validated parking lot. Every polygon is an (N, 2) array in metres."""

    name: str
    description: str
    camera: Camera
    interior_m: tuple[float, float, float, float]  # x_min, y_min, x_max, y_max inside the outer walls
    walls: tuple[np.ndarray, ...] = field(repr=False)
    lines: tuple[np.ndarray, ...] = field(repr=False)
    slots: tuple[Slot, ...] = field(repr=False)
    entrance_polygon_m: np.ndarray = field(repr=False)
    start_pose: Pose
    parked_car_length_m: float
    parked_car_width_m: float
    line_width_m: float
    source: Path | None = None
    wall_names: tuple[str, ...] = field(default=(), repr=False)  # how messages name each of ``walls``

    def slot(self, number: int) -> Slot:
        """The slot numbered ``number``; :class:`~parking.errors.SlotError` (a ValueError and a KeyError) if none."""
        for s in self.slots:
            if s.number == number:
                return s
        raise SlotError(f"lot {self.name!r} has no slot {number}; its slots are 1 to {len(self.slots)}")

    def car_polygon(self, number: int) -> np.ndarray:
        """Footprint of a car parked in slot ``number``, centred, along the slot's long side."""
        slot = self.slot(number)
        (x0, y0), (x1, y1) = slot.polygon_m.min(axis=0), slot.polygon_m.max(axis=0)
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        long_along_x = (x1 - x0) >= (y1 - y0)
        half_x = (self.parked_car_length_m if long_along_x else self.parked_car_width_m) / 2
        half_y = (self.parked_car_width_m if long_along_x else self.parked_car_length_m) / 2
        return _rect(cx - half_x, cy - half_y, cx + half_x, cy + half_y)


# ---------------------------------------------------------------- loading


def load_lot(path_or_name: str | Path = "paper") -> Lot:
    """Load and validate a lot: a path to a TOML file, or a name in ``data/scenes``.

    ``"paper"`` names ``data/scenes/paper_lot.toml``. Every problem raises
    :class:`LotError` (or ``FileNotFoundError`` for a missing file) with a
    message naming the file and what is wrong.
    """
    path = _resolve(path_or_name)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise LotError(f"{path}: malformed TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise LotError(f"{path}: not a UTF-8 text file: {exc}") from None
    except RecursionError:
        raise LotError(f"{path}: malformed TOML: values nested too deeply") from None
    try:
        lot = _build(raw, path)
    except LotError as exc:
        raise LotError(f"{path}: {exc}") from None
    return lot


def lot_from_dict(raw: dict, source: Path | None = None) -> Lot:
    """Validate and build a lot from a lot file's parsed contents (what ``tomllib`` returns).

    The same checks as :func:`load_lot`; the generator (:mod:`parking.lot.generate`) uses it.
    """
    return _build(raw, source)


def _resolve(path_or_name: str | Path) -> Path:
    candidate = Path(path_or_name)
    if candidate.suffix == ".toml" or candidate.exists() or len(candidate.parts) > 1:
        if not candidate.is_file():
            raise FileNotFoundError(f"lot file not found: {candidate}")
        return candidate
    name = str(path_or_name)
    for stem in (f"{name}_lot", name):
        p = SCENES / f"{stem}.toml"
        if p.is_file():
            return p
    known = sorted(p.stem.removesuffix("_lot") for p in SCENES.glob("*.toml"))
    raise FileNotFoundError(f"no lot named {name!r} in {SCENES}; known lots: {', '.join(known) or 'none'}")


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
    """Write :func:`lot_json_schema` as JSON: ``python -c "import parking.lot.model as s; s.write_lot_schema()"``."""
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


def _build(raw: dict, path: Path | None) -> Lot:
    f = parse_lot_file(raw)
    camera = Camera(f.camera.resolution_px, f.camera.m_per_px, f.camera.offset_m)
    half_m, wall_m = f.boundary.half_size_m, f.boundary.wall_thickness_m
    if wall_m >= half_m:
        raise LotError("[boundary]: 'wall_thickness_m' must be less than 'half_size_m'")
    inner_m = half_m - wall_m
    interior = (-inner_m, -inner_m, inner_m, inner_m)

    ent = f.entrance
    start = Pose(*ent.start_pose)
    if abs(ent.centre_m) + ent.width_m / 2 > inner_m:
        raise LotError("[entrance]: the gap does not fit in its wall")
    walls, gap, outer_sides = _outer_walls(half_m, wall_m, ent.wall, ent.centre_m, ent.width_m)
    walls += [_rect(*w.rect_m) for w in f.walls]
    names = _wall_names(outer_sides, f.walls)
    slots = [_slot(s, f.approach.distance_m) for s in f.slots]

    _check_numbers(slots)
    slots.sort(key=lambda s: s.number)
    view = camera.view_m
    _check_in_view(walls, names, slots, view)
    _check_slots_inside(slots, interior, walls, names)
    _check_no_overlap(slots)
    _check_approach(slots, interior, walls, names, f.approach.distance_m)
    _check_cars_fit(slots, f.parked_car.length_m, f.parked_car.width_m)
    _check_start(start, interior, gap, walls, names, slots, view)

    # Neighbouring slots share a side: paint it once.
    lines, seen = [], set()
    for poly in (p for s in slots for p in _slot_lines(s, f.lines.width_m)):
        key = tuple(np.round(poly, 9).ravel())
        if key not in seen:
            seen.add(key)
            lines.append(poly)
    lines = tuple(lines)
    return Lot(
        name=f.name, description=f.description, camera=camera, interior_m=interior,
        walls=tuple(walls), lines=lines, slots=tuple(slots), entrance_polygon_m=gap,
        start_pose=start, parked_car_length_m=f.parked_car.length_m, parked_car_width_m=f.parked_car.width_m,
        line_width_m=f.lines.width_m, source=path, wall_names=tuple(names),
    )


def _slot(s: SlotFile, approach_m: float) -> Slot:
    number, kind, opening, travel = s.number, s.kind, s.opening, s.travel
    polygon = _rect(*s.rect_m)
    n = np.array(SIDES[opening])
    d = np.array(SIDES[travel])
    if abs(float(n @ d)) > 1e-9:
        raise LotError(f"slot {number}: 'travel' ({travel}) must run along the opening side ({opening}), not across it")
    (x0, y0), (x1, y1) = polygon.min(axis=0), polygon.max(axis=0)
    centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
    half_depth = (y1 - y0) / 2 if opening in ("north", "south") else (x1 - x0) / 2
    mouth = centre + n * half_depth
    out_heading = math.atan2(n[1], n[0])
    travel_heading = math.atan2(d[1], d[0])
    if kind == "perpendicular":
        # Forward: nose first, facing the back of the slot; backward: tail first.
        poses = {
            "forward": Pose(centre[0], centre[1], wrap_angle(out_heading + math.pi)),
            "backward": Pose(centre[0], centre[1], out_heading),
        }
    else:
        poses = {"parallel": Pose(centre[0], centre[1], travel_heading)}
    a = mouth + n * approach_m
    return Slot(number, kind, polygon, opening, travel, poses, Pose(a[0], a[1], travel_heading))


def _rect(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def _outer_walls(half_m, wall_m, side, centre_m, width_m):
    """Four outer walls as rectangles, with the entrance gap cut out of one; the gap; each wall's side."""
    h, i = half_m, half_m - wall_m
    full = {
        "south": (-h, -h, h, -i), "north": (-h, i, h, h),
        "west": (-h, -i, -i, i), "east": (i, -i, h, i),
    }
    walls, sides = [], []
    lo, hi = centre_m - width_m / 2, centre_m + width_m / 2
    for name, (x0, y0, x1, y1) in full.items():
        if name != side:
            walls.append(_rect(x0, y0, x1, y1))
            sides.append(name)
        elif name in ("west", "east"):
            walls += [_rect(x0, y0, x1, lo), _rect(x0, hi, x1, y1)]
            sides += [f"{name}, south of the entrance", f"{name}, north of the entrance"]
            gap = _rect(x0, lo, x1, hi)
        else:
            walls += [_rect(x0, y0, lo, y1), _rect(hi, y0, x1, y1)]
            sides += [f"{name}, west of the entrance", f"{name}, east of the entrance"]
            gap = _rect(lo, y0, hi, y1)
    return walls, gap, sides


def _slot_lines(slot: Slot, width_m: float) -> list[np.ndarray]:
    """Painted lines centred on every side of the slot except its opening."""
    (x0, y0), (x1, y1) = slot.polygon_m.min(axis=0), slot.polygon_m.max(axis=0)
    w = width_m / 2
    sides = {
        "south": _rect(x0 - w, y0 - w, x1 + w, y0 + w), "north": _rect(x0 - w, y1 - w, x1 + w, y1 + w),
        "west": _rect(x0 - w, y0 - w, x0 + w, y1 + w), "east": _rect(x1 - w, y0 - w, x1 + w, y1 + w),
    }
    return [poly for side, poly in sides.items() if side != slot.opening]


def _check_numbers(slots: list[Slot]) -> None:
    numbers = [s.number for s in slots]
    if not numbers:
        raise LotError("the lot has no slots")
    repeated = sorted({n for n in numbers if numbers.count(n) > 1})
    expected = set(range(1, len(numbers) + 1))
    missing = sorted(expected - set(numbers))
    stray = sorted(set(numbers) - expected)
    problems = []
    if repeated:
        problems.append(f"repeated {repeated}")
    if missing:
        problems.append(f"missing {missing}")
    if stray:
        problems.append(f"out of range {stray}")
    if problems:
        raise LotError(f"slot numbers must be 1 to {len(numbers)}, each once: {'; '.join(problems)}")


def _inside(rect, x, y) -> bool:
    x0, y0, x1, y1 = rect
    return x0 - 1e-12 <= x <= x1 + 1e-12 and y0 - 1e-12 <= y <= y1 + 1e-12


def _point_in_rect(poly, x, y) -> bool:
    (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
    return _inside((x0, y0, x1, y1), x, y)


def _check_slots_inside(slots, interior, walls, names) -> None:
    for s in slots:
        for x, y in s.polygon_m:
            if not _inside(interior, x, y):
                raise LotError(
                    f"slot {s.number} is outside the walls: its corner ({x:g}, {y:g}) lies outside "
                    f"the interior x in [{interior[0]:g}, {interior[2]:g}], y in [{interior[1]:g}, {interior[3]:g}]"
                )
        for i, w in enumerate(walls):
            area = overlap_area(s.polygon_m, w)
            if area > _AREA_TOLERANCE_M2:
                raise LotError(f"slot {s.number} runs into {names[i]} "
                               f"(overlap {area:.4g} m^2)")


def _check_approach(slots, interior, walls, names, distance_m) -> None:
    """Every slot reachable through its opening: the way out to its approach point is open floor.

    The approach point, ``[approach] distance_m`` in front of the slot's mouth,
    is where the planned path ends. A slot whose opening faces a wall (or the
    outside, or another slot) would otherwise load and fail only when the robot
    is sent there, as "no path from the start to the slot".
    """
    for s in slots:
        x, y = s.approach.x_m, s.approach.y_m
        where = (f"slot {s.number}: its approach point ({x:.4g}, {y:.4g}) m, [approach] distance_m = "
                 f"{distance_m:g} m in front of its {s.opening} opening,")
        if not _inside(interior, x, y):
            raise LotError(f"{where} lies outside the walls: the robot cannot reach the slot; "
                           f"turn its opening towards an aisle")
        # The way from the mouth to the approach point runs along one axis (the opening is a compass side).
        (sx0, sy0), (sx1, sy1) = s.polygon_m.min(axis=0), s.polygon_m.max(axis=0)
        mx, my = {"north": ((sx0 + sx1) / 2, sy1), "south": ((sx0 + sx1) / 2, sy0),
                  "east": (sx1, (sy0 + sy1) / 2), "west": (sx0, (sy0 + sy1) / 2)}[s.opening]
        lo_x, hi_x, lo_y, hi_y = min(mx, x), max(mx, x), min(my, y), max(my, y)
        for i, w in enumerate(walls):
            x0, y0, x1, y1 = _rect_of(w)
            along_y = s.opening in ("north", "south")
            crosses = (x0 < mx < x1 and lo_y < y1 and y0 < hi_y) if along_y else \
                (y0 < my < y1 and lo_x < x1 and x0 < hi_x)
            if crosses:
                raise LotError(f"{where} lies beyond {names[i]}, which its opening faces: the robot cannot "
                               f"reach the slot; turn its opening towards an aisle or move the wall")
        for other in slots:
            if other is not s and _point_in_rect(other.polygon_m, x, y):
                raise LotError(f"{where} lies in slot {other.number}: the robot would have to cross that "
                               f"slot to reach it; turn its opening towards an aisle")


def _check_no_overlap(slots) -> None:
    for i, a in enumerate(slots):
        for b in slots[i + 1:]:
            area = overlap_area(a.polygon_m, b.polygon_m)
            if area > _AREA_TOLERANCE_M2:
                raise LotError(f"slots {a.number} and {b.number} overlap (by {area:.4g} m^2)")


def _rect_of(poly) -> tuple[float, float, float, float]:
    (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
    return float(x0), float(y0), float(x1), float(y1)


def _view_text(view) -> str:
    return f"x in [{view[0]:.4g}, {view[2]:.4g}], y in [{view[1]:.4g}, {view[3]:.4g}] m"


def _wall_names(outer_sides, wall_files) -> list[str]:
    """How a message names each wall: the outer ones by their side, the interior ones by their entry and name."""
    names = []
    for side in outer_sides:  # "west" or "west, south of the entrance"
        wall, _, part = side.partition(", ")
        names.append(f"the {wall} outer wall" + (f" ({part})" if part else "") + " of [boundary]")
    return names + [f"[[walls]] #{k + 1}" + (f" ({w.name!r})" if w.name else "") for k, w in enumerate(wall_files)]


def _check_in_view(walls, names, slots, view) -> None:
    """Every wall and every slot inside the camera's image: what it does not see, the planner cannot avoid."""
    for i, w in enumerate(walls):
        x0, y0, x1, y1 = _rect_of(w)
        if not (_inside(view, x0, y0) and _inside(view, x1, y1)):
            what = names[i]
            raise LotError(f"{what} reaches outside the camera's view ({_view_text(view)}): its rect "
                           f"[{x0:g}, {y0:g}, {x1:g}, {y1:g}] would be invisible to the planner; "
                           f"widen [camera] or move the wall")
    for s in slots:
        for x, y in s.polygon_m:
            if not _inside(view, x, y):
                raise LotError(f"slot {s.number} is partly outside the camera's view ({_view_text(view)}): "
                               f"its corner ({x:g}, {y:g}) is not in the image")


def _check_cars_fit(slots, length_m: float, width_m: float) -> None:
    """A parked car, long side along the slot's long side, fits inside every slot."""
    for s in slots:
        x0, y0, x1, y1 = _rect_of(s.polygon_m)
        short, long_ = sorted((x1 - x0, y1 - y0))
        if length_m > long_ + 1e-12 or width_m > short + 1e-12:
            raise LotError(f"slot {s.number} ({long_:g} m x {short:g} m) is too small for the [parked_car] "
                           f"({length_m:g} m x {width_m:g} m): a parked car would stick out of it")


def _check_start(start: Pose, interior, gap, walls, names, slots, view) -> None:
    """The start pose: inside the lot (or its entrance), in the camera's view, on open floor."""
    x, y = start.x_m, start.y_m
    if not (_inside(interior, x, y) or _point_in_rect(gap, x, y)):
        raise LotError(f"[entrance]: start_pose ({x}, {y}) is not inside the lot")
    if not _inside(view, x, y):
        raise LotError(f"[entrance]: start_pose ({x}, {y}) is outside the camera's view ({_view_text(view)})")
    for i, w in enumerate(walls):
        x0, y0, x1, y1 = _rect_of(w)
        if x0 < x < x1 and y0 < y < y1:
            raise LotError(f"[entrance]: start_pose ({x}, {y}) lies inside {names[i]}")
    for s in slots:
        x0, y0, x1, y1 = _rect_of(s.polygon_m)
        if x0 < x < x1 and y0 < y < y1:
            raise LotError(f"[entrance]: start_pose ({x}, {y}) lies in slot {s.number}, where a car may be parked")


# ---------------------------------------------------------------- geometry


def polygon_area(poly: np.ndarray) -> float:
    """Shoelace area of a simple polygon (positive when counter-clockwise)."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def overlap_area(a: np.ndarray, b: np.ndarray) -> float:
    """Area of the intersection of two convex polygons (Sutherland-Hodgman clipping)."""
    out = [tuple(p) for p in a]
    clip = [tuple(p) for p in b]
    if polygon_area(b) < 0:
        clip = clip[::-1]
    for k in range(len(clip)):
        (cx0, cy0), (cx1, cy1) = clip[k], clip[(k + 1) % len(clip)]

        def side(p):  # > 0: left of the clip edge, i.e. inside a CCW polygon
            return (cx1 - cx0) * (p[1] - cy0) - (cy1 - cy0) * (p[0] - cx0)

        src, out = out, []
        for j in range(len(src)):
            p, q = src[j], src[(j + 1) % len(src)]
            sp, sq = side(p), side(q)
            if sp >= 0:
                out.append(p)
            if (sp >= 0) != (sq >= 0):
                t = sp / (sp - sq)
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        if not out:
            return 0.0
    return abs(polygon_area(np.array(out)))
