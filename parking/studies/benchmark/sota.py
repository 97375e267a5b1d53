"""Grid search at the state of the art: beside warthog's quoted times (``data/benchmarks/warthog.csv``), and our JPS beside an earlier commit's."""

from __future__ import annotations


import math
import statistics
import time

import numpy as np
import pandas as pd

from parking import paths

from parking.grid.astar import plan
from parking.studies import timing as timing_
from parking.studies.timing import quartiles
from parking.studies.benchmark.lot import _paired_ns
from parking.studies.benchmark.machine import within
from parking.studies.benchmark.peers import pyastar4, pyastar_weights


# --------------------------------------------------------------------------- grid search at the state of the art

#: warthog (ShortestPathLab's C++ grid search, MIT; https://github.com/ShortestPathLab/warthog) as quoted, with our
#: planner's own times before its search context, in data/benchmarks/warthog.csv (its source and units are in
#: data/benchmarks/README.md). warthog is not on the package registries, so it is not run here.
WARTHOG_DATE = "2026-12-14"
WARTHOG_MACHINE = "this kind of machine (shared 2-core x86-64 virtual machine), warthog's own timer, all rows"
_QUOTED = pd.read_csv(paths.WARTHOG)
_TRIVIAL = _QUOTED["map"].str.startswith("trivial")
#: Per map: warthog's A* and JPS, and ours before the search context (mean us per query).
WARTHOG = _QUOTED[~_TRIVIAL].reset_index(drop=True)
#: The trivial query before the context (neighbouring cells on an empty 512 x 512 grid), us.
TRIVIAL_BEFORE_US = {"astar": float(_QUOTED[_TRIVIAL]["ours before A* us"].iloc[0]),
                     "jps": float(_QUOTED[_TRIVIAL]["ours before JPS us"].iloc[0])}


def _median_call_ns(fn, repeats: int):
    """(result, median ns) of ``repeats`` calls of fn() (no warm-up: the caller warms up)."""
    times = []
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        result = fn()
        times.append(time.perf_counter_ns() - t0)
    return result, float(statistics.median(times))


def sota_rows(scenarios, row_step: int, first_row: int = 1):
    """The rows of one map the state-of-the-art table runs: every ``row_step``-th from ``first_row``."""
    if isinstance(row_step, bool) or not isinstance(row_step, int) or row_step < 1:
        raise ValueError(f"row_step must be an integer >= 1, got {row_step!r}")
    return list(range(first_row, len(scenarios), row_step))


#: The algorithms of the state-of-the-art table: (parking.plan's name, label, warthog's figure it is set beside).
SOTA_ALGORITHMS = (("astar", "A*", "A*"), ("jps", "JPS", "JPS"), ("jps_plus", "JPS+", "JPS"))


def grid_search_sota(maps, scenarios, row_step: int = 7, repeats: int = 3) -> pd.DataFrame:
    """Our A*, JPS and JPS+ per Moving AI map beside warthog's quoted times: one row per (map, query, algorithm).

    Each query runs through the public face, ``parking.plan`` with the map's
    :class:`~parking.grid.context.SearchContext` (built once per map, outside the
    timing, with the jump tables of JPS and JPS+), the three algorithms in turn,
    ``repeats`` calls each; a query's time is the median of its calls. Costs are
    checked against the optimal lengths. ``prepare_ms`` is the per-map
    preprocessing each algorithm needs, timed once: for A* the context (node
    arrays and marks), for JPS its stop bits, for JPS+ its jump table
    (:func:`parking.grid.jps.prepare`; both on top of the context).
    """
    from parking.grid.context import SearchContext
    from parking.grid.jps import prepare

    for algorithm in ("jps", "jps_plus"):  # compile the builders outside the timing
        prepare(SearchContext(np.zeros((4, 4), dtype=np.uint8)), algorithm)
    rows = []
    for name, occ in maps.items():
        t0 = time.perf_counter()
        ctx = SearchContext(occ)
        prepare_ms = {"astar": (time.perf_counter() - t0) * 1e3}
        for algorithm in ("jps", "jps_plus"):
            prepare_ms[algorithm] = prepare(ctx, algorithm) * 1e3
        for index in sota_rows(scenarios[name], row_step):
            sc = scenarios[name][index]
            for algorithm, _, _ in SOTA_ALGORITHMS:
                plan(ctx, sc.start, sc.goal, algorithm=algorithm)  # warm: caches, branch predictors
                p, ns = _median_call_ns(lambda: plan(ctx, sc.start, sc.goal, algorithm=algorithm), repeats)
                rows.append({"map": name, "row": index, "algorithm": algorithm, "us": ns / 1e3,
                             "expanded": p.expanded, "cost": p.cost, "optimal_length": sc.optimal_length,
                             "optimal": within(p.cost, sc.optimal_length), "prepare_ms": prepare_ms[algorithm]})
    return pd.DataFrame(rows)


def _ratio_column(label: str, theirs: str) -> str:
    return f"ours / warthog {label}" if label == theirs else f"ours {label} / warthog {theirs}"


def sota_table(queries: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(numbers, formatted table): mean us per query, expansions and preprocessing per map, beside warthog's
    quoted figures (JPS+ beside warthog's JPS)."""
    out = []
    for name, df in queries.groupby("map", sort=True):
        entry = {"map": name, "rows run": df["row"].nunique()}
        quoted = WARTHOG.set_index("map").loc[name] if name in set(WARTHOG["map"]) else None
        for algorithm, label, theirs in SOTA_ALGORITHMS:
            d = df[df.algorithm == algorithm]
            if d.empty:
                continue
            us = float(d.us.mean())
            entry[f"ours {label} us"] = us
            entry[f"ours {label} expanded"] = float(d.expanded.mean())
            entry[f"ours {label} ns per expansion"] = us * 1e3 / float(d.expanded.mean())
            entry[f"ours {label} optimal"] = f"{int(d.optimal.sum())}/{len(d)}"
            entry[f"ours {label} preprocessing ms"] = float(d.prepare_ms.iloc[0])
            if quoted is not None:
                if label == theirs:
                    entry[f"ours before {label} us (quoted)"] = float(quoted[f"ours before {label} us"])
                    entry[f"warthog {label} us (quoted)"] = float(quoted[f"warthog {label} us"])
                entry[_ratio_column(label, theirs)] = us / float(quoted[f"warthog {theirs} us"])
        out.append(entry)
    summary = pd.DataFrame(out)
    table = summary.copy()
    for col in table.columns:
        if col.endswith(" us") or col.endswith("(quoted)"):
            table[col] = table[col].map(lambda v: f"{v:,.1f}" if v < 100 else f"{v:,.0f}")
        elif col.endswith("expanded") or col.endswith("ns per expansion"):
            table[col] = table[col].map(lambda v: f"{v:,.0f}")
        elif col.endswith("preprocessing ms"):
            table[col] = table[col].map(lambda v: f"{v:,.1f}")
        elif "/ warthog " in col:
            table[col] = table[col].map(lambda v: f"{v:.2f}x")
    order = ["map", "rows run"]
    for _, label, theirs in SOTA_ALGORITHMS:
        order += [f"warthog {label} us (quoted)", f"ours before {label} us (quoted)", f"ours {label} us",
                  _ratio_column(label, theirs), f"ours {label} expanded", f"ours {label} ns per expansion",
                  f"ours {label} optimal", f"ours {label} preprocessing ms"]
    return summary, table[[c for c in order if c in table.columns]]


def trivial_queries(repeats: int = 2000, size: int = 512) -> pd.DataFrame:
    """The fixed cost of a query: neighbouring cells on an empty ``size`` x ``size`` grid.

    Ours through ``parking.plan`` with a SearchContext and with the plain array
    (whose content plan compares with the grid it saw last, O(cells)), A* and
    JPS, the goal east of the start and diagonally south-east of it; pyastar2d
    (4-connected, east) beside them. Median microseconds of ``repeats`` calls.
    The two faces of one algorithm and query are called in turn, so that each
    context row also has the pairs' ratio, context over plain array: its median,
    quartiles and count (``ratio_median``, ``ratio_q1``, ``ratio_q3``,
    ``pairs``), the spread a timing claim needs (:mod:`parking.studies.timing`).
    """
    from parking.grid.context import SearchContext

    occ = np.zeros((size, size), dtype=np.uint8)
    ctx = SearchContext(occ)
    weights = pyastar_weights(occ)
    s = (size // 2, size // 2)
    rows = []
    for goal, where in (((s[0], s[1] + 1), "east neighbour"), ((s[0] + 1, s[1] + 1), "south-east neighbour")):
        for algorithm, label, _ in SOTA_ALGORITHMS:
            calls = _paired_ns(lambda algorithm=algorithm, goal=goal: plan(ctx, s, goal, algorithm=algorithm),
                               lambda algorithm=algorithm, goal=goal: plan(occ, s, goal, algorithm=algorithm),
                               repeats)
            q1, med, q3, n = quartiles(calls[2] / calls[3])
            for face, p, ns in (("SearchContext", calls[0], calls[2]), ("plain array", calls[1], calls[3])):
                rows.append({"query": where, "planner": f"ours {label}",
                             "face": f"parking.plan({face})", "us": float(np.median(ns)) / 1e3, "expanded": p.expanded,
                             "before us (quoted)": TRIVIAL_BEFORE_US.get(algorithm, math.nan)
                             if where == "east neighbour" else math.nan,
                             **({"ratio_median": med, "ratio_q1": q1, "ratio_q3": q3, "pairs": n}
                                if face == "SearchContext" else {})})
    fn = (lambda: pyastar4(weights, s, (s[0], s[1] + 1)))
    fn()
    _, ns = _median_call_ns(fn, repeats)
    rows.append({"query": "east neighbour", "planner": "pyastar2d (4)", "face": "pyastar2d.astar_path",
                 "us": ns / 1e3, "expanded": math.nan, "before us (quoted)": math.nan})
    return pd.DataFrame(rows)


def trivial_table(trivial: pd.DataFrame) -> pd.DataFrame:
    table = trivial.drop(columns=[c for c in ("ratio_median", "ratio_q1", "ratio_q3", "pairs") if c in trivial])
    table["us"] = table.us.map(lambda v: f"{v:.1f}")
    table["expanded"] = table.expanded.map(lambda v: "" if pd.isna(v) else f"{v:.0f}")
    table["before us (quoted)"] = table["before us (quoted)"].map(lambda v: "" if pd.isna(v) else f"{v:.0f}")
    return table.rename(columns={"us": "median us"})


# --------------------------------------------------------------------------- jump point search before and after

#: The grid-search modules a commit's ``parking.plan`` needs (astar imports gridsearch and jps, gridsearch config).
_PLAN_MODULES = ("__init__", "astar", "gridsearch", "jps", "config")


def planner_at(commit: str, dest):
    """``parking.plan`` as it was at ``commit``: its grid-search modules (:data:`_PLAN_MODULES`, ``__init__``
    emptied) unpacked under ``dest`` as a package of another name and imported. Returns the module astar.

    The kernels compile on first use (numba caches them under ``dest``); the
    package shares nothing with the installed one, so both run in one process.
    """
    import importlib
    import shutil
    import sys
    from pathlib import Path

    from parking.studies.simspeed import tree_at

    root = tree_at(commit, Path(dest) / "tree")
    name = f"parking_at_{commit}"
    package = Path(dest) / "packages" / name
    package.mkdir(parents=True, exist_ok=True)
    for module in _PLAN_MODULES[1:]:
        source = root / "parking" / f"{module}.py"
        if not source.is_file():
            raise ValueError(f"commit {commit!r} has no parking/{module}.py")
        shutil.copy(source, package / f"{module}.py")
    (package / "__init__.py").write_text("")
    shutil.rmtree(root)
    if str(package.parent) not in sys.path:
        sys.path.insert(0, str(package.parent))
    return importlib.import_module(f"{name}.astar")


def jps_before_after(maps, scenarios, before, row_step: int = 7, repeats: int = 3, rounds: int = 1) -> pd.DataFrame:
    """JPS as it was (``before``: a module astar from :func:`planner_at`) beside ours and JPS+, query by query.

    The rows of :func:`grid_search_sota` for the same ``row_step``, each through its own public
    ``plan`` with a search context per map (built, with its tables, outside the
    timing); the three in turn per query, one warm-up call each in the first
    round, then the median of ``repeats`` calls. All the rows are run ``rounds``
    times over, so that each ratio has a spread measured in the same run (the
    round-to-round spread of :func:`before_after_table`'s medians). One row per
    (round, map, query, planner).
    """
    from parking.grid.context import SearchContext
    from parking.grid.jps import prepare

    if isinstance(rounds, bool) or not isinstance(rounds, int) or rounds < 1:
        raise ValueError(f"rounds must be an integer >= 1, got {rounds!r}")
    contexts = {}
    for name, occ in maps.items():
        contexts[name] = {"JPS before": before.SearchContext(occ), "JPS": SearchContext(occ),
                          "JPS+": SearchContext(occ)}
        prepare(contexts[name]["JPS"], "jps")
        prepare(contexts[name]["JPS+"], "jps_plus")
    faces = {"JPS before": (before.plan, "jps"), "JPS": (plan, "jps"), "JPS+": (plan, "jps_plus")}
    rows = []
    for round_ in range(rounds):
        for name in maps:
            for index in sota_rows(scenarios[name], row_step):
                sc = scenarios[name][index]
                for label, (face, algorithm) in faces.items():
                    ctx = contexts[name][label]
                    if round_ == 0:
                        face(ctx, sc.start, sc.goal, algorithm=algorithm)
                    p, ns = _median_call_ns(lambda: face(ctx, sc.start, sc.goal, algorithm=algorithm), repeats)
                    rows.append({"round": round_, "map": name, "row": index, "planner": label, "us": ns / 1e3,
                                 "expanded": p.expanded, "optimal": within(p.cost, sc.optimal_length)})
    return pd.DataFrame(rows)


#: The before-and-after ratios: (the ratio's column, its numerator, its denominator).
BEFORE_AFTER_RATIOS = (("JPS / before", "JPS", "JPS before"), ("JPS+ / before", "JPS+", "JPS before"),
                       ("JPS+ / JPS", "JPS+", "JPS"))


def before_after_rounds(queries: pd.DataFrame) -> pd.DataFrame:
    """Per (map, round): the median over the rows of each query's time ratio (:data:`BEFORE_AFTER_RATIOS`)."""
    queries = queries if "round" in queries else queries.assign(round=0)
    out = []
    for (name, round_), df in queries.groupby(["map", "round"], sort=True):
        wide = df.pivot(index="row", columns="planner", values="us")
        out.append({"map": name, "round": round_, **{label: float((wide[a] / wide[b]).median())
                                                      for label, a, b in BEFORE_AFTER_RATIOS}})
    return pd.DataFrame(out)


def before_after_claims(queries: pd.DataFrame) -> dict:
    """{ratio label: {map: timing.Comparison}}: each per-round median ratio below 1 (faster), with its spread
    over the rounds."""
    per_round = before_after_rounds(queries)
    return {label: {name: timing_.sample(df[label], "<", 1.0, what=f"{label}, {name}", log=True)
                    for name, df in per_round.groupby("map", sort=True)}
            for label, _, _ in BEFORE_AFTER_RATIOS}


def before_after_table(queries: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(numbers, formatted table) per map: mean us per query and ns per expansion of each planner (each query's
    time the median over the rounds), and the ratios of :data:`BEFORE_AFTER_RATIOS`: in each round the median
    over the rows of each query's time over the other's (:func:`before_after_rounds`; below 1 is faster), and
    the median and interquartile range of those over the rounds (the claim and its spread)."""
    out = []
    spread = before_after_rounds(queries).groupby("map")
    queries = queries.groupby(["map", "row", "planner"], as_index=False).agg(
        us=("us", "median"), expanded=("expanded", "first"), optimal=("optimal", "all"))
    for name, df in queries.groupby("map", sort=True):
        wide = df.pivot(index="row", columns="planner", values="us")
        entry = {"map": name, "rows run": len(wide)}
        for label in ("JPS before", "JPS", "JPS+"):
            d = df[df.planner == label]
            entry[f"{label} us"] = float(d.us.mean())
            entry[f"{label} expanded"] = float(d.expanded.mean())
            entry[f"{label} ns per expansion"] = float(d.us.mean()) * 1e3 / float(d.expanded.mean())
            entry[f"{label} optimal"] = f"{int(d.optimal.sum())}/{len(d)}"
        rounds = spread.get_group(name)
        entry["rounds"] = len(rounds)
        for label, a, b in BEFORE_AFTER_RATIOS:
            q1, entry[f"{label} (median)"], q3, _ = quartiles(rounds[label])
            entry[f"{label} IQR over rounds"] = f"{q1:.2f}-{q3:.2f}"
        out.append(entry)
    summary = pd.DataFrame(out)
    table = summary.copy()
    for col in table.columns:
        if col.endswith(" us"):
            table[col] = table[col].map(lambda v: f"{v:,.1f}" if v < 100 else f"{v:,.0f}")
        elif col.endswith("expanded") or col.endswith("ns per expansion"):
            table[col] = table[col].map(lambda v: f"{v:,.0f}")
        elif col.endswith("(median)"):
            table[col] = table[col].map(lambda v: f"{v:.2f}x")
    return summary, table
