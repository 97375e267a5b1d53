"""Readers for the Moving AI Lab 2-D grid benchmark files (.map and .scen).

Used to check the A* planner of Celebi et al. 2021 (Section 2) against published
optimal path lengths (N. Sturtevant, "Benchmarks for Grid-Based Pathfinding",
IEEE TCIAIG 4(2), 2012). The lengths assume 8-connected moves, straight step 1,
diagonal step sqrt(2), no corner cutting: ``plan(..., heuristic="diagonal",
connectivity=8, D=1.0)``.

Formats:

* ``.map``: header lines ``type <name>``, ``height H``, ``width W``, ``map``, then H
  rows of W characters. ``.``, ``G`` and ``S`` are passable; ``@``, ``O``, ``T`` and
  ``W`` are blocked. Row 0 is the top row.
* ``.scen``: first line ``version 1`` (fields separated by tabs) or ``version 1.0``
  (separated by spaces), then rows of 9 fields: bucket, map path, map width, map
  height, start x, start y, goal x, goal y, optimal length. **x is the column and y
  the row**; :attr:`BenchmarkQuery.start` and :attr:`BenchmarkQuery.goal` give
  (row, col).

The benchmark calls a row of a ``.scen`` file a scenario; here it is a
:class:`BenchmarkQuery`, so as not to be confused with the paper's scenarios 1-3
(:func:`parking.run_scenario`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

__all__ = ["BenchmarkQuery", "read_map", "read_scenarios", "PASSABLE", "BLOCKED"]

#: Map characters for passable and blocked cells.
PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")
# Lookup table from character code to 0 (passable), 1 (blocked) or _UNKNOWN.
_UNKNOWN = 2
_CELL_CODE = np.full(256, _UNKNOWN, dtype=np.uint8)
_CELL_CODE[[ord(ch) for ch in PASSABLE]] = 0
_CELL_CODE[[ord(ch) for ch in BLOCKED]] = 1


@dataclass(frozen=True)
class BenchmarkQuery:
    """One row of a .scen file. Coordinates are cells; length is in cells."""

    bucket: int
    map: str
    width: int
    height: int
    start_x: int
    start_y: int
    goal_x: int
    goal_y: int
    optimal_length: float

    @property
    def start(self) -> tuple[int, int]:
        """Start as (row, col) = (start_y, start_x)."""
        return (self.start_y, self.start_x)

    @property
    def goal(self) -> tuple[int, int]:
        """Goal as (row, col) = (goal_y, goal_x)."""
        return (self.goal_y, self.goal_x)


def _read_lines(path) -> list[str]:
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"benchmark file not found: {path}")
    with open(path, encoding="ascii", errors="strict", newline="") as handle:
        try:
            text = handle.read()
        except UnicodeDecodeError as exc:
            raise ValueError(f"{path}: not an ASCII text file ({exc})") from None
    # Accept both LF and CRLF line ends; a final line end does not open a new line.
    lines = text.replace("\r\n", "\n").split("\n")
    if len(lines) > 1 and lines[-1] == "":
        lines.pop()
    return lines


def _header_int(path, lines, index, key) -> int:
    line_no = index + 1
    if index >= len(lines):
        raise ValueError(f"{path}:{line_no}: missing header line '{key} <int>'")
    parts = lines[index].split()
    if len(parts) != 2 or parts[0] != key:
        raise ValueError(f"{path}:{line_no}: expected '{key} <int>', got {lines[index]!r}")
    try:
        value = int(parts[1])
    except ValueError:
        raise ValueError(f"{path}:{line_no}: {key} is not an integer: {parts[1]!r}") from None
    if value <= 0:
        raise ValueError(f"{path}:{line_no}: {key} must be positive, got {value}")
    return value


def read_map(path) -> np.ndarray:
    """Read a Moving AI ``.map`` file as an (H, W) uint8 array, 1 = blocked."""
    path = os.fspath(path)
    lines = _read_lines(path)
    if not lines or not lines[0].startswith("type ") or len(lines[0].split()) != 2:
        got = lines[0] if lines else ""
        raise ValueError(f"{path}:1: expected 'type <name>', got {got!r}")
    height = _header_int(path, lines, 1, "height")
    width = _header_int(path, lines, 2, "width")
    if len(lines) < 4 or lines[3].strip() != "map":
        got = lines[3] if len(lines) > 3 else ""
        raise ValueError(f"{path}:4: expected 'map', got {got!r}")
    rows = lines[4 : 4 + height]
    if len(rows) < height:
        raise ValueError(f"{path}: expected {height} map rows, found {len(rows)}")
    trailing = [ln for ln in lines[4 + height :] if ln.strip()]
    if trailing:
        raise ValueError(
            f"{path}:{4 + height + 1}: unexpected text after the {height} map rows"
        )
    grid = np.empty((height, width), dtype=np.uint8)
    for r, row in enumerate(rows):
        line_no = 5 + r
        if len(row) != width:
            raise ValueError(f"{path}:{line_no}: expected {width} characters, got {len(row)}")
        cells = _CELL_CODE[np.frombuffer(row.encode("ascii"), dtype=np.uint8)]
        if (cells == _UNKNOWN).any():
            col = int(np.argmax(cells == _UNKNOWN))
            raise ValueError(
                f"{path}:{line_no}: unknown map character {row[col]!r} in column {col}"
            )
        grid[r] = cells
    return grid


_INT_FIELDS = ("bucket", "width", "height", "start_x", "start_y", "goal_x", "goal_y")


def read_scenarios(path) -> list[BenchmarkQuery]:
    """Read a Moving AI ``.scen`` file (``version 1`` or ``version 1.0``), one
    :class:`BenchmarkQuery` per row."""
    path = os.fspath(path)
    lines = _read_lines(path)
    header = lines[0].strip() if lines else ""
    if header == "version 1":
        def split(line):
            # Tab-separated; fall back to any whitespace for hand-edited files.
            return line.split("\t") if "\t" in line else line.split()
    elif header == "version 1.0":
        split = str.split
    else:
        raise ValueError(f"{path}:1: expected 'version 1' or 'version 1.0', got {header!r}")

    scenarios = []
    for index in range(1, len(lines)):
        line = lines[index]
        if not line.strip():
            continue
        line_no = index + 1
        fields = [f.strip() for f in split(line)]
        if len(fields) != 9:
            raise ValueError(f"{path}:{line_no}: expected 9 fields, got {len(fields)}: {line!r}")
        values = {}
        try:
            values["bucket"] = int(fields[0])
            for name, text in zip(_INT_FIELDS[1:], fields[2:8]):
                values[name] = int(text)
            length = float(fields[8])
        except ValueError as exc:
            raise ValueError(f"{path}:{line_no}: malformed field ({exc}): {line!r}") from None
        if not math.isfinite(length) or length < 0:
            raise ValueError(f"{path}:{line_no}: optimal length must be finite and >= 0: {line!r}")
        w, h = values["width"], values["height"]
        for axis, limit in (("x", w), ("y", h)):
            for end in ("start", "goal"):
                v = values[f"{end}_{axis}"]
                if not 0 <= v < limit:
                    raise ValueError(
                        f"{path}:{line_no}: {end}_{axis}={v} is outside the {w} x {h} map"
                    )
        scenarios.append(BenchmarkQuery(map=fields[1], optimal_length=length, **values))
    return scenarios
