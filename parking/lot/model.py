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

from parking.errors import LotError, SlotError
from parking.geometry import Pose, wrap_angle
from parking.lot.checks import (
    check_approach, check_cars_fit, check_in_view, check_no_overlap, check_numbers, check_slots_inside,
    check_start, name_walls,
)
from parking.lot.schema import SlotFile, parse_lot_file
from parking.paths import SCENES

# Ways of parking each kind allows (Section 3.2).
WAYS_OF_PARKING = {"perpendicular": ("forward", "backward"), "parallel": ("parallel",)}
WAYS = ("forward", "backward", "parallel")
# Unit vectors of the compass sides, in the scene frame (x east, y north).
SIDES = {"east": (1.0, 0.0), "north": (0.0, 1.0), "west": (-1.0, 0.0), "south": (0.0, -1.0)}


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
        """The slot numbered ``number``; :class:`~parking.errors.SlotError` (a ValueError and a KeyError) if none.

        The package's one check of a slot number: an integer (not a bool, not a
        float) that the lot has.
        """
        if not isinstance(number, bool) and isinstance(number, (int, np.integer)):
            for s in self.slots:
                if s.number == int(number):
                    return s
        raise SlotError(f"lot {self.name!r} has no slot {number!r}; its slots are {_numbers_text(self.slots)}")

    def slot_numbers(self, values, what: str) -> tuple[int, ...]:
        """Distinct slot numbers of this lot, sorted; :class:`~parking.errors.SlotError` naming ``what`` and the
        bad entry otherwise (``occupied: slot 20 is not in lot 'paper_lot' (slots 1 to 14)``)."""
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise SlotError(f"{what} must be a list of slot numbers; got {values!r}")
        numbers = {s.number for s in self.slots}
        out = set()
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise SlotError(f"{what}: {v!r} is not a slot number")
            if int(v) not in numbers:
                raise SlotError(f"{what}: slot {int(v)} is not in lot {self.name!r} (slots {_numbers_text(self.slots)})")
            out.add(int(v))
        return tuple(sorted(out))

    def car_polygon(self, number: int) -> np.ndarray:
        """Footprint of a car parked in slot ``number``, centred, along the slot's long side."""
        slot = self.slot(number)
        (x0, y0), (x1, y1) = slot.polygon_m.min(axis=0), slot.polygon_m.max(axis=0)
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        long_along_x = (x1 - x0) >= (y1 - y0)
        half_x = (self.parked_car_length_m if long_along_x else self.parked_car_width_m) / 2
        half_y = (self.parked_car_width_m if long_along_x else self.parked_car_length_m) / 2
        return _rect(cx - half_x, cy - half_y, cx + half_x, cy + half_y)



def _numbers_text(slots) -> str:
    """``1 to 14``, or the numbers themselves when they are not a run."""
    numbers = sorted(s.number for s in slots)
    if numbers == list(range(numbers[0], numbers[-1] + 1)):
        return f"{numbers[0]} to {numbers[-1]}"
    return ", ".join(map(str, numbers))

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
    names = name_walls(outer_sides, f.walls)
    slots = [_slot(s, f.approach.distance_m) for s in f.slots]

    check_numbers(slots)
    slots.sort(key=lambda s: s.number)
    view = camera.view_m
    check_in_view(walls, names, slots, view)
    check_slots_inside(slots, interior, walls, names)
    check_no_overlap(slots)
    check_approach(slots, interior, walls, names, f.approach.distance_m)
    check_cars_fit(slots, f.parked_car.length_m, f.parked_car.width_m)
    check_start(start, interior, gap, walls, names, slots, view)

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
