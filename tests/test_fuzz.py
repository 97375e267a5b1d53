"""Fuzz tests: bad input gets a clear error naming the problem, or a correct result.

The project's rule (see the guide): a missing file, a goal inside a wall, an
unknown parameter... each gets an error that names it; never a traceback from
deep inside numba, OpenCV or pymunk, never a hang, never a crash. Each test
here draws input with hypothesis and checks one of the two outcomes; when the
result is not an error, it is checked against an independent oracle (our own
BFS / Dijkstra, our own rectangle geometry, the colour scheme's palette).

The tests named ``test_bug_*`` each pin down a bug that fuzzing found (and
that was then fixed): they stay as regression tests.
"""

from __future__ import annotations

import copy
import heapq
import itertools
import math
import re
import struct
import subprocess
import sys
import textwrap
import tomllib
import warnings
import zlib
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes, arrays

import parking
from parking.__main__ import main
from parking.config import ControlConfig, MissionConfig, Pioneer3DX, SimConfig
from parking.paths import ROOT, SCENES
from parking.errors import LotError
from parking.lot.topview import COLOURS_RGB

PAPER_PATH = SCENES / "paper_lot.toml"
PAPER_TEXT = PAPER_PATH.read_text(encoding="utf-8")
PAPER_RAW = tomllib.loads(PAPER_TEXT)
PAPER_LOT = parking.load_lot(PAPER_PATH)
N_SLOTS = len(PAPER_LOT.slots)
SQRT2 = math.sqrt(2.0)


def fuzz(n, **kwargs):
    """Bounded hypothesis settings: no deadline, no example database written to disk."""
    kwargs.setdefault("suppress_health_check", [HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                                HealthCheck.filter_too_much, HealthCheck.data_too_large])
    return settings(max_examples=n, deadline=None, database=None, **kwargs)


def no_shrink(n):
    """Generate, do not shrink: for expensive examples (a subprocess each) and for the xfail tests of
    known bugs, where the first failing example is enough and shrinking would only cost time."""
    return fuzz(n, phases=(Phase.explicit, Phase.generate))


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


# ===================================================================== TOML writing


def _toml_string(s: str) -> str:
    out = ['"']
    for ch in s:
        code = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return repr(v)  # 'inf', '-inf', '1e+300', '0.5': all TOML floats
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_string(str(k))} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def toml_dumps(raw: dict) -> str:
    """A TOML document of top-level ``key = value`` lines, tables written inline."""
    return "".join(f"{_toml_string(str(k))} = {toml_value(v)}\n" for k, v in raw.items())


def test_toml_writer_round_trips_the_paper_lot(scratch):
    assert tomllib.loads(toml_dumps(PAPER_RAW)) == PAPER_RAW
    p = scratch / "roundtrip.toml"
    p.write_text(toml_dumps(PAPER_RAW), encoding="utf-8")
    lot = parking.load_lot(p)
    assert [s.number for s in lot.slots] == list(range(1, N_SLOTS + 1))


# ===================================================================== 1. lot loader


# Specific things a lot error should name: a quoted key, a [table], a [[slots]] #n entry,
# 'slot N' / 'slots N and M', the slot numbering, the start pose or the file itself.
SPECIFIC = re.compile(
    r"'[A-Za-z_][A-Za-z0-9_]*'|\[[a-z_]+\]|\[\[[a-z]+\]\] #\d+|slots? -?\d+|slot numbers|no slots"
    r"|start_pose|malformed TOML|UTF-8"
)


def _load_outcome(path: Path):
    """load_lot(path): a Lot or a LotError (whose message starts with the path); anything else fails."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return parking.load_lot(path)
    except LotError as exc:
        msg = str(exc)
        assert msg.startswith(f"{path}: "), f"a lot error should name the file first: {msg!r}"
        body = msg[len(f"{path}: "):]
        assert SPECIFIC.search(body), f"lot error names nothing specific: {msg!r}"
        return exc


def _rect_of(poly):
    p = np.asarray(poly, float)
    (x0, y0), (x1, y1) = p.min(axis=0), p.max(axis=0)
    return float(x0), float(y0), float(x1), float(y1)


def _rect_overlap(a, b) -> float:
    """Area shared by two axis-aligned rectangles (x0, y0, x1, y1); overflow-safe sign."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    if not (w > 0 and h > 0):
        return 0.0
    return w * h


def check_lot_invariants(lot: parking.Lot) -> None:
    """A loaded Lot, checked with our own axis-aligned geometry (every rectangle in the format is one)."""
    ix0, iy0, ix1, iy1 = lot.interior_m
    assert ix0 < ix1 and iy0 < iy1
    extent_m = max(1.0, abs(ix0), abs(iy0), abs(ix1), abs(iy1))
    tol = 1e-9 * extent_m
    # The loader's tolerance (1e-9 m^2: slots that share an edge only touch), grown with the lot's
    # size as the coordinate tolerance is: on a lot scaled 41 times, two rectangles sharing an edge
    # computed here overlap by 1.004e-9 m^2 of rounding where the loader's polygon clipping found less.
    tol_area = 1e-9 * extent_m**2
    numbers = [s.number for s in lot.slots]
    assert numbers == list(range(1, len(numbers) + 1)), numbers
    rects = {}
    for s in lot.slots:
        poly = np.asarray(s.polygon_m)
        assert poly.shape == (4, 2) and np.all(np.isfinite(poly))
        r = _rect_of(poly)
        assert r[0] < r[2] and r[1] < r[3], f"slot {s.number} is degenerate: {r}"
        assert ix0 - tol <= r[0] and r[2] <= ix1 + tol and iy0 - tol <= r[1] and r[3] <= iy1 + tol, (
            f"slot {s.number} {r} reaches outside the interior {lot.interior_m}")
        assert s.kind in ("perpendicular", "parallel")
        assert set(s.poses) == ({"forward", "backward"} if s.kind == "perpendicular" else {"parallel"})
        assert lot.slot(s.number) is s
        rects[s.number] = r
    for (na, a), (nb, b) in itertools.combinations(rects.items(), 2):
        area = _rect_overlap(a, b)
        assert area <= tol_area, f"slots {na} and {nb} overlap by {area} m^2 but the lot loaded"
    for n, a in rects.items():
        for i, w in enumerate(lot.walls):
            area = _rect_overlap(a, _rect_of(w))
            assert area <= tol_area, f"slot {n} overlaps wall {i} by {area} m^2 but the lot loaded"
    sx, sy = lot.start_pose.x_m, lot.start_pose.y_m
    gx0, gy0, gx1, gy1 = _rect_of(lot.entrance_polygon_m)
    inside = ix0 - tol <= sx <= ix1 + tol and iy0 - tol <= sy <= iy1 + tol
    in_gap = gx0 - tol <= sx <= gx1 + tol and gy0 - tol <= sy <= gy1 + tol
    assert inside or in_gap, f"start pose ({sx}, {sy}) is neither inside the lot nor in its entrance"
    for v in (lot.line_width_m, lot.parked_car_length_m, lot.parked_car_width_m, lot.camera.m_per_px):
        assert v > 0 and math.isfinite(v)


# ---------------------------------------------------------------- 1a: random files


_paper_lines = PAPER_TEXT.splitlines()


@st.composite
def toml_like_text(draw):
    """Lines of the paper's lot, some dropped, reordered or spliced with random characters."""
    lines = draw(st.lists(st.sampled_from(_paper_lines), max_size=60))
    out = []
    for line in lines:
        if line and draw(st.integers(0, 3)) == 0:
            i = draw(st.integers(0, len(line)))
            line = line[:i] + draw(st.text(max_size=3)) + line[i + draw(st.integers(0, 2)):]
        out.append(line)
    return "\n".join(out)


file_contents = st.one_of(
    st.binary(max_size=300),
    st.text(max_size=300).map(lambda s: s.encode("utf-8")),
    toml_like_text().map(lambda s: s.encode("utf-8")),
    st.binary(max_size=40).map(lambda b: PAPER_TEXT.encode("utf-8") + b),  # trailing garbage, maybe not UTF-8
    st.just(b"\xef\xbb\xbf" + PAPER_TEXT.encode("utf-8")),  # a BOM
    st.just(PAPER_TEXT.encode("utf-16")),
)


@fuzz(200)
@given(content=file_contents)
def test_lot_loader_random_files_give_lot_or_lot_error(scratch, content):
    path = scratch / "random_lot.toml"
    path.write_bytes(content)
    outcome = _load_outcome(path)
    event(type(outcome).__name__)
    if isinstance(outcome, parking.Lot):
        check_lot_invariants(outcome)


@fuzz(60)
@given(name=st.text(max_size=20))
def test_lot_loader_random_names_give_lot_or_clear_error(name):
    try:
        lot = parking.load_lot(name)
    except FileNotFoundError as exc:
        assert "not found" in str(exc) or "no lot named" in str(exc), str(exc)
    except LotError as exc:  # a name that happens to be some existing non-lot file
        assert SPECIFIC.search(str(exc)), str(exc)
    else:
        check_lot_invariants(lot)


@fuzz(20)
@given(name=st.text(min_size=1, max_size=12, alphabet="abcxyz_-0123"))
def test_lot_loader_missing_files_name_the_path(scratch, name):
    path = scratch / "missing" / f"{name}.toml"
    with pytest.raises(FileNotFoundError, match="lot file not found") as info:
        parking.load_lot(path)
    assert str(path) in str(info.value)


# ---------------------------------------------------------------- 1b: mutated reference lot


def _paths(node, prefix=()):
    """Every path (tuple of keys / indices) below node, containers included."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        p = prefix + (k,)
        yield p
        yield from _paths(v, p)


def _get(raw, path):
    for k in path:
        raw = raw[k]
    return raw


def _type_class(v) -> str:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, (int, float)):
        return "int" if isinstance(v, int) else "float"
    return {str: "str", list: "list", dict: "dict"}[type(v)]


def _nearest_key(path):
    for k in reversed(path):
        if isinstance(k, str):
            return k
    return None


OPTIONAL_KEYS = {("description",), ("walls",)}  # and every wall's name

_scalar = st.one_of(st.text(max_size=6), st.integers(-10**6, 10**6), st.floats(-1e6, 1e6), st.booleans())
VALUES_BY_CLASS = {
    "str": st.text(max_size=10),
    "int": st.integers(-10**6, 10**6),
    "float": st.floats(allow_nan=True, allow_infinity=True),
    "bool": st.booleans(),
    "list": st.lists(_scalar, max_size=4),
    "dict": st.dictionaries(st.text(min_size=1, max_size=6), _scalar, max_size=3),
}


def other_values(old):
    """Values of any TOML type but old's."""
    return st.one_of(*[v for c, v in VALUES_BY_CLASS.items() if c != _type_class(old)])

LENGTH_KEYS = {("boundary", "half_size_m"), ("boundary", "wall_thickness_m"), ("entrance", "centre_m"),
               ("entrance", "width_m"), ("lines", "width_m"), ("parked_car", "length_m"),
               ("parked_car", "width_m"), ("approach", "distance_m")}


def scale_lot(raw, k):
    """Every length times k (and the camera with it): the same lot at another size."""
    for table, key in LENGTH_KEYS:
        raw[table][key] *= k
    raw["camera"]["m_per_px"] *= k
    raw["camera"]["offset_m"] *= k
    sp = raw["entrance"]["start_pose"]
    sp[0], sp[1] = sp[0] * k, sp[1] * k
    for entry in raw.get("walls", []) + raw["slots"]:
        entry["rect_m"] = [v * k for v in entry["rect_m"]]


def _rect_ok(entry) -> bool:
    """Whether a [[slots]] entry still has a rect_m of four plain numbers (so rect mutations apply)."""
    rect = entry.get("rect_m") if isinstance(entry, dict) else None
    return isinstance(rect, list) and len(rect) == 4 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in rect)


@st.composite
def mutation(draw, raw):
    """Apply one random mutation to raw in place; return (kind, detail) describing it."""
    slots = raw.get("slots")
    kind = draw(st.sampled_from(["delete", "retype", "rect", "renumber", "duplicate", "swap_numbers",
                                 "scale", "overlap"]))
    if kind == "delete":
        path = draw(st.sampled_from(list(_paths(raw))))
        parent = _get(raw, path[:-1])
        del parent[path[-1]]
        return kind, path
    if kind == "retype":
        path = draw(st.sampled_from(list(_paths(raw))))
        old = _get(raw, path)
        new = draw(other_values(old))
        _get(raw, path[:-1])[path[-1]] = new
        compatible = _type_class(old) == "float" and _type_class(new) == "int"
        return kind, (path, compatible)
    if not isinstance(slots, list) or not slots or not all(_rect_ok(s) for s in slots):
        return "noop", None
    i = draw(st.integers(0, len(slots) - 1))
    x0, y0, x1, y1 = slots[i]["rect_m"]
    if kind == "rect":
        how = draw(st.sampled_from(["shift", "scale", "swap_x", "swap_y", "outside"]))
        if how == "shift":
            dx, dy = draw(st.floats(-3, 3)), draw(st.floats(-3, 3))
            slots[i]["rect_m"] = [x0 + dx, y0 + dy, x1 + dx, y1 + dy]
        elif how == "scale":
            f = draw(st.floats(0.1, 3))
            cx, cy, hx, hy = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2 * f, (y1 - y0) / 2 * f
            slots[i]["rect_m"] = [cx - hx, cy - hy, cx + hx, cy + hy]
        elif how == "swap_x":
            slots[i]["rect_m"] = [x1, y0, x0, y1]
        elif how == "swap_y":
            slots[i]["rect_m"] = [x0, y1, x1, y0]
        else:
            coord = draw(st.integers(0, 3))
            beyond = draw(st.floats(2.7, 50))
            r = list(slots[i]["rect_m"])
            r[coord] = -beyond if coord < 2 else beyond
            slots[i]["rect_m"] = r
        return kind, (i, how)
    if kind == "renumber":
        slots[i]["number"] = draw(st.integers(-2, N_SLOTS + 3))
        return kind, i
    if kind == "duplicate":
        slots.append(copy.deepcopy(slots[i]))
        return kind, i
    if kind == "swap_numbers":
        j = draw(st.integers(0, len(slots) - 1))
        if "number" in slots[i] and "number" in slots[j]:
            slots[i]["number"], slots[j]["number"] = slots[j]["number"], slots[i]["number"]
        return kind, (i, j)
    if kind == "scale":
        if not _scalable(raw):
            return "noop", None
        k = draw(st.floats(0.05, 50))
        scale_lot(raw, k)
        return kind, k
    # overlap: put slot j partly on top of slot i
    j = draw(st.integers(0, len(slots) - 1).filter(lambda j: j != i))
    fx, fy = draw(st.floats(-0.9, 0.9)), draw(st.floats(-0.9, 0.9))
    dx, dy = fx * (x1 - x0), fy * (y1 - y0)
    slots[j]["rect_m"] = [x0 + dx, y0 + dy, x1 + dx, y1 + dy]
    return kind, (i, j)


def _scalable(raw) -> bool:
    try:
        for table, key in LENGTH_KEYS | {("camera", "m_per_px"), ("camera", "offset_m")}:
            v = raw[table][key]
            assert isinstance(v, (int, float)) and not isinstance(v, bool)
        sp = raw["entrance"]["start_pose"]
        assert all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in sp[:2])
        for entry in raw.get("walls", []):
            assert isinstance(entry["rect_m"], list)
            assert all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in entry["rect_m"])
        return True
    except (AssertionError, KeyError, TypeError, IndexError, AttributeError):
        return False


@st.composite
def mutated_lots(draw, max_mutations=3):
    raw = copy.deepcopy(PAPER_RAW)
    done = [draw(mutation(raw)) for _ in range(draw(st.integers(1, max_mutations)))]
    return raw, done


def _expect_single(raw, done, outcome):
    """With exactly one mutation, what the error must name (or that the lot must load)."""
    (kind, detail), = done
    body = str(outcome).split(": ", 1)[1] if isinstance(outcome, LotError) else None
    if kind == "delete":
        path = detail
        key = path[-1]
        optional = path in OPTIONAL_KEYS or (len(path) == 3 and path[0] == "walls" and key == "name") \
            or (len(path) == 2 and path[0] == "walls")
        if optional:
            return  # dropping the island, a wall's name or the description may still give a valid lot
        if path[0] == "slots" and len(path) == 2 and PAPER_RAW["slots"][key]["number"] == N_SLOTS:
            return  # without the last slot the numbering 1..13 is still complete
        if isinstance(outcome, parking.Lot):
            pytest.fail(f"deleting {path} should make the lot invalid")
        if isinstance(key, str):
            assert repr(key) in body or f"[{key}]" in body, f"deleted {path}; error: {body!r}"
        elif path[0] == "slots" and len(path) == 2:
            assert "slot numbers" in body, body
        else:  # an element of a list of numbers
            assert repr(_nearest_key(path)) in body, f"deleted {path}; error: {body!r}"
    elif kind == "retype":
        path, compatible = detail
        if compatible:
            return  # an integer where a float goes is a float
        if isinstance(outcome, parking.Lot):
            pytest.fail(f"a {type(_get(raw, path)).__name__} at {path} was accepted")
        key = _nearest_key(path)
        assert key in body, f"retyped {path}; error does not name {key!r}: {body!r}"
    elif kind == "rect":
        i, how = detail
        number = PAPER_RAW["slots"][i]["number"]
        if how in ("swap_x", "swap_y", "outside"):
            assert isinstance(outcome, LotError), f"slot {number} {how} was accepted"
        if isinstance(outcome, LotError):
            assert re.search(rf"slots? (\d+ and )?{number}\b", body), f"slot {number} moved; error: {body!r}"
    elif kind in ("renumber", "duplicate"):
        if isinstance(outcome, LotError):
            assert "slot numbers" in body, body
        else:
            assert kind == "renumber" and raw["slots"][detail]["number"] == PAPER_RAW["slots"][detail]["number"]
    elif kind in ("swap_numbers", "scale", "noop"):
        assert isinstance(outcome, parking.Lot), f"{kind} {detail} should keep the lot valid: {outcome}"
    elif kind == "overlap":
        i, j = detail
        nj = PAPER_RAW["slots"][j]["number"]
        assert isinstance(outcome, LotError), f"slot {nj} was put on slot {i + 1} and the lot loaded"
        assert re.search(rf"slots? {nj}\b|slots \d+ and {nj}\b", body), (
            f"slot {nj} moved onto slot {i + 1}; error: {body!r}")


@fuzz(250)
@given(mutated=mutated_lots())
def test_mutated_lot_gives_named_error_or_valid_lot(scratch, mutated):
    raw, done = mutated
    path = scratch / "mutated_lot.toml"
    path.write_text(toml_dumps(raw), encoding="utf-8")
    outcome = _load_outcome(path)
    event(f"{type(outcome).__name__} after {len(done)} mutation(s)")
    if isinstance(outcome, parking.Lot):
        check_lot_invariants(outcome)
        image = parking.render_topview(outcome, resolution_px=32)
        assert image.shape == (32, 32, 3) and image.dtype == np.uint8
    if len(done) == 1:
        _expect_single(raw, done, outcome)


@fuzz(20)
@given(k=st.floats(0.05, 50), data=st.data())
def test_scaled_lot_loads_and_overlapping_slots_are_named(scratch, k, data):
    raw = copy.deepcopy(PAPER_RAW)
    scale_lot(raw, k)
    path = scratch / "scaled_lot.toml"
    path.write_text(toml_dumps(raw), encoding="utf-8")
    lot = _load_outcome(path)
    assert isinstance(lot, parking.Lot), lot
    check_lot_invariants(lot)
    # Now put one slot squarely on another: the loader must say which.
    i, j = data.draw(st.lists(st.integers(0, N_SLOTS - 1), min_size=2, max_size=2, unique=True))
    x0, y0, x1, y1 = raw["slots"][i]["rect_m"]
    raw["slots"][j]["rect_m"] = [x0, y0, x1, y1]
    path.write_text(toml_dumps(raw), encoding="utf-8")
    err = _load_outcome(path)
    assert isinstance(err, LotError)
    a, b = sorted((raw["slots"][i]["number"], raw["slots"][j]["number"]))
    assert f"slots {a} and {b} overlap" in str(err) or f"slot {raw['slots'][j]['number']}" in str(err), str(err)


# ---------------------------------------------------------------- lot loader bugs

_float_paths = [p for p in _paths(PAPER_RAW) if isinstance(_get(PAPER_RAW, p), float)]


@no_shrink(10)
@given(path=st.sampled_from(_float_paths), value=st.integers(2**1024, 10**400))
def test_bug_huge_integer_for_a_float_key(scratch, path, value):
    raw = copy.deepcopy(PAPER_RAW)
    _get(raw, path[:-1])[path[-1]] = value
    p = scratch / "huge_int_lot.toml"
    p.write_text(toml_dumps(raw), encoding="utf-8")
    with pytest.raises(LotError, match=re.escape(repr(_nearest_key(path)))):
        parking.load_lot(p)


@no_shrink(5)
@given(depth=st.integers(1500, 20000), style=st.sampled_from(["array", "table"]))
def test_bug_deeply_nested_value(scratch, depth, style):
    nested = "[" * depth + "]" * depth if style == "array" else "{a = " * depth + "1" + "}" * depth
    p = scratch / "deep_lot.toml"
    p.write_text(PAPER_TEXT.split("[camera]")[0] + f"x = {nested}\n", encoding="utf-8")
    with pytest.raises(LotError):
        parking.load_lot(p)


@no_shrink(10)
@given(k=st.floats(1e160, 1e300), data=st.data())
def test_bug_overlap_check_overflows_on_huge_lots(scratch, k, data):
    raw = copy.deepcopy(PAPER_RAW)
    scale_lot(raw, k)
    i, j = data.draw(st.lists(st.integers(0, N_SLOTS - 1), min_size=2, max_size=2, unique=True))
    raw["slots"][j]["rect_m"] = list(raw["slots"][i]["rect_m"])
    p = scratch / "huge_lot.toml"
    p.write_text(toml_dumps(raw), encoding="utf-8")
    outcome = _load_outcome(p)
    if isinstance(outcome, parking.Lot):
        check_lot_invariants(outcome)


# ===================================================================== 2. thresholding


DTYPES = [np.uint8, np.uint16, np.int8, np.int64, np.float32, np.float64, np.bool_, np.complex128]


def _is_valid_image(a) -> bool:
    return (isinstance(a, np.ndarray) and a.ndim == 3 and a.shape[2] == 3 and a.shape[0] > 0 and a.shape[1] > 0
            and a.dtype == np.uint8)


def check_gridmap(grid, h, w):
    assert isinstance(grid, parking.GridMap)
    occ = grid.occupancy
    assert isinstance(occ, np.ndarray) and occ.dtype == np.uint8 and occ.shape == (h, w)
    assert set(np.unique(occ).tolist()) <= {0, 1}
    union = np.zeros((h, w), np.uint8)
    for mask in grid.layers.values():
        assert mask.shape == (h, w) and set(np.unique(mask).tolist()) <= {0, 1}
        union |= mask
    assert np.array_equal(union, occ)
    assert math.isfinite(grid.m_per_px) and grid.m_per_px > 0


@st.composite
def image_like(draw):
    kind = draw(st.sampled_from(["any", "rgb", "rgb", "view", "other"]))
    if kind == "any":
        return draw(arrays(st.sampled_from(DTYPES), array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=5)))
    if kind == "rgb":
        dtype = draw(st.sampled_from(DTYPES[:1] * 4 + DTYPES))
        shape = (draw(st.integers(0, 7)), draw(st.integers(0, 7)), draw(st.sampled_from([3, 3, 1, 4])))
        return draw(arrays(dtype, shape))
    if kind == "view":  # non-contiguous, reversed, transposed, read-only views of valid images
        base = draw(arrays(np.uint8, (draw(st.integers(1, 8)), draw(st.integers(1, 8)), 6)))
        how = draw(st.sampled_from(["flip", "step", "channels", "fortran", "readonly", "transpose"]))
        if how == "flip":
            return base[::-1, ::-1, 2::-1]
        if how == "step":
            return base[:, :, ::2]
        if how == "channels":
            return base[:, :, 3:]
        if how == "fortran":
            return np.asfortranarray(base[:, :, :3])
        if how == "transpose":
            return np.ascontiguousarray(base[:, :, :3]).transpose(1, 0, 2)
        view = base[:, :, :3]
        view.flags.writeable = False
        return view
    return draw(st.one_of(st.none(), st.integers(), st.floats(), st.binary(max_size=8),
                          st.lists(st.lists(st.integers(0, 255), max_size=3), max_size=3),
                          st.just(memoryview(b"abc")), st.just(object())))


@fuzz(250)
@given(image=image_like())
def test_threshold_arrays_give_clear_error_or_grid(image):
    if _is_valid_image(image):
        h, w = image.shape[:2]
        grid = parking.threshold(image)
        check_gridmap(grid, h, w)
        assert grid.m_per_px == pytest.approx(0.01075269 * 512 / w)
        # The same pixels, contiguous: same answer.
        assert np.array_equal(grid.occupancy, parking.threshold(np.ascontiguousarray(image)).occupancy)
        return
    if not isinstance(image, np.ndarray):
        with pytest.raises(TypeError, match="numpy array"):
            parking.threshold(image)
        return
    with pytest.raises(ValueError) as info:
        parking.threshold(image)
    msg = str(info.value)
    if image.ndim != 3 or image.shape[2] != 3 or 0 in image.shape[:2]:
        assert "shape" in msg and str(image.shape) in msg, msg
    else:
        assert "dtype" in msg and str(image.dtype) in msg, msg


PALETTE = np.array([COLOURS_RGB["floor"], COLOURS_RGB["wall"], COLOURS_RGB["line"], COLOURS_RGB["car"]], np.uint8)


@fuzz(80)
@given(index=arrays(np.uint8, array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=12),
                    elements=st.integers(0, 3)))
def test_threshold_recovers_the_colour_scheme_exactly(index):
    """Blank, noisy or mixed images in the scheme's colours: obstacles are exactly the non-floor pixels."""
    grid = parking.threshold(PALETTE[index])
    check_gridmap(grid, *index.shape)
    assert np.array_equal(grid.occupancy, (index != 0).astype(np.uint8))
    for code, name in ((1, "wall"), (2, "line"), (3, "car")):
        assert np.array_equal(grid.layers[name], (index == code).astype(np.uint8))


def _png(image_rgb) -> bytes:
    ok, buf = cv2.imencode(".png", cv2.cvtColor(image_rgb, cv2.COLOR_RGB2BGR))
    assert ok
    return buf.tobytes()


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


@st.composite
def image_files(draw, scratch):
    kind = draw(st.sampled_from(["missing", "directory", "bytes", "text", "png", "truncated", "flipped",
                                 "jpeg_truncated", "png_wrong_suffix"]))
    img = draw(arrays(np.uint8, (draw(st.integers(1, 9)), draw(st.integers(1, 9)), 3)))
    path = scratch / f"img_{kind}.png"
    if kind == "missing":
        return kind, scratch / "no" / "such.png", None
    if kind == "directory":
        path.mkdir(exist_ok=True)
        return kind, path, None
    if kind == "bytes":
        path.write_bytes(draw(st.binary(max_size=200)))
    elif kind == "text":
        path.write_text(draw(st.text(max_size=100)), encoding="utf-8")
    elif kind in ("png", "png_wrong_suffix"):
        path = path.with_suffix(".png" if kind == "png" else ".dat")
        path.write_bytes(_png(img))
        return kind, path, img
    elif kind == "truncated":
        data = _png(img)
        path.write_bytes(data[:draw(st.integers(0, len(data) - 1))])
    elif kind == "flipped":  # bit flips: the chunks' CRCs catch them, dimensions cannot blow up
        data = bytearray(_png(img))
        for _ in range(draw(st.integers(1, 4))):
            data[draw(st.integers(0, len(data) - 1))] ^= 1 << draw(st.integers(0, 7))
        path.write_bytes(bytes(data))
    else:
        ok, buf = cv2.imencode(".jpg", img)
        path = path.with_suffix(".jpg")
        path.write_bytes(buf.tobytes()[:draw(st.integers(0, len(buf) - 1))])
    return kind, path, img


@fuzz(120)
@given(data=st.data())
def test_threshold_files_give_clear_error_or_grid(scratch, data):
    kind, path, img = data.draw(image_files(scratch))
    as_str = data.draw(st.booleans())
    arg = str(path) if as_str else path
    event(kind)
    if kind in ("missing", "directory"):
        with pytest.raises(FileNotFoundError, match=re.escape(str(path))):
            parking.threshold(arg)
        return
    try:
        grid = parking.threshold(arg)
    except ValueError as exc:
        assert kind != "png" and kind != "png_wrong_suffix", f"a valid PNG was rejected: {exc}"
        assert str(path) in str(exc) and "cannot read" in str(exc), str(exc)
        return
    h, w = grid.occupancy.shape
    check_gridmap(grid, h, w)
    if kind in ("png", "png_wrong_suffix"):
        assert (h, w) == img.shape[:2]
        assert np.array_equal(grid.occupancy, parking.threshold(img).occupancy)


@no_shrink(5)
@given(width=st.integers(40_000, 999_999), height=st.integers(40_000, 999_999))
def test_bug_png_header_claiming_a_huge_image(scratch, width, height):
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    data = (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", ihdr) + _png_chunk(b"IDAT", zlib.compress(b"\0" * 16))
            + _png_chunk(b"IEND", b""))
    path = scratch / "huge_header.png"
    path.write_bytes(data)
    with pytest.raises(ValueError, match="cannot read"):
        parking.threshold(path)


# ---------------------------------------------------------------- threshold's other parameters

HSV_LIMITS = (179, 255, 255)


def _hsv_ok(hsv_ranges) -> bool:
    """Our reading of the documented format: a non-empty mapping of class -> non-empty list of
    (lower, upper) integer triples with 0 <= lower <= upper <= (179, 255, 255)."""
    if not isinstance(hsv_ranges, dict) or not hsv_ranges:
        return False
    for bounds in hsv_ranges.values():
        if not isinstance(bounds, (list, tuple)) or not bounds:
            return False
        for pair in bounds:
            if not isinstance(pair, (list, tuple)) or len(pair) != 2:
                return False
            for b in pair:
                if not isinstance(b, (list, tuple)) or len(b) != 3:
                    return False
                if not all(isinstance(v, int) and not isinstance(v, bool) for v in b):
                    return False
            lo, hi = pair
            if not all(0 <= l <= h <= m for l, h, m in zip(lo, hi, HSV_LIMITS)):
                return False
    return True


_hsv_number = st.one_of(st.integers(0, 179), st.integers(0, 179), st.integers(-300, 300))
_triple = st.one_of(st.tuples(_hsv_number, _hsv_number, _hsv_number), st.tuples(_hsv_number, _hsv_number, _hsv_number),
                    st.lists(_hsv_number, max_size=4).map(tuple), st.text(max_size=3), st.none())
_pair = st.one_of(st.tuples(_triple, _triple), st.tuples(_triple, _triple),
                  st.lists(_triple, max_size=3).map(tuple), st.integers())
hsv_ranges_arg = st.one_of(
    st.dictionaries(st.sampled_from(["wall", "line", "car", "x"]),
                    st.one_of(st.lists(_pair, min_size=1, max_size=3), st.lists(_pair, max_size=3).map(tuple),
                              st.text(max_size=3), st.integers()), max_size=3),
    st.builds(lambda lo, hi: {"any": [(tuple(map(min, lo, hi)), tuple(map(max, lo, hi)))]},
              st.tuples(st.integers(0, 179), st.integers(0, 255), st.integers(0, 255)),
              st.tuples(st.integers(0, 179), st.integers(0, 255), st.integers(0, 255))),
)


@fuzz(150)
@given(hsv_ranges=hsv_ranges_arg,
       image=arrays(np.uint8, st.tuples(st.integers(1, 6), st.integers(1, 6), st.just(3))))
def test_threshold_hsv_ranges_named_error_or_exact_mask(hsv_ranges, image):
    if not _hsv_ok(hsv_ranges):
        event("error")
        with pytest.raises(ValueError, match="hsv_ranges"):
            parking.threshold(image, hsv_ranges=hsv_ranges)
        return
    event("valid")
    grid = parking.threshold(image, hsv_ranges=hsv_ranges)
    check_gridmap(grid, *image.shape[:2])
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV).astype(int)
    expected = np.zeros(image.shape[:2], bool)
    for name, bounds in hsv_ranges.items():
        mask = np.zeros(image.shape[:2], bool)
        for lo, hi in bounds:
            mask |= np.all((hsv >= np.array(lo)) & (hsv <= np.array(hi)), axis=2)
        assert np.array_equal(grid.layers[name], mask.astype(np.uint8))
        expected |= mask
    assert np.array_equal(grid.occupancy, expected.astype(np.uint8))


@no_shrink(10)
@given(kwargs=st.sampled_from([
    {"hsv_ranges": [((0, 0, 0), (10, 255, 255))]}, {"hsv_ranges": "wall"},
    {"hsv_ranges": {"wall": [((0, 0, 0), (10, 255, math.inf))]}},
    {"hsv_ranges": {"wall": [((0, 0, -(10**30)), (10, 255, 255))]}},
    {"hsv_ranges": {"wall": [((0, 0, 0), (10, 255, 2**63))]}},
    {"m_per_px": "0.01"}, {"m_per_px": [0.01]}]))
def test_bug_threshold_parameters_escape_validation(kwargs):
    (name, _), = kwargs.items()
    with pytest.raises(ValueError, match=name):
        parking.threshold(np.zeros((4, 4, 3), np.uint8), **kwargs)


# ---------------------------------------------------------------- GridMap.inflate


@fuzz(80)
@given(occ=arrays(np.uint8, array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=10), elements=st.integers(0, 1)),
       mpp=st.floats(0.01, 1.0), radius_px=st.one_of(st.floats(0, 15), st.integers(0, 12).map(float)))
def test_inflate_matches_brute_force(occ, mpp, radius_px):
    """A cell is blocked iff some obstacle cell's centre is within radius_m of its centre (the docstring)."""
    grid = parking.GridMap(occ, m_per_px=mpp)
    radius_m = radius_px * mpp
    grown = grid.inflate(radius_m)
    assert grown.occupancy.shape == occ.shape and grown.occupancy.dtype == np.uint8
    rr, cc = np.indices(occ.shape)
    nearest_sq = np.full(occ.shape, np.inf)
    for r, c in np.argwhere(occ):
        nearest_sq = np.minimum(nearest_sq, (rr - r) ** 2 + (cc - c) ** 2)
    r_sq = (radius_m / mpp) ** 2
    expected = nearest_sq <= r_sq
    # A squared distance within rounding of the radius may go either way; everywhere else it must agree.
    clear = np.abs(nearest_sq - r_sq) > 1e-6 * max(1.0, r_sq)
    assert np.array_equal(grown.occupancy.astype(bool)[clear], expected[clear])
    assert np.all(grown.occupancy[occ.astype(bool)] == 1)


@fuzz(20)
@given(radius=st.sampled_from([-1e-9, -1.0, math.nan, math.inf, -math.inf]))
def test_inflate_bad_numbers_are_named(radius):
    with pytest.raises(ValueError, match="radius_m"):
        parking.GridMap(np.zeros((3, 3), np.uint8)).inflate(radius)


@no_shrink(5)
@given(radius=st.sampled_from(["0.3", None, [0.3], b"1"]))
def test_bug_inflate_non_numbers(radius):
    with pytest.raises(ValueError, match="radius_m"):
        parking.GridMap(np.zeros((3, 3), np.uint8)).inflate(radius)


# ===================================================================== 3. A* planning


def _reachable_costs(blocked: np.ndarray, start, connectivity: int, D: float):
    """Our own Dijkstra over the documented move set: cost of the cheapest path to every cell."""
    h, w = blocked.shape
    moves = [(-1, 0), (1, 0), (0, -1), (0, 1)]
    if connectivity == 8:
        moves += [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[(r, c)]:
            continue
        for dr, dc in moves:
            rr, cc = r + dr, c + dc
            if not (0 <= rr < h and 0 <= cc < w) or blocked[rr, cc]:
                continue
            if dr and dc and (blocked[r + dr, c] or blocked[r, c + dc]):
                continue  # no corner cutting
            nd = d + (D * SQRT2 if dr and dc else D)
            if nd < dist.get((rr, cc), math.inf):
                dist[(rr, cc)] = nd
                heapq.heappush(heap, (nd, (rr, cc)))
    return dist


def check_path(path, blocked, start, goal, connectivity, D, cost):
    path = np.asarray(path)
    assert path.ndim == 2 and path.shape[1] == 2 and len(path) >= 1
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    total = 0.0
    for (r0, c0), (r1, c1) in zip(path[:-1], path[1:]):
        dr, dc = int(r1 - r0), int(c1 - c0)
        assert max(abs(dr), abs(dc)) == 1, f"step ({dr}, {dc}) is not between neighbours"
        if dr and dc:
            assert connectivity == 8, "diagonal step on a 4-connected plan"
            assert not blocked[r0 + dr, c0] and not blocked[r0, c0 + dc], "the path cuts a corner"
        total += D * SQRT2 if dr and dc else D
    assert not any(blocked[r, c] for r, c in path), "the path crosses an obstacle"
    assert cost == pytest.approx(total, rel=1e-9, abs=1e-12)


@st.composite
def grids(draw, valid=True):
    """(grid as passed to plan, blocked mask). With valid=False: empty, wrong-dimensional or wrong-dtype."""
    if not valid:
        kind = draw(st.sampled_from(["empty", "empty", "ndim", "dtype", "list"]))
        if kind == "empty":
            shape = draw(st.sampled_from([(0, 0), (0, 5), (4, 0)]))
            return np.zeros(shape, draw(st.sampled_from(["uint8", "float64", "bool"]))), None
        if kind == "ndim":
            shape = draw(array_shapes(min_dims=0, max_dims=4, min_side=1, max_side=4).filter(lambda s: len(s) != 2))
            return np.zeros(shape, np.uint8), None
        if kind == "dtype":
            shape = (draw(st.integers(1, 5)), draw(st.integers(1, 5)))
            dtype = draw(st.sampled_from(["complex128", "object", "U1", "datetime64[s]"]))
            return np.zeros(shape, dtype) if dtype != "U1" else np.full(shape, "0"), None
        return [], None
    h, w = draw(st.integers(1, 9)), draw(st.integers(1, 9))
    fill = draw(st.sampled_from(["random", "random", "random", "free", "blocked"]))
    if fill == "random":
        p = draw(st.floats(0, 0.6))
        blocked = np.array([[draw(st.floats(0, 1)) < p for _ in range(w)] for _ in range(h)], bool).reshape(h, w)
    else:
        blocked = np.full((h, w), fill == "blocked")
    dtype = draw(st.sampled_from(["uint8", "bool", "int64", "float64", "float32", "list"]))
    if dtype == "list":
        return blocked.astype(int).tolist(), blocked
    grid = blocked.astype(dtype)
    if dtype.startswith("float") and blocked.any() and draw(st.booleans()):
        grid[blocked] = draw(st.sampled_from([np.nan, np.inf, -np.inf, 0.5, -3.0]))  # all documented obstacles
    return grid, blocked


def _grid_ok(grid) -> bool:
    arr = np.asarray(grid)
    return arr.ndim == 2 and arr.size > 0 and arr.dtype.kind in "biuf"


def good_cells(blocked):
    """A free cell, in one of the forms plan accepts (tuple, list, numpy array, numpy integers)."""
    free = [tuple(map(int, rc)) for rc in np.argwhere(~blocked)] or [(0, 0)]
    return st.sampled_from(free).flatmap(lambda t: st.sampled_from(
        [t, list(t), np.array(t), (np.int32(t[0]), np.int64(t[1])), (np.uint8(t[0]), t[1])]))


def bad_cells(blocked):
    h, w = blocked.shape
    walls = [tuple(map(int, rc)) for rc in np.argwhere(blocked)]
    return st.one_of(
        st.sampled_from(walls) if walls else st.just((h, w)),  # on an obstacle
        st.tuples(st.integers(-3, h + 3), st.integers(-3, w + 3)),
        st.tuples(st.integers(-10**20, 10**20), st.integers(-10**20, 10**20)),
        st.tuples(st.floats(allow_nan=True), st.floats(allow_nan=True)),
        st.tuples(st.integers(0, h - 1).map(float), st.integers(0, w - 1)),
        st.tuples(st.booleans(), st.integers(0, w - 1)),
        st.lists(st.integers(0, 3), max_size=4).filter(lambda v: len(v) != 2).map(tuple),
        st.one_of(st.none(), st.integers(), st.text(max_size=3), st.floats()),
    )


def _cell_ok(v, blocked) -> bool:
    """Our reading of plan's contract: a (row, col) pair of (numpy) integers, inside the grid, on a free cell."""
    try:
        items = tuple(v)
    except TypeError:
        return False
    if len(items) != 2:
        return False
    for x in items:
        if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
            return False
    r, c = int(items[0]), int(items[1])
    h, w = blocked.shape
    return 0 <= r < h and 0 <= c < w and not blocked[r, c]


HEURISTICS = parking.heuristic_names
PLAN_PARAMS = ("heuristic", "connectivity", "algorithm", "D", "grid", "start", "goal")
# Half the queries are valid; the others break one or two parameters.
broken_params = st.one_of(st.just(frozenset()), st.frozensets(st.sampled_from(PLAN_PARAMS), min_size=1, max_size=2))


@fuzz(300)
@given(data=st.data(), broken=broken_params, keep_closed=st.booleans())
def test_plan_gives_named_error_or_correct_plan(data, broken, keep_closed):
    draw = data.draw
    heuristic = draw(st.sampled_from(HEURISTICS) if "heuristic" not in broken else
                     st.one_of(st.text(max_size=8), st.none(), st.integers(0, 4), st.just("Diagonal")), "heuristic")
    connectivity = draw(st.sampled_from([4, 8, 8, 8.0]) if "connectivity" not in broken else
                        st.sampled_from([0, 1, 2, 6, 9, -8, 8.5, "8", None, True, ()]), "connectivity")
    if "algorithm" not in broken:
        algorithm = draw(st.sampled_from(["astar", "jps", "jps_plus"]) if connectivity == 8 else st.just("astar"),
                         "algorithm")
    else:
        algorithm = draw(st.sampled_from(["A*", "dijkstra", "", None, 0, "ASTAR", "jps"]), "algorithm")
    D = draw(st.one_of(st.just(1.0), st.floats(0.01, 100), st.integers(1, 5)) if "D" not in broken else
             st.sampled_from([0, 0.0, -1.0, math.nan, math.inf, -math.inf, True, "1", None, 1e308]), "D")
    grid, blocked = draw(grids(valid="grid" not in broken), "grid")
    if blocked is not None:
        start = draw(good_cells(blocked) if "start" not in broken else bad_cells(blocked), "start")
        goal = draw(good_cells(blocked) if "goal" not in broken else bad_cells(blocked), "goal")
    else:
        start, goal = (0, 0), (0, 0)

    # What is wrong, judged from the values themselves (a 'broken' draw may still be valid).
    problems = set()
    if not (isinstance(heuristic, str) and heuristic in HEURISTICS):
        problems.add("heuristic")
    conn_ok = not isinstance(connectivity, bool) and isinstance(connectivity, (int, float)) and connectivity in (4, 8)
    if not conn_ok:
        problems.add("connectivity")
    if not (isinstance(algorithm, str) and algorithm in ("astar", "jps", "jps_plus")) or (
            algorithm in ("jps", "jps_plus") and conn_ok and connectivity != 8):
        problems.add("algorithm")
    if isinstance(D, bool) or not isinstance(D, (int, float)) or not (math.isfinite(D) and D > 0):
        problems.add("D")
    elif blocked is not None and not math.isfinite(D * SQRT2 * (blocked.size + 1)):
        problems.add("D")  # too large: path costs could overflow
    if blocked is None or not _grid_ok(grid):
        problems.add("grid")
    else:
        for name, cell in (("start", start), ("goal", goal)):
            if not _cell_ok(cell, blocked):
                problems.add(name)

    kwargs = dict(heuristic=heuristic, connectivity=connectivity, algorithm=algorithm, D=D, keep_closed=keep_closed)
    event("error" if problems else "valid query")
    if problems:
        with pytest.raises(ValueError) as info:
            parking.plan(grid, start, goal, **kwargs)
        msg = str(info.value)
        named = {p for p in problems if re.search(rf"\b{p}\b", msg)}
        assert named, f"error names none of {sorted(problems)}: {msg!r}"
        return

    result = parking.plan(grid, start, goal, **kwargs)
    h, w = blocked.shape
    s, g = tuple(int(x) for x in start), tuple(int(x) for x in goal)
    costs = _reachable_costs(blocked, s, int(connectivity), float(D))
    event(f"found={result.found}")
    assert result.found == (g in costs), f"found={result.found} but our Dijkstra says reachable={g in costs}"
    assert result.algorithm == algorithm and result.heuristic == heuristic and result.connectivity == connectivity
    if not result.found:
        assert result.path.shape == (0, 2) and result.cost == math.inf
    else:
        check_path(result.path, blocked, s, g, int(connectivity), float(D), result.cost)
        admissible = heuristic in ("zero", "diagonal", "euclidean") or (
            heuristic == "chebyshev" and float(D) <= (SQRT2 if int(connectivity) == 8 else 2.0))
        if admissible:
            assert result.cost == pytest.approx(costs[g], rel=1e-9, abs=1e-12)
        else:
            assert result.cost >= costs[g] - 1e-9 * max(1.0, costs[g])
    if keep_closed:
        assert result.closed.shape == (h, w) and not np.any(result.closed & blocked)


@no_shrink(10)
@given(kwargs=st.sampled_from([{"D": 10**400}, {"D": -(10**400)}, {"connectivity": 8 + 0j},
                               {"connectivity": 4 + 0j}, {"connectivity": np.array([4, 8])}]))
def test_bug_plan_numeric_arguments_that_escape_validation(kwargs):
    (name, _), = kwargs.items()
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        parking.plan(np.zeros((3, 3), np.uint8), (0, 0), (2, 2), **kwargs)


# ---------------------------------------------------------------- GridMap.plan in metres


@st.composite
def metric_point(draw, grid: parking.GridMap, blocked, valid: bool):
    """(kind, point, cell): near the centre of a free cell (valid), or on an obstacle, off the view, malformed."""
    h, w = grid.shape
    if valid:
        kind = "free"
    else:
        kind = draw(st.sampled_from(["obstacle", "off", "off", "nan", "length"]))
        if kind == "obstacle" and not blocked.any():
            kind = "off"
    mpp, off = grid.m_per_px, grid.offset_m

    def to_m(r, c):
        return mpp * c - off, off - mpp * r

    if kind in ("free", "obstacle"):
        choices = np.argwhere(blocked if kind == "obstacle" else ~blocked)
        if not len(choices):  # no free cell at all: any cell is on an obstacle
            kind, choices = "obstacle", np.argwhere(blocked)
        r, c = map(int, draw(st.sampled_from(list(map(tuple, choices)))))
        jr, jc = draw(st.floats(-0.4, 0.4)), draw(st.floats(-0.4, 0.4))
        x, y = to_m(r + jr, c + jc)
        if draw(st.booleans()):
            return kind, (x, y, draw(st.floats(-10, 10))), (r, c)
        return kind, draw(st.sampled_from([(x, y), [x, y], np.array([x, y])])), (r, c)
    if kind == "off":
        r = draw(st.one_of(st.integers(-50, -1), st.integers(h, h + 50), st.integers(0, h - 1)))
        c = draw(st.integers(-50, -1) | st.integers(w, w + 50)) if 0 <= r < h else draw(st.integers(-50, w + 50))
        return kind, to_m(r, c), None
    if kind == "nan":
        bad = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        return kind, draw(st.sampled_from([(bad, 0.0), (0.0, bad), (0.0, 0.0, bad)])), None
    return kind, draw(st.one_of(st.none(), st.just(()), st.lists(st.floats(-1, 1), min_size=1, max_size=6)
                                .filter(lambda v: len(v) not in (2, 3)))), None


@fuzz(200)
@given(data=st.data(), mpp=st.floats(0.005, 0.5), off=st.floats(-2, 2), smooth=st.booleans(),
       algorithm=st.sampled_from(["astar", "jps", "jps_plus"]),
       broken=st.one_of(st.just(frozenset()), st.frozensets(st.sampled_from(["start", "goal"]), min_size=1)))
def test_plan_route_in_metres_named_error_or_correct(data, mpp, off, smooth, algorithm, broken):
    grid_arr, blocked = data.draw(grids())
    grid = parking.GridMap(np.array(grid_arr), m_per_px=mpp, offset_m=off)
    assert np.array_equal(grid.occupancy, blocked.astype(np.uint8))
    ks, start, s_cell = data.draw(metric_point(grid, blocked, "start" not in broken), label="start")
    kg, goal, g_cell = data.draw(metric_point(grid, blocked, "goal" not in broken), label="goal")
    problems = {}
    for name, kind, cell in (("start", ks, s_cell), ("goal", kg, g_cell)):
        if kind == "obstacle":
            problems[name] = "obstacle"
        elif kind == "off":
            problems[name] = "outside"
        elif kind in ("nan", "length"):
            problems[name] = "must be"
    event("error" if problems else "valid")
    if problems:
        with pytest.raises(ValueError) as info:
            parking.plan_route(grid, start, goal, parking.PlannerConfig(algorithm=algorithm), smooth=smooth)
        msg = str(info.value)
        assert any(msg.startswith(name) and what in msg for name, what in problems.items()), (problems, msg)
        return
    route = parking.plan_route(grid, start, goal, parking.PlannerConfig(algorithm=algorithm), smooth=smooth)
    costs = _reachable_costs(blocked, s_cell, 8, 1.0)
    assert route.found == (g_cell in costs)
    event(f"found={route.found}")
    if not route.found:
        assert route.path_m.shape == (0, 2) and route.length_m == math.inf
        return
    check_path(route.cells.path, blocked, s_cell, g_cell, 8, 1.0, route.cells.cost)
    assert route.cells.cost == pytest.approx(costs[g_cell], rel=1e-9, abs=1e-12)
    assert route.astar_length_m == pytest.approx(costs[g_cell] * mpp, rel=1e-9, abs=1e-12)
    # The route's length is its own path's: the smoothed one, never longer than the A* path it smooths.
    assert route.length_m == pytest.approx(np.hypot(*np.diff(route.route_m, axis=0).T).sum(), rel=1e-12, abs=1e-12)
    assert route.length_m <= route.astar_length_m + 1e-9
    centre = lambda rc: (mpp * rc[1] - off, off - mpp * rc[0])  # noqa: E731
    assert route.path_m[0] == pytest.approx(centre(s_cell), abs=1e-9)
    assert route.path_m[-1] == pytest.approx(centre(g_cell), abs=1e-9)
    if smooth:
        assert parking.is_collision_free(route.smoothed.path, grid.occupancy)
        assert route.smoothed_m[0] == pytest.approx(centre(s_cell), abs=1e-9)
        assert route.smoothed_m[-1] == pytest.approx(centre(g_cell), abs=1e-9)


@no_shrink(10)
@given(which=st.sampled_from(["start", "goal"]),
       bad=st.sampled_from(["ab", "1,2", {"x": 0.0, "y": 0.0}, (1j, 0.0), (0.0, [0.0]), (10**400, 0.0),
                            object()]))
def test_bug_plan_route_unconvertible_points(which, bad):
    grid = parking.GridMap(np.zeros((20, 20), np.uint8), m_per_px=0.1, offset_m=1.0)
    ok = grid.to_world((10, 10))
    args = {"start": ok, "goal": ok, which: bad}
    with pytest.raises(ValueError, match=which):
        parking.plan_route(grid, args["start"], args["goal"])


# ===================================================================== 4. command line


GARBAGE = st.text(alphabet="abcxyz019-_.,;: %", max_size=8)


@st.composite
def cli_argv(draw, files):
    """argv from the real subcommands: in 'sane' mode plausible values, otherwise often bad ones."""
    sane = draw(st.integers(0, 2)) > 0

    def pick(good, bad):
        return good if sane else st.one_of(good, bad, bad)

    commands = ["lot", "plan", "park", "scenario"]
    cmd = draw(st.sampled_from(commands) if sane else st.sampled_from(commands + ["bogus", None]))
    slot_list = st.lists(st.integers(1, N_SLOTS), max_size=3).map(lambda v: ",".join(map(str, v)))
    any_slot_list = st.lists(st.integers(-2, 17), max_size=4).map(lambda v: ",".join(map(str, v)))
    slot_lists = pick(st.lists(slot_list, max_size=2), st.lists(st.one_of(any_slot_list, GARBAGE), max_size=3))
    number = pick(st.integers(1, N_SLOTS).map(str),
                  st.one_of(st.integers(-2, 17).map(str), GARBAGE, st.sampled_from(["3.0", "1e3", "nan", "0x3", " 4"])))
    radius = pick(st.sampled_from(["0", "0", "0.15", "0.25", "-0.0"]),
                  st.one_of(st.sampled_from(["-1", "nan", "inf", "-inf", "1e308", "5"]), GARBAGE))
    seed = pick(st.integers(0, 2**40).map(str), GARBAGE)
    common = {
        "--lot": pick(st.sampled_from(files["good_lots"]), st.sampled_from(files["bad_lots"])),
        "--occupied": slot_lists,
    }
    options = {
        "lot": {**common, "--resolution": pick(st.integers(8, 300).map(str), st.one_of(st.integers(-5, 7).map(str),
                                                                                         GARBAGE)),
                "--out": st.sampled_from(files["pngs"]), "--grid": st.sampled_from(files["pngs"]),
                "--inflate": None},
        "plan": {**common, "--slot": number,
                 "--heuristic": pick(st.sampled_from(HEURISTICS), GARBAGE),
                 "--connectivity": pick(st.just("8"), st.one_of(st.just("4"), number)),
                 "--algorithm": pick(st.sampled_from(["astar", "jps", "jps_plus"]), GARBAGE),
                 "--smooth": None, "--csv": st.sampled_from(files["csvs"])},
        "park": {**common, "--slot": number, "--way": pick(st.sampled_from(parking.WAYS), GARBAGE),
                 "--seed": seed, "--turn-radius": radius, "--json": None},
        "scenario": {"--lot": common["--lot"],
                     "--free": pick(st.lists(slot_list.filter(bool), min_size=1, max_size=2), slot_lists),
                     "--way": pick(st.sampled_from(["forward", "backward"]), GARBAGE),
                     "--seed": seed, "--turn-radius": radius, "--json": None},
    }
    argv = [cmd] if cmd else []
    table = options.get(cmd, options["lot"])
    required = {"plan": ["--slot"], "park": ["--slot", "--way"], "scenario": ["--free"] if sane else []}.get(cmd, [])
    names = draw(st.lists(st.sampled_from(sorted(table)), unique=True, max_size=4))
    if sane or draw(st.integers(0, 4)):  # usually give the required options
        names = required + [n for n in names if n not in required]
    for name in names:
        value = table[name]
        argv.append(name)
        if value is None:
            continue
        v = draw(value)
        argv.extend(v if isinstance(v, list) else [v])
    if not sane and not draw(st.integers(0, 3)):  # now and then an option that does not exist, or a stray word
        argv.insert(draw(st.integers(0, len(argv))), draw(st.sampled_from(["--bogus", "--slot=", "-x", "extra",
                                                                             "--version", "-h", "--turn_radius"])))
    return argv


@pytest.fixture(scope="module")
def cli_files(scratch):
    d = scratch / "cli"
    d.mkdir()
    good = d / "good_lot.toml"
    good.write_text(PAPER_TEXT, encoding="utf-8")
    broken = d / "broken_lot.toml"
    broken.write_text(PAPER_TEXT.replace("[camera]", "[camera"), encoding="utf-8")
    wrong = d / "wrong_lot.toml"
    wrong.write_text(PAPER_TEXT.replace("m_per_px = 0.01075269", "m_per_px = -1.0"), encoding="utf-8")
    return {
        "good_lots": ["paper", "paper_lot", str(good)],
        "bad_lots": [str(broken), str(wrong), str(d / "missing.toml"), "no_such_lot", str(d), ""],
        "pngs": [str(d / "out_a.png"), str(d / "sub" / "out_b.png")],
        "csvs": [str(d / "path.csv"), str(d / "sub2" / "path.csv")],
        "dir": d,
    }


def _check_cli_outcome(argv, rc, out, err, usage):
    assert "Traceback" not in err and "Traceback" not in out, err
    if usage:  # argparse's own handling: --help/--version (0) or a usage error (2)
        assert rc in (0, 2), (argv, rc)
        if rc == 2:
            assert "usage:" in err and "error:" in err, err
        return
    cmd = argv[0]
    assert rc in (0, 1, 2, 3), (argv, rc)
    if rc == 2:
        assert err.startswith("error: ") and err.count("\n") == 1, (argv, err)
        assert len(err.strip()) > len("error: ") + 5, err
    elif rc == 3:
        assert cmd == "scenario" and "full" in err, (argv, err)
    elif rc == 1:
        assert cmd in ("plan", "park", "scenario"), (argv, out)
    else:
        assert out, argv


@fuzz(50)
@given(data=st.data())
def test_cli_random_argv_in_process(cli_files, capsys, data):
    argv = data.draw(cli_argv(cli_files), label="argv")
    capsys.readouterr()
    usage = False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            rc = main(argv)
    except SystemExit as exc:
        rc, usage = exc.code, True
    out, err = capsys.readouterr()
    event(f"{argv[0] if argv else None}: {'usage ' if usage else ''}status {rc}")
    _check_cli_outcome(argv, rc, out, err, usage)
    if rc == 0 and not usage and argv[0] == "lot" and "--out" in argv:
        target = Path(argv[argv.index("--out") + 1])
        assert parking.read_image(target).ndim == 3


@no_shrink(3)
@given(data=st.data())
def test_cli_random_argv_subprocess_has_no_traceback(cli_files, data):
    argv = data.draw(cli_argv(cli_files), label="argv")
    r = subprocess.run([sys.executable, "-m", "parking", *argv], capture_output=True, text=True, timeout=120,
                       cwd=ROOT)
    assert r.returncode in (0, 1, 2, 3), (argv, r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr, (argv, r.stderr[-2000:])
    if r.returncode == 2:
        assert "error:" in r.stderr.splitlines()[-1], (argv, r.stderr)


def test_cli_valid_commands_succeed(cli_files, capsys):
    d = cli_files["dir"]
    for argv in (["lot", "--resolution", "64", "--out", str(d / "v.png"), "--grid", str(d / "vg.png"), "--inflate"],
                 ["plan", "--slot", "12", "--connectivity", "4", "--heuristic", "manhattan", "--csv",
                  str(d / "v.csv")],
                 ["park", "--slot", "6", "--way", "parallel", "--json"],
                 ["scenario", "--free", "4,7", "--way", "backward"]):
        assert main(argv) == 0, argv
        out, err = capsys.readouterr()
        assert out and "error" not in err


@no_shrink(10)
@given(option=st.sampled_from(["--out", "--grid"]),
       name=st.sampled_from(["top.txt", "top", "top.toml", "top.png.bak", "afile/top.png"]))
def test_bug_cli_unwritable_image_paths(cli_files, capsys, option, name):
    d = cli_files["dir"]
    (d / "afile").write_text("a file, not a directory")
    capsys.readouterr()
    rc = main(["lot", option, str(d / name)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ")


@no_shrink(4)
@given(where=st.sampled_from(["dir", "under_file"]))
def test_bug_cli_csv_to_a_directory(cli_files, capsys, where):
    d = cli_files["dir"]
    (d / "afile").write_text("a file, not a directory")
    target = d if where == "dir" else d / "afile" / "path.csv"
    capsys.readouterr()
    rc = main(["plan", "--slot", "3", "--csv", str(target)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ")


@no_shrink(1)
@given(n=st.integers(60_000, 1_000_000))
def test_bug_cli_huge_resolution(n):
    limit = textwrap.dedent("""
        import resource, runpy, sys
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        sys.argv = ["parking", "lot", "--resolution", sys.argv[1]]
        runpy.run_module("parking", run_name="__main__")
    """)
    r = subprocess.run([sys.executable, "-c", limit, str(n)], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert "Traceback" not in r.stderr, r.stderr[-600:]
    assert r.returncode == 2 and r.stderr.startswith("error: ") and "resolution" in r.stderr


@no_shrink(3)
@given(seed=st.integers(-(2**40), -1))
def test_bug_cli_negative_seed_is_not_named(capsys, seed):
    capsys.readouterr()
    rc = main(["park", "--slot", "5", "--way", "parallel", "--seed", str(seed)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ") and "seed" in err, err


# ===================================================================== 5. park()


def _valid_slot(v) -> bool:
    return not isinstance(v, (bool, np.bool_)) and isinstance(v, (int, np.integer)) and 1 <= v <= N_SLOTS


bad_slot = st.one_of(st.integers(-3, 0), st.integers(N_SLOTS + 1, N_SLOTS + 3), st.booleans(), st.floats(0, 15),
                     st.integers(1, N_SLOTS).map(str), st.none(), st.just([3]))
bad_way = st.one_of(st.sampled_from(["Forward", "reverse", "", "parallel ", "FORWARD"]), st.none(), st.integers(0, 2))


@fuzz(30)
@given(data=st.data(), broken=st.one_of(st.just(frozenset()), st.frozensets(
    st.sampled_from(["slot", "way", "wrong_way", "occupied", "target"]), min_size=1, max_size=2)))
def test_park_bad_arguments_named_or_run(data, broken):
    draw = data.draw
    slot = draw(bad_slot if "slot" in broken else st.integers(1, N_SLOTS).flatmap(
        lambda n: st.sampled_from([n, np.int64(n), np.int32(n)])), "slot")
    ways = PAPER_LOT.slot(int(slot)).ways_of_parking if _valid_slot(slot) else parking.WAYS
    if "way" in broken:
        way = draw(bad_way, "way")
    elif "wrong_way" in broken:
        way = draw(st.sampled_from([w for w in parking.WAYS if w not in ways] or ["x"]), "way")
    else:
        way = draw(st.sampled_from(ways), "way")
    others = st.integers(1, N_SLOTS).filter(lambda n: not _valid_slot(slot) or n != int(slot))
    occupied = draw(st.lists(others, max_size=4), "occupied")
    if "occupied" in broken:
        occupied += draw(st.lists(st.integers(-2, 0) | st.integers(N_SLOTS + 1, N_SLOTS + 4), min_size=1, max_size=2))
    if "target" in broken and _valid_slot(slot):
        occupied.append(int(slot))
    occupied = draw(st.sampled_from([occupied, tuple(occupied), set(occupied), np.array(occupied, dtype=np.int64)]))

    occ = sorted({int(n) for n in occupied})
    markers = []
    if not _valid_slot(slot):
        markers.append(f"slot {slot!r}")
    else:
        kind = PAPER_LOT.slot(int(slot)).kind
        if int(slot) in occ:
            markers.append(f"slot {int(slot)} is occupied")
        if not (isinstance(way, str) and way in parking.WAYS):
            markers.append(repr(way))
        elif way not in PAPER_LOT.slot(int(slot)).ways_of_parking:
            markers.append(f"slot {int(slot)} is {kind}")
        unknown = [n for n in occ if not 1 <= n <= N_SLOTS]
        if unknown:
            markers.append("occupied: slot")
    event("error" if markers else "valid: parked")
    if markers:
        with pytest.raises(ValueError) as info:
            parking.park(PAPER_LOT, slot, way, occupied=occupied)
        msg = str(info.value)
        assert any(m in msg for m in markers), (markers, msg)
        return
    run = parking.park(PAPER_LOT, slot, way, occupied=occupied)
    assert run.slot == int(slot) and run.way == way and run.occupied == tuple(occ)
    assert isinstance(run.success, bool) and (run.success or run.failure)
    event(f"success={run.success}")


@fuzz(8)
@given(free=st.lists(st.integers(-2, N_SLOTS + 3), max_size=4), way=st.sampled_from(
    ["forward", "backward", "sideways", ""]))
def test_run_scenario_bad_arguments_named_or_run(free, way):
    bad = [n for n in free if not 1 <= n <= N_SLOTS]
    if bad:
        with pytest.raises(ValueError, match=rf"slot {bad[0]}\b"):
            parking.run_scenario(PAPER_LOT, free, way=way)
        return
    if way not in ("forward", "backward"):
        with pytest.raises(ValueError, match="way"):
            parking.run_scenario(PAPER_LOT, free, way=way)
        return
    result = parking.run_scenario(PAPER_LOT, free, way=way)
    if not free:
        assert result.slot is None and result.run is None
    else:
        assert result.slot == min(free) and result.run is not None


@no_shrink(10)
@given(target=st.sampled_from([5, 6, 9]), occupied=st.one_of(
    st.lists(st.integers(1, 4), max_size=2).flatmap(
        lambda ok: st.sampled_from([2.5, 3.7, True, "3", "x", math.nan, None]).map(lambda bad: ok + [bad])),
    st.sampled_from(["12", "34"]), st.none()))
def test_bug_park_occupied_entries_that_are_not_slot_numbers(target, occupied):
    with pytest.raises(ValueError, match="occupied"):
        parking.park(PAPER_LOT, target, "parallel", occupied=occupied)


_bad_configs = [
    ("max_time_s", lambda v: replace(MissionConfig(), sim=SimConfig(max_time_s=v)), [0.0, -1.0, math.inf, math.nan]),
    ("rate_hz", lambda v: replace(MissionConfig(), control=ControlConfig(rate_hz=v)), [0.0, math.nan]),
    ("wheel_radius_m", lambda v: replace(MissionConfig(), robot=Pioneer3DX(wheel_radius_m=v)), [0.0]),
]


@no_shrink(8)
@given(case=st.sampled_from([(name, make, v) for name, make, values in _bad_configs for v in values]))
def test_bug_park_unvalidated_config_fields(case):
    name, make, value = case
    with pytest.raises(ValueError, match=name):
        parking.park(PAPER_LOT, 5, "parallel", config=make(value))


@no_shrink(2)
@given(field=st.sampled_from(["mass_kg=float('nan')", "mass_kg=float('inf')", "mass_kg=-1.0", "width_m=0.0"]))
def test_bug_park_bad_body_config_crashes_the_interpreter(field):
    cls = "Pioneer3DX" if field.startswith("width") else "RobotDynamics"
    part = "robot" if cls == "Pioneer3DX" else "dynamics"
    script = textwrap.dedent(f"""
        import parking
        from parking.config import MissionConfig, Pioneer3DX, RobotDynamics
        try:
            parking.park("paper", 5, "parallel", config=MissionConfig({part}={cls}({field})))
        except ValueError as exc:
            print("ValueError:", exc)
    """)
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 0, f"the interpreter died (status {r.returncode}): {r.stderr[-300:]}"
    assert r.stdout.startswith("ValueError:") and field.split("=")[0] in r.stdout
