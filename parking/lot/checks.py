"""The checks of a lot that its schema cannot express: numbering, overlap, reach, view and start.

Each raises :class:`~parking.errors.LotError` naming the element at fault
(``slot 5``, ``[entrance]``, a wall by name). :func:`parking.lot.model.load_lot`
runs them all on every lot it builds.
"""

from __future__ import annotations

from parking.errors import LotError
from parking.geometry import Pose, overlap_area

# Overlap area (m^2) below which two polygons only touch: slots share edges.
_AREA_TOLERANCE_M2 = 1e-9

def check_numbers(slots: list) -> None:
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


def check_slots_inside(slots, interior, walls, names) -> None:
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


def check_approach(slots, interior, walls, names, distance_m) -> None:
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


def check_no_overlap(slots) -> None:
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


def name_walls(outer_sides, wall_files) -> list[str]:
    """How a message names each wall: the outer ones by their side, the interior ones by their entry and name."""
    names = []
    for side in outer_sides:  # "west" or "west, south of the entrance"
        wall, _, part = side.partition(", ")
        names.append(f"the {wall} outer wall" + (f" ({part})" if part else "") + " of [boundary]")
    return names + [f"[[walls]] #{k + 1}" + (f" ({w.name!r})" if w.name else "") for k, w in enumerate(wall_files)]


def check_in_view(walls, names, slots, view) -> None:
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


def check_cars_fit(slots, length_m: float, width_m: float) -> None:
    """A parked car, long side along the slot's long side, fits inside every slot."""
    for s in slots:
        x0, y0, x1, y1 = _rect_of(s.polygon_m)
        short, long_ = sorted((x1 - x0, y1 - y0))
        if length_m > long_ + 1e-12 or width_m > short + 1e-12:
            raise LotError(f"slot {s.number} ({long_:g} m x {short:g} m) is too small for the [parked_car] "
                           f"({length_m:g} m x {width_m:g} m): a parked car would stick out of it")


def check_start(start: Pose, interior, gap, walls, names, slots, view) -> None:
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
