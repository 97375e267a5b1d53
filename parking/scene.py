"""The parking lot as data: load, validate and describe a lot file.

Implements the scene of Section 3 of Celebi et al. (2021): walls and painted
slot lines (3.1), fourteen numbered slots, 1-4 and 11-14 perpendicular and
5-10 parallel (3.2), and an entrance that the slot numbering is ordered from.
The lot file (``data/scenes/*.toml``) is the single source of geometry; the
top-view image and the physics world are both derived from the ``Lot``
returned here.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .geometry import wrap_angle
from .paths import SCENES

SLOT_KINDS = ("perpendicular", "parallel")
# Ways of parking each kind allows (Section 3.2).
WAYS_OF_PARKING = {"perpendicular": ("forward", "backward"), "parallel": ("parallel",)}
WAYS = ("forward", "backward", "parallel")
# Unit vectors of the compass sides, in the scene frame (x east, y north).
SIDES = {"east": (1.0, 0.0), "north": (0.0, 1.0), "west": (-1.0, 0.0), "south": (0.0, -1.0)}
# Overlap area (m^2) below which two polygons only touch: slots share edges.
_AREA_TOLERANCE_M2 = 1e-9


class LotError(ValueError):
    """A lot file that cannot be used, with a message that says why."""


@dataclass(frozen=True)
class Pose:
    x_m: float
    y_m: float
    heading_rad: float

    def __post_init__(self):
        for name in ("x_m", "y_m", "heading_rad"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.x_m, self.y_m, self.heading_rad)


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
    resolution_px: int
    m_per_px: float
    offset_m: float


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

    def slot(self, number: int) -> Slot:
        for s in self.slots:
            if s.number == number:
                return s
        raise KeyError(f"lot {self.name!r} has no slot {number}; its slots are 1 to {len(self.slots)}")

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


def _as_float(value, where: str, key: str) -> float:
    try:
        return float(value)
    except OverflowError:
        raise LotError(f"{where}: {key!r} is too large a number, got an integer of {len(str(value))} digits") from None


class _Table:
    """A TOML table read with checks: every key is asked for once, extras are errors."""

    def __init__(self, raw, where: str):
        if not isinstance(raw, dict):
            raise LotError(f"{where} must be a table, got {type(raw).__name__}")
        self.raw, self.where, self.used = raw, where, set()

    def get(self, key, kind, default=None, required=True):
        self.used.add(key)
        if key not in self.raw:
            if required:
                raise LotError(f"{self.where}: missing key {key!r}")
            return default
        value = self.raw[key]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = _as_float(value, self.where, key)
        if kind is not None and (not isinstance(value, kind) or isinstance(value, bool) and kind is not bool):
            raise LotError(f"{self.where}: {key!r} must be {kind.__name__}, got {value!r}")
        if kind is float and not (math.isfinite(value) and abs(value) <= MAX_COORDINATE_M):
            raise LotError(f"{self.where}: {key!r} must be finite and at most {MAX_COORDINATE_M:g} in size, "
                           f"got {value!r}")
        return value

    def numbers(self, key, count):
        value = self.get(key, list)
        if len(value) != count or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise LotError(f"{self.where}: {key!r} must be a list of {count} numbers, got {value!r}")
        floats = [_as_float(v, self.where, key) for v in value]
        if not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE_M for v in floats):
            raise LotError(f"{self.where}: {key!r} must be finite numbers at most {MAX_COORDINATE_M:g} in size, "
                           f"got {value!r}")
        return floats

    def positive(self, key):
        value = self.get(key, float)
        if value <= 0:
            raise LotError(f"{self.where}: {key!r} must be positive, got {value!r}")
        return value

    def choice(self, key, options):
        value = self.get(key, str)
        if value not in options:
            raise LotError(f"{self.where}: {key!r} must be one of {', '.join(options)}; got {value!r}")
        return value

    def table(self, key):
        return _Table(self.get(key, dict), f"[{key}]")

    def done(self):
        extra = sorted(set(self.raw) - self.used)
        if extra:
            raise LotError(f"{self.where}: unknown key(s) {', '.join(map(repr, extra))}")


def _build(raw: dict, path: Path) -> Lot:
    top = _Table(raw, "lot file")
    name = top.get("name", str)
    description = top.get("description", str, default="", required=False)

    cam = top.table("camera")
    resolution_px = cam.get("resolution_px", int)
    if resolution_px < 8:
        raise LotError(f"[camera]: 'resolution_px' must be at least 8, got {resolution_px}")
    camera = Camera(resolution_px, cam.positive("m_per_px"), cam.get("offset_m", float))
    cam.done()

    bnd = top.table("boundary")
    half_m, wall_m = bnd.positive("half_size_m"), bnd.positive("wall_thickness_m")
    bnd.done()
    if wall_m >= half_m:
        raise LotError("[boundary]: 'wall_thickness_m' must be less than 'half_size_m'")
    inner_m = half_m - wall_m
    interior = (-inner_m, -inner_m, inner_m, inner_m)

    ent = top.table("entrance")
    ent_wall = ent.choice("wall", tuple(SIDES))
    ent_centre_m, ent_width_m = ent.get("centre_m", float), ent.positive("width_m")
    start = Pose(*ent.numbers("start_pose", 3))
    ent.done()
    if abs(ent_centre_m) + ent_width_m / 2 > inner_m:
        raise LotError("[entrance]: the gap does not fit in its wall")
    walls, gap = _outer_walls(half_m, wall_m, ent_wall, ent_centre_m, ent_width_m)

    lines_t = top.table("lines")
    line_width_m = lines_t.positive("width_m")
    lines_t.done()
    car = top.table("parked_car")
    car_length_m, car_width_m = car.positive("length_m"), car.positive("width_m")
    car.done()
    appr = top.table("approach")
    approach_m = appr.positive("distance_m")
    appr.done()

    for i, w in enumerate(top.get("walls", list, default=[], required=False)):
        wt = _Table(w, f"[[walls]] #{i + 1}")
        wt.get("name", str, required=False)
        walls.append(_checked_rect(wt, "rect_m"))
        wt.done()

    raw_slots = top.get("slots", list)
    slots = [_slot(_Table(s, f"[[slots]] #{i + 1}"), approach_m) for i, s in enumerate(raw_slots)]
    top.done()

    _check_numbers(slots)
    slots.sort(key=lambda s: s.number)
    _check_slots_inside(slots, interior, walls)
    _check_no_overlap(slots)
    if not (_inside(interior, start.x_m, start.y_m) or _point_in_rect(gap, start.x_m, start.y_m)):
        raise LotError(f"[entrance]: start_pose ({start.x_m}, {start.y_m}) is not inside the lot")

    # Neighbouring slots share a side: paint it once.
    lines, seen = [], set()
    for poly in (p for s in slots for p in _slot_lines(s, line_width_m)):
        key = tuple(np.round(poly, 9).ravel())
        if key not in seen:
            seen.add(key)
            lines.append(poly)
    lines = tuple(lines)
    return Lot(
        name=name, description=description, camera=camera, interior_m=interior,
        walls=tuple(walls), lines=lines, slots=tuple(slots), entrance_polygon_m=gap,
        start_pose=start, parked_car_length_m=car_length_m, parked_car_width_m=car_width_m,
        line_width_m=line_width_m, source=path,
    )


def _checked_rect(t: _Table, key: str) -> np.ndarray:
    x0, y0, x1, y1 = t.numbers(key, 4)
    if not (x0 < x1 and y0 < y1):
        raise LotError(f"{t.where}: {key!r} must be [x_min, y_min, x_max, y_max] with min < max, got {[x0, y0, x1, y1]}")
    return _rect(x0, y0, x1, y1)


def _slot(t: _Table, approach_m: float) -> Slot:
    number = t.get("number", int)
    t.where = f"slot {number}"
    kind = t.choice("kind", SLOT_KINDS)
    polygon = _checked_rect(t, "rect_m")
    opening = t.choice("opening", tuple(SIDES))
    travel = t.choice("travel", tuple(SIDES))
    t.done()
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
    """Four outer walls as rectangles, with the entrance gap cut out of one."""
    h, i = half_m, half_m - wall_m
    full = {
        "south": (-h, -h, h, -i), "north": (-h, i, h, h),
        "west": (-h, -i, -i, i), "east": (i, -i, h, i),
    }
    walls = []
    lo, hi = centre_m - width_m / 2, centre_m + width_m / 2
    for name, (x0, y0, x1, y1) in full.items():
        if name != side:
            walls.append(_rect(x0, y0, x1, y1))
        elif name in ("west", "east"):
            walls += [_rect(x0, y0, x1, lo), _rect(x0, hi, x1, y1)]
            gap = _rect(x0, lo, x1, hi)
        else:
            walls += [_rect(x0, y0, lo, y1), _rect(hi, y0, x1, y1)]
            gap = _rect(lo, y0, hi, y1)
    return walls, gap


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


def _check_slots_inside(slots, interior, walls) -> None:
    for s in slots:
        for x, y in s.polygon_m:
            if not _inside(interior, x, y):
                raise LotError(
                    f"slot {s.number} is outside the walls: its corner ({x:g}, {y:g}) lies outside "
                    f"the interior x in [{interior[0]:g}, {interior[2]:g}], y in [{interior[1]:g}, {interior[3]:g}]"
                )
        for w in walls:
            area = overlap_area(s.polygon_m, w)
            if area > _AREA_TOLERANCE_M2:
                raise LotError(f"slot {s.number} runs into a wall (overlap {area:.4g} m^2)")


def _check_no_overlap(slots) -> None:
    for i, a in enumerate(slots):
        for b in slots[i + 1:]:
            area = overlap_area(a.polygon_m, b.polygon_m)
            if area > _AREA_TOLERANCE_M2:
                raise LotError(f"slots {a.number} and {b.number} overlap (by {area:.4g} m^2)")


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
