"""Compare two results directories CSV by CSV: identical apart from wall-clock columns?

    python tools/compare_results.py BEFORE_DIR AFTER_DIR [--rename old=new ...] [--rtol 0] [--atol 0]

Every CSV under BEFORE_DIR (recursively) is read and compared with the file of
the same relative path under AFTER_DIR: the same columns in the same order
(after the explicit ``--rename`` mappings), the same rows, and the same values
in every column except the wall-clock ones (``pgt_ms``, ``real_time_factor``,
``wall_time_s``, any column whose name ends in ``_ms``, ``_us``, ``_s_wall`` or
``_ratio``, and the book tables' columns that name a clock in words: PGT,
real-time factor, wall time, (ms), steps per second, CPU). Text and integer columns must match exactly; float columns
within ``--rtol`` and ``--atol`` (default 0: exactly). It prints one line per file and the
largest float difference, and exits 1 if any file differs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

WALL_CLOCK = {"pgt_ms", "real_time_factor", "wall_time_s"}


# The book's tables name the same clocks in words.
WALL_CLOCK_WORDS = ("pgt", "real-time factor", "wall time", "(ms)", "(µs)", "steps per second", "cpu")


def _wall_clock(column: str) -> bool:
    lower = column.lower()
    return (column in WALL_CLOCK or column.endswith(("_ms", "_us", "_s_wall", "_ratio"))
            or any(word in lower for word in WALL_CLOCK_WORDS))


def compare(before: Path, after: Path, renames: dict, rtol: float, atol: float = 0.0) -> tuple[bool, str]:
    a = pd.read_csv(before).rename(columns=renames)
    if not after.is_file():
        return False, "missing after"
    b = pd.read_csv(after)
    if list(a.columns) != list(b.columns):
        return False, f"columns differ: {sorted(set(a.columns) ^ set(b.columns))} or order"
    if len(a) != len(b):
        return False, f"rows differ: {len(a)} vs {len(b)}"
    worst, problems = 0.0, []
    for column in a.columns:
        if _wall_clock(column):
            continue
        x, y = a[column], b[column]
        if x.dtype.kind == "f" or y.dtype.kind == "f":
            x, y = x.to_numpy(float), y.to_numpy(float)
            same_nan = np.isnan(x) == np.isnan(y)
            ok = same_nan & (np.isnan(x) | np.isclose(x, y, rtol=rtol, atol=atol))
            finite = ~np.isnan(x) & ~np.isnan(y)
            rel = 0.0
            if finite.any():
                scale = np.maximum(np.abs(x[finite]), 1e-300)
                rel = float(np.max(np.abs(x[finite] - y[finite]) / scale))
            if not ok.all():
                problems.append(f"{column!r} in {int((~ok).sum())} row(s), largest relative difference {rel:.1e}")
            else:
                worst = max(worst, rel)
        elif not x.astype(str).equals(y.astype(str)):
            problems.append(f"{column!r} (text) in {int((x.astype(str) != y.astype(str)).sum())} row(s)")
    if problems:
        return False, "differs: " + "; ".join(problems)
    return True, "identical" if worst == 0 else f"equal within tolerance (largest relative difference {worst:.1e})"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--rename", action="append", default=[], help="old=new column name mapping")
    parser.add_argument("--rtol", type=float, default=0.0)
    parser.add_argument("--atol", type=float, default=0.0)
    args = parser.parse_args(argv)
    renames = dict(item.split("=", 1) for item in args.rename)
    bad = 0
    for before in sorted(args.before.rglob("*.csv")):
        rel = before.relative_to(args.before)
        ok, why = compare(before, args.after / rel, renames, args.rtol, args.atol)
        bad += not ok
        print(f"{'ok  ' if ok else 'DIFF'} {rel}: {why}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
