"""Parking lots of the paper's kind, generated from a seed (a parameterised family).

The paper's lot (Section 3, :mod:`parking.lot.model`) is a square walled lot with
one entrance, rows of perpendicular slots along two walls and an island whose
two faces carry parallel slots, laid out as a one-way U and numbered in the
order the robot meets them. :func:`generate_lot` makes more of the same kind:

* **bands**, north to south in a canonical frame whose entrance is in the west
  wall: a row of slots along the north wall, then ``islands`` islands (0 to 3)
  with a row of slots on each face, then a row along the south wall, with an
  aisle of ``aisle_m`` between each two. Each row is perpendicular or
  parallel, so parallel rows may face perpendicular ones across an aisle (the
  paper: perpendicular rows along the walls, parallel faces on the island);
* **a one-way serpentine**: the entrance opens onto the northmost aisle; the
  first island is joined to the entrance wall and leaves a gap of ``gap_m`` at
  the far end, the second is joined to the far wall, and so on, so that there
  is one route through the lot (the paper's U is one island);
* **numbering** by distance along that route from the entrance (``numbering =
  "distance"``), or row by row in the order the route meets the rows, each row
  along the direction of travel (``"rows"``, the paper's grouping);
* the whole layout is then turned so that the entrance is in the
  ``entrance`` wall;
* **a camera** centred on the lot that sees all of it with a margin: at Eq. 8's
  scale (0.01075269 m/px, so the image grows with the lot) unless a
  ``resolution_px`` is stated, in which case the pixel grows instead. Eq. 8's
  offset is chosen so that the image is centred on the lot.

Every parameter not given is drawn from a :class:`numpy.random.Generator`
seeded with ``seed``, in a fixed order, so a seed always gives the same lot
(and a parameter given never changes how the others are drawn). Draws that
would give a lot outside the family's bounds (4 to 12 m across, 6 to 40
slots) are drawn again from the same generator. The result goes through the
loader's checks (:func:`parking.lot.model.lot_from_dict`), so every generated lot
is a valid lot; :func:`lot_toml` writes it as a lot file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from parking.lot.gridmap import PAPER_M_PER_PX
from parking.lot.model import Lot, lot_from_dict

ROW_KINDS = ("perpendicular", "parallel")
SIDE_NAMES = ("east", "north", "west", "south")  # counter-clockwise: a quarter turn moves one place on
MIN_SIZE_M, MAX_SIZE_M = 4.0, 12.0
MIN_SLOTS, MAX_SLOTS = 6, 40
CAMERA_MARGIN_PX = 6  # floor round the outer walls in the image, px each side (the paper's: 4 to 6)
_DECIMALS = 6  # lengths in the file, metres: 1 µm


@dataclass(frozen=True)
class LotParams:
    """One member of the family. Lengths in metres; see the module's docstring.

    ``north_row``/``south_row`` are the rows along those walls and
    ``island_faces`` the rows on each island's north and south faces
    (``(north, south)`` per island): a slot kind, or ``None`` for no row.
    ``slots`` caps the number of slots (rows are shortened evenly from their
    far ends). ``size_m`` is the outer size of the square lot; the aisles share
    any height the bands leave over.
    """

    size_m: float
    islands: int
    north_row: str | None
    south_row: str | None
    island_faces: tuple[tuple[str | None, str | None], ...]
    slots: int
    entrance: str = "west"
    numbering: str = "distance"
    aisle_m: float = 1.27
    gap_m: float = 1.27
    end_margin_m: float = 1.27
    perpendicular_width_m: float = 0.65
    perpendicular_depth_m: float = 0.75
    parallel_length_m: float = 0.90
    parallel_depth_m: float = 0.55
    curb_m: float = 0.10
    wall_m: float = 0.08
    line_m: float = 0.03
    entrance_width_m: float = 0.80
    car_length_m: float = 0.455
    car_width_m: float = 0.381
    m_per_px: float | None = PAPER_M_PER_PX
    resolution_px: int | None = None

    def __post_init__(self):
        if self.islands not in (0, 1, 2, 3):
            raise ValueError(f"islands must be 0 to 3; got {self.islands!r}")
        if len(self.island_faces) != self.islands:
            raise ValueError(f"island_faces must give (north, south) rows for each of the {self.islands} islands")
        for row in (self.north_row, self.south_row, *(k for pair in self.island_faces for k in pair)):
            if row is not None and row not in ROW_KINDS:
                raise ValueError(f"a row must be one of {', '.join(ROW_KINDS)} or None; got {row!r}")
        if self.entrance not in SIDE_NAMES:
            raise ValueError(f"entrance must be one of {', '.join(SIDE_NAMES)}; got {self.entrance!r}")
        if self.numbering not in ("distance", "rows"):
            raise ValueError(f"numbering must be 'distance' or 'rows'; got {self.numbering!r}")
        if (self.m_per_px is None) == (self.resolution_px is None):
            raise ValueError("give the camera's m_per_px or its resolution_px, not both or neither")
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name.endswith("_m") and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{f.name} must be a positive length in metres; got {v!r}")
        if self.resolution_px is not None and not (isinstance(self.resolution_px, int) and self.resolution_px >= 64):
            raise ValueError(f"resolution_px must be an integer >= 64; got {self.resolution_px!r}")


# ---------------------------------------------------------------- drawing the parameters


def draw_params(seed: int, **given) -> LotParams:
    """The seed's parameters, with ``given`` ones fixed (any field of :class:`LotParams`)."""
    unknown = sorted(set(given) - {f.name for f in fields(LotParams)})
    if unknown:
        raise ValueError(f"unknown lot parameter(s) {', '.join(unknown)}; known: "
                         f"{', '.join(f.name for f in fields(LotParams))}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a whole number >= 0; got {seed!r}")
    rng = np.random.default_rng(int(seed))
    for _ in range(200):
        p = _draw_once(rng, given)
        capacity = sum(_row_capacity(p))
        size_ok = MIN_SIZE_M - 1e-9 <= p.size_m <= MAX_SIZE_M + 1e-9 or "size_m" in given
        if size_ok and capacity >= min(MIN_SLOTS, given.get("slots", MIN_SLOTS)) and p.slots <= capacity:
            return p
        if "slots" not in given and size_ok and capacity >= MIN_SLOTS:
            return replace(p, slots=capacity)
    raise ValueError(f"no lot of the family fits the given parameters {given} (seed {seed})")


def _draw_once(rng: np.random.Generator, given: dict) -> LotParams:
    def pick(name, draw):
        value = draw()  # always drawn, so a given parameter leaves the others' draws alone
        return given.get(name, value)

    islands = pick("islands", lambda: int(rng.integers(0, 4)))
    face = lambda: ROW_KINDS[int(rng.random() < 0.3)]  # noqa: E731 - mostly parallel, as the paper's island
    wall_row = lambda: ROW_KINDS[int(rng.random() < 0.2)]  # noqa: E731 - mostly perpendicular
    north_row = pick("north_row", wall_row)
    south_row = pick("south_row", wall_row)
    faces = [(face(), face()) for _ in range(3)]
    island_faces = given.get("island_faces", tuple(faces[:islands]))
    d = {
        "entrance": pick("entrance", lambda: SIDE_NAMES[int(rng.integers(0, 4))]),
        "aisle_m": pick("aisle_m", lambda: round(float(rng.uniform(1.2, 1.5)), 3)),
        "perpendicular_width_m": pick("perpendicular_width_m", lambda: round(float(rng.uniform(0.62, 0.75)), 3)),
        "perpendicular_depth_m": pick("perpendicular_depth_m", lambda: round(float(rng.uniform(0.70, 0.85)), 3)),
        "parallel_length_m": pick("parallel_length_m", lambda: round(float(rng.uniform(0.88, 1.00)), 3)),
        "parallel_depth_m": pick("parallel_depth_m", lambda: round(float(rng.uniform(0.52, 0.60)), 3)),
        "curb_m": pick("curb_m", lambda: round(float(rng.uniform(0.08, 0.15)), 3)),
        "wall_m": pick("wall_m", lambda: round(float(rng.uniform(0.06, 0.10)), 3)),
        "line_m": pick("line_m", lambda: round(float(rng.uniform(0.02, 0.04)), 3)),
    }
    d["gap_m"] = pick("gap_m", lambda: round(max(d["aisle_m"], float(rng.uniform(1.2, 1.4))), 3))
    # Floor between a row's ends and the walls: with islands the route turns there; without, the
    # robot only needs room to start and to pass the last slot.
    margin = (0.6, 1.0) if islands == 0 else (0.9, 1.3)
    d["end_margin_m"] = pick("end_margin_m", lambda: round(float(rng.uniform(*margin)), 3))
    spare = float(rng.uniform(1.0, 1.2))  # how much roomier than its bands the lot is
    slots_drawn = int(rng.integers(MIN_SLOTS, MAX_SLOTS + 1))
    base = LotParams(size_m=MAX_SIZE_M, islands=islands, north_row=north_row, south_row=south_row,
                     island_faces=tuple(tuple(f) for f in island_faces), slots=MAX_SLOTS,
                     **{k: v for k, v in given.items() if k not in ("size_m", "slots", "islands", "north_row",
                                                                 "south_row", "island_faces")
                        and k not in d}, **d)
    if "size_m" in given:
        size = given["size_m"]
    else:
        size = max(MIN_SIZE_M, round(_bands_height(base) * spare + 2 * base.wall_m, 3))
    p = replace(base, size_m=size, slots=MAX_SLOTS)
    return replace(p, slots=given.get("slots", min(slots_drawn, sum(_row_capacity(p)))))


# ---------------------------------------------------------------- the layout, canonical frame


def _depth(p: LotParams, kind: str | None) -> float:
    return 0.0 if kind is None else p.perpendicular_depth_m if kind == "perpendicular" else p.parallel_depth_m


def _pitch(p: LotParams, kind: str) -> float:
    return p.perpendicular_width_m if kind == "perpendicular" else p.parallel_length_m


def _bands_height(p: LotParams) -> float:
    """Floor the rows, islands and aisles need, wall to wall, before any spare room."""
    islands = sum(_depth(p, a) + _depth(p, b) + p.curb_m for a, b in p.island_faces)
    return _depth(p, p.north_row) + _depth(p, p.south_row) + islands + (p.islands + 1) * p.aisle_m


def _rows(p: LotParams) -> list[dict]:
    """Every row of slots in the canonical frame (entrance in the west wall), north to south.

    A row: its kind, the aisle it opens onto (0 = northmost), its opening side,
    the y of its mouth and back, and the x range it may fill.
    """
    inner = p.size_m / 2 - p.wall_m
    aisle = p.aisle_m + (2 * inner - _bands_height(p)) / (p.islands + 1)  # aisles share the spare height
    rows, y = [], inner
    x_lo, x_hi = -inner + p.end_margin_m, inner - p.end_margin_m
    if p.islands:
        x_lo, x_hi = -inner + max(p.end_margin_m, p.gap_m), inner - max(p.end_margin_m, p.gap_m)
    if p.north_row:
        rows.append(dict(kind=p.north_row, aisle=0, opening="south", back=y, mouth=y - _depth(p, p.north_row)))
    y -= _depth(p, p.north_row)
    islands = []
    for i, (north, south) in enumerate(p.island_faces):
        y -= aisle
        if north:
            rows.append(dict(kind=north, aisle=i, opening="north", mouth=y, back=y - _depth(p, north)))
        y -= _depth(p, north)
        joined_west = i % 2 == 0
        x0, x1 = (-inner, inner - p.gap_m) if joined_west else (-inner + p.gap_m, inner)
        islands.append((f"island {i + 1} curb", [x0, y - p.curb_m, x1, y]))
        y -= p.curb_m
        if south:
            rows.append(dict(kind=south, aisle=i + 1, opening="south", back=y, mouth=y - _depth(p, south)))
        y -= _depth(p, south)
    y -= aisle
    if p.south_row:
        rows.append(dict(kind=p.south_row, aisle=p.islands, opening="north", mouth=y,
                         back=y - _depth(p, p.south_row)))
    for r in rows:
        r["x_range"] = (x_lo, x_hi)
    return rows, islands, aisle, inner


def _row_capacity(p: LotParams) -> list[int]:
    rows, _, aisle, _ = _rows(p)
    if aisle < p.aisle_m - 1e-9:
        return [0]
    return [max(0, int(math.floor((r["x_range"][1] - r["x_range"][0]) / _pitch(p, r["kind"]) + 1e-9)))
            for r in rows]


def _layout(p: LotParams):
    """Slots (rect, kind, opening, travel, route position) and walls, canonical frame."""
    rows, islands, aisle, inner = _rows(p)
    capacity = _row_capacity(p)
    counts = _share(p.slots, capacity)
    slots = []
    for row_index, (r, n) in enumerate(zip(rows, counts)):
        east = r["aisle"] % 2 == 0          # aisle 0 runs east, from the entrance; they alternate
        pitch = _pitch(p, r["kind"])
        lo, hi = r["x_range"]
        # A short row starts where the route meets it, so that it is near the aisle's start.
        xs = [lo + k * pitch for k in range(n)] if east else [hi - (k + 1) * pitch for k in range(n)]
        y0, y1 = sorted((r["mouth"], r["back"]))
        for x in xs:
            centre_x = x + pitch / 2
            along = (centre_x + inner) if east else (inner - centre_x)
            slots.append(dict(rect=[x, y0, x + pitch, y1], kind=r["kind"], opening=r["opening"],
                              travel="east" if east else "west",
                              route=(r["aisle"] * 4 * inner + along, 0 if r["opening"] == "south" else 1),
                              row=(r["aisle"], 0 if r["opening"] == "south" else 1, row_index)))
    if p.numbering == "distance":
        slots.sort(key=lambda s: s["route"])
    else:
        slots.sort(key=lambda s: (s["row"], s["route"]))
    aisle0_y = inner - _depth(p, p.north_row) - aisle / 2
    return slots, islands, aisle, inner, aisle0_y


def _share(total: int, capacity: list[int]) -> list[int]:
    """``total`` slots over rows of the given capacities, as evenly as their sizes allow."""
    total = min(total, sum(capacity))
    counts = [0] * len(capacity)
    while sum(counts) < total:  # one at a time to the row with most room left, in proportion
        i = max(range(len(capacity)), key=lambda k: (capacity[k] - counts[k]) / max(capacity[k], 1)
                if counts[k] < capacity[k] else -1)
        counts[i] += 1
    return counts


# ---------------------------------------------------------------- turning and writing


def _turn(point, quarters: int):
    x, y = point
    for _ in range(quarters % 4):
        x, y = -y, x
    return x, y


def _turn_rect(rect, quarters: int) -> list[float]:
    (ax, ay), (bx, by) = _turn(rect[:2], quarters), _turn(rect[2:], quarters)
    return [min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)]


def _turn_side(side: str, quarters: int) -> str:
    return SIDE_NAMES[(SIDE_NAMES.index(side) + quarters) % 4]


def _r(v: float) -> float:
    return round(float(v), _DECIMALS) + 0.0


def lot_dict(p: LotParams, name: str | None = None, description: str | None = None) -> dict:
    """The lot file's contents (a dict as ``tomllib`` would read it) for parameters ``p``."""
    slots, islands, aisle, inner, aisle0_y = _layout(p)
    quarters = (SIDE_NAMES.index(p.entrance) - SIDE_NAMES.index("west")) % 4
    half = p.size_m / 2
    # Camera: centred on the lot, which it sees with CAMERA_MARGIN_PX of floor all round.
    if p.resolution_px is None:
        m_per_px = p.m_per_px
        resolution = int(math.ceil(p.size_m / m_per_px)) + 2 * CAMERA_MARGIN_PX
    else:
        resolution = p.resolution_px
        m_per_px = p.size_m / (resolution - 2 * CAMERA_MARGIN_PX)
    offset = m_per_px * (resolution - 1) / 2
    sx, sy = _turn((-inner + 0.17, aisle0_y), quarters)
    gx, gy = _turn((-half + p.wall_m / 2, aisle0_y), quarters)
    wall = _turn_side("west", quarters)
    heading = math.atan2(*_turn((1.0, 0.0), quarters)[::-1])
    raw = {
        "name": name or "generated_lot",
        "description": description or (
            f"generated: {p.size_m:g} m, {len(slots)} slots, {p.islands} island(s), entrance {p.entrance}"),
        "camera": {"resolution_px": resolution, "m_per_px": _r(m_per_px) if p.resolution_px else m_per_px,
                   "offset_m": _r(offset)},
        "boundary": {"half_size_m": _r(half), "wall_thickness_m": _r(p.wall_m)},
        "entrance": {"wall": wall, "centre_m": _r(gy if wall in ("west", "east") else gx),
                     "width_m": _r(min(p.entrance_width_m, aisle)),
                     "start_pose": [_r(sx), _r(sy), _r(heading)]},
        "lines": {"width_m": _r(p.line_m)},
        "parked_car": {"length_m": _r(p.car_length_m), "width_m": _r(p.car_width_m)},
        "approach": {"distance_m": _r(aisle / 2)},
        "walls": [{"name": n, "rect_m": [_r(v) for v in _turn_rect(rect, quarters)]} for n, rect in islands],
        "slots": [{"number": i + 1, "kind": s["kind"], "rect_m": [_r(v) for v in _turn_rect(s["rect"], quarters)],
                   "opening": _turn_side(s["opening"], quarters), "travel": _turn_side(s["travel"], quarters)}
                  for i, s in enumerate(slots)],
    }
    if not raw["walls"]:
        del raw["walls"]
    return raw


def generate_lot_dict(seed: int, **params) -> dict:
    """The lot file's contents for ``seed`` (and any fixed :class:`LotParams` fields)."""
    p = draw_params(seed, **params)
    return lot_dict(p, name=f"generated_{seed}",
                    description=f"generated by parking.generate_lot(seed={seed}): {p.size_m:g} m across, "
                                f"{p.islands} island(s), entrance in the {p.entrance} wall")


def generate_lot(seed: int, **params) -> Lot:
    """A valid lot of the paper's kind for ``seed``; ``params`` fix any :class:`LotParams` field.

    >>> lot = generate_lot(3)
    >>> 6 <= len(lot.slots) <= 40
    True
    """
    return lot_from_dict(generate_lot_dict(seed, **params))


def describe(lot: Lot) -> dict:
    """What a lot is, in numbers a table can hold: size, slots of each kind, islands, density, camera."""
    x0, y0, x1, y1 = lot.interior_m
    kinds = [s.kind for s in lot.slots]
    return {"size_m": round(float(np.ptp(np.vstack(lot.walls)[:, 0])), 6),
            "slots": len(kinds), "perpendicular": kinds.count("perpendicular"), "parallel": kinds.count("parallel"),
            "islands": len(lot.walls) - 5,  # the outer walls are five rectangles: four, one cut by the entrance
            "slots_per_10m2": round(10 * len(kinds) / ((x1 - x0) * (y1 - y0)), 4),
            "resolution_px": lot.camera.resolution_px, "m_per_px": lot.camera.m_per_px,
            "offset_m": lot.camera.offset_m}


# ---------------------------------------------------------------- TOML


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} in a lot file")


def lot_toml(raw: dict, schema: str = "./lot.schema.json") -> str:
    """A lot file's text for ``raw``; its first line points editors at the JSON Schema (Taplo's ``#:schema``)."""
    out = [f"#:schema {schema}"] if schema else []
    out += [f"{k} = {_toml_value(v)}" for k, v in raw.items() if not isinstance(v, (dict, list)) or
            (isinstance(v, list) and v and not isinstance(v[0], dict))]
    for k, v in raw.items():
        if isinstance(v, dict):
            out += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
    for k, v in raw.items():
        if isinstance(v, list) and v and isinstance(v[0], dict):
            for entry in v:
                out += ["", f"[[{k}]]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in entry.items()]
    return "\n".join(out) + "\n"


def write_lot(raw: dict, path, schema: str | None = None) -> Path:
    """Write a lot file; the ``#:schema`` line names data/scenes/lot.schema.json relative to the file."""
    from parking.paths import SCENES
    from parking.io import write_text

    path = Path(path)
    if path.suffix != ".toml":
        raise ValueError(f"a lot file's name must end in .toml; got {path}")
    if schema is None:  # relative inside the project, absolute elsewhere
        from parking.paths import ROOT

        inside = path.resolve().parent.is_relative_to(ROOT.resolve())
        schema = _relative(SCENES / "lot.schema.json", path.parent) if inside else str(SCENES / "lot.schema.json")
    return write_text(lot_toml(raw, schema), path)


def _relative(target: Path, start: Path) -> str:
    import os

    return os.path.relpath(target.resolve(), start.resolve())
