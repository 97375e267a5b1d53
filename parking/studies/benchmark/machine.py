"""The benchmark's record of the machine and its timing protocol: versions, load, ``run_timed``, ratios."""

from __future__ import annotations


import datetime
import hashlib
import importlib.metadata
import math
import os
import platform
import statistics
import time
import traceback
from dataclasses import dataclass

import numpy as np
import pandas as pd

from parking import paths
from parking.grid.context import path_length


SQRT2 = math.sqrt(2.0)
#: The libraries whose versions the record keeps.
LIBRARIES = ("numpy", "numba", "pyastar2d", "scikit-image", "networkx", "pandas")
#: Our planner as it appears in the tables, and the problem each peer is compared on.
OURS_8, OURS_JPS, OURS_4 = "ours (diagonal, 8)", "ours JPS (diagonal, 8)", "ours (manhattan, 4)"
PYASTAR, MCP8, MCP4, NETWORKX = "pyastar2d (4)", "scikit-image MCP (8, cuts corners)", "scikit-image MCP (4)", "networkx A* (8)"


# --------------------------------------------------------------------------- protocol and record


@dataclass(frozen=True)
class Timing:
    """How often a case is timed: ``min_repeats`` to ``repeats`` calls after a warm-up, within a budget."""

    repeats: int = 30
    min_repeats: int = 5
    max_seconds_per_case: float = 0.1
    peer_seconds_per_case: float = 0.05

    def __post_init__(self):
        for name in ("repeats", "min_repeats"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"Timing.{name} must be an integer >= 1, got {value!r}")
        for name in ("max_seconds_per_case", "peer_seconds_per_case"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"Timing.{name} must be a finite number >= 0, got {value!r}")


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def version(dist: str) -> str:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def load_average():
    return list(os.getloadavg()) if hasattr(os, "getloadavg") else None


def environment() -> dict:
    """The machine, the Python and library versions, and hashes of our search kernels' sources."""
    env = {
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "cpu_model": cpu_model(),
        "logical_cpus": os.cpu_count(),
        "cpus_usable": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "load_average_at_start": load_average(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "versions": {name: version(name) for name in LIBRARIES},
    }
    for module in ("astar", "context", "jps"):
        source = paths.ROOT / "parking" / "grid" / f"{module}.py"
        env[f"parking_grid_{module}_sha256"] = hashlib.sha256(source.read_bytes()).hexdigest()
    return env


def environment_table(env: dict, timing: Timing, scaling_repeats: int, n_rows: int, sweep_s: float,
                      notebook_s: float) -> pd.DataFrame:
    """The record of the run as an (item, value) table."""
    return pd.DataFrame([
        ("date (UTC)", env["date_utc"]),
        ("CPU", f"{env['cpu_model']}, {env['logical_cpus']} logical CPUs"),
        ("load average at start (1, 5, 15 min)", ", ".join(f"{v:.2f}" for v in env["load_average_at_start"] or [])),
        ("Python", env["python"]),
        *[(name, v) for name, v in env["versions"].items()],
        ("timed calls per case", f"lot: {timing.min_repeats} to {timing.repeats} after one warm-up (budget "
                                 f"{timing.max_seconds_per_case} s per case); Moving AI subsample: the same with "
                                 f"budget {timing.peer_seconds_per_case} s, MCP 1 to 3, networkx 1; scaling: "
                                 f"{scaling_repeats}"),
        ("Moving AI sweep", f"{n_rows} rows in {sweep_s:.0f} s, one timed call each"),
        ("notebook wall time", f"{notebook_s:.0f} s"),
    ], columns=["item", "value"])


# --------------------------------------------------------------------------- timing helpers


def run_timed(fn, timing: Timing = Timing(), warmup=True, n_max=None, budget_s=None, n_min=None):
    """(last result, median ns, number of timed calls) of calling fn().

    One untimed warm-up call when ``warmup``; then timed calls until ``n_max``
    (default ``timing.repeats``) or until the budget (default
    ``timing.max_seconds_per_case``) is spent, but at least ``n_min`` (default
    ``timing.min_repeats``, at most ``n_max``).
    """
    n_max = timing.repeats if n_max is None else n_max
    n_min = min(timing.min_repeats if n_min is None else n_min, n_max)
    budget_ns = (timing.max_seconds_per_case if budget_s is None else budget_s) * 1e9
    if warmup:
        fn()
    times = []
    spent = 0
    result = None
    while len(times) < n_max and (len(times) < n_min or spent < budget_ns):
        t0 = time.perf_counter_ns()
        result = fn()
        dt = time.perf_counter_ns() - t0
        times.append(dt)
        spent += dt
    return result, float(statistics.median(times)), len(times)


def median_ratio(peer, ours) -> float:
    """median(peer) / median(ours) over the finite values of each (nan when either has none)."""
    p = np.asarray(peer, dtype=float)
    o = np.asarray(ours, dtype=float)
    p, o = p[np.isfinite(p)], o[np.isfinite(o)]
    if p.size == 0 or o.size == 0:
        return math.nan
    return float(np.median(p) / np.median(o))


def error_text(exc: BaseException) -> str:
    last = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
    where = f" at {last[0].filename.rsplit('/', 1)[-1]}:{last[0].lineno}" if last else ""
    return f"{type(exc).__name__}: {exc}{where}"


def cost_of_cells(path) -> float:
    """Length of a (row, col) cell path: 1 per straight step, sqrt(2) per diagonal."""
    if path is None or len(path) == 0:
        return math.inf
    return path_length(np.asarray(path))


def corner_cuts(occ, path) -> int:
    """Diagonal steps of ``path`` that squeeze between two cells of which one is blocked."""
    cuts = 0
    for (r0, c0), (r1, c1) in zip(path[:-1], path[1:]):
        if r0 != r1 and c0 != c1 and (occ[r0, c1] or occ[r1, c0]):
            cuts += 1
    return cuts


def value_range(values, fmt="{:.3f}") -> str:
    """'min to max' of the finite values, or 'none' when there are none."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return "none" if v.size == 0 else f"{fmt.format(v.min())} to {fmt.format(v.max())}"


def agree(a: float, b: float, tol: float = 1e-6) -> bool:
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= tol * max(1.0, abs(b))


def within(cost, length) -> bool:
    """The Moving AI tolerance: |cost - length| <= 1e-4 * length + 0.01."""
    return math.isfinite(cost) and abs(cost - length) <= 1e-4 * length + 0.01
