"""The planner's speed beside three peers (the path generation time of Table 1, Section 4; the A* of Section 2).

A benchmark, not a test: it times our grid search on the paper's lot (one query
from the entrance to each slot's route goal, through the planner's one face,
:func:`parking.cspace` + :func:`parking.plan_route`), on the Moving AI sample
maps and on growing synthetic grids, beside pyastar2d (C++), scikit-image's
``MCP_Geometric`` (Cython) and networkx (pure Python), on the same problems and
in one run, and compares with the paper's path generation times (Table 1).

* Timing: :func:`run_timed` (one warm-up call, then ``n_min`` to ``n_max``
  calls within a time budget, the median) and :func:`measure` (a failure is a
  row with an error string, never fatal), under a :class:`Timing` protocol.
* The machine and the library versions: :func:`environment`.
* The planners behind one function each: :func:`ours`, :func:`ours_route`,
  :func:`pyastar4`, :func:`mcp`, :func:`networkx8` (with :func:`grid_graph`).
* Studies: :func:`lot_problem` / :func:`lot_queries` / :func:`lot_summary` /
  :func:`lot_jps` / :func:`paper_comparison` / :func:`lot_peers`;
  :func:`load_movingai` / :func:`movingai_sweep` / :func:`movingai_peers`;
  :func:`scaling_study`; :func:`grid_search_sota` / :func:`sota_table` (beside
  warthog's quoted times) and :func:`planner_at` / :func:`jps_before_after` /
  :func:`before_after_table` (our JPS beside the JPS of an earlier commit);
  :func:`targets`; :func:`record`.
"""

from __future__ import annotations

import datetime
import hashlib
import importlib.metadata
import json
import math
import os
import platform
import statistics
import time
import traceback
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from parking import paths
from parking.grid.astar import plan
from parking.config import MissionConfig, PlannerConfig
from parking.grid.context import heuristic_admissible, heuristic_names, path_length
from parking.grid.movingai import read_map, read_scenarios
from parking.mission.planner import cspace, plan_route, route_goal
from parking.lot.model import Lot
from parking.studies import timing as timing_
from parking.studies.timing import quartiles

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


# --------------------------------------------------------------------------- the planners


def ours(occ, start, goal, heuristic, connectivity, algorithm="astar"):
    """Our grid search, :func:`parking.plan`, on cells."""
    p = plan(occ, start, goal, heuristic=heuristic, connectivity=connectivity, algorithm=algorithm)
    return {"cost": p.cost, "expanded": p.expanded, "found": p.found, "n_cells": len(p.path)}


def ours_route(grid, start, goal, config: PlannerConfig):
    """Our planner's one face, :func:`parking.plan_route` (metres in, search only: no smoothing)."""
    p = plan_route(grid, start, goal, config, smooth=False).cells
    return {"cost": p.cost, "expanded": p.expanded, "found": p.found, "n_cells": len(p.path)}


def pyastar_weights(occ):
    return np.where(np.asarray(occ) != 0, np.inf, 1.0).astype(np.float32)


def pyastar4(weights, start, goal):
    """pyastar2d on the 4-connected unit-cost problem (``allow_diagonal=False``)."""
    import pyastar2d

    path = pyastar2d.astar_path(weights, tuple(start), tuple(goal), allow_diagonal=False)
    if path is None:
        return {"cost": math.inf, "found": False, "n_cells": 0}
    return {"cost": float(len(path) - 1), "found": True, "n_cells": len(path)}


def mcp_costs(occ):
    return np.where(np.asarray(occ) != 0, np.inf, 1.0)


def mcp(costs, start, goal, fully_connected):
    """scikit-image ``MCP_Geometric``, built and run per query (fully connected: cuts corners)."""
    from skimage.graph import MCP_Geometric

    m = MCP_Geometric(costs, fully_connected=fully_connected)
    cumulative, _ = m.find_costs(starts=[tuple(start)], ends=[tuple(goal)], find_all_ends=True)
    cost = float(cumulative[tuple(goal)])
    if not math.isfinite(cost):
        return {"cost": math.inf, "found": False, "n_cells": 0, "path": []}
    path = m.traceback(tuple(goal))
    return {"cost": cost, "found": True, "n_cells": len(path), "path": path}


def grid_graph(occ):
    """networkx graph of the free cells: 8-connected, no corner cutting, weights 1 and sqrt(2).

    Nodes are flat indices r * W + c (integers hash faster than tuples, which
    halves the build time); ``G.graph["width"]`` keeps W.
    """
    import networkx as nx

    free = np.asarray(occ) == 0
    H, W = free.shape
    index = np.arange(H * W).reshape(H, W)
    G = nx.Graph(width=W)
    G.add_nodes_from(index[free].tolist())
    for dr, dc, w in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, SQRT2), (1, -1, SQRT2)):
        c0, c1 = max(0, -dc), W - max(0, dc)
        ok = free[0:H - dr, c0:c1] & free[dr:H, c0 + dc:c1 + dc]
        if dr and dc:  # no corner cutting: both orthogonal neighbours free
            ok &= free[dr:H, c0:c1] & free[0:H - dr, c0 + dc:c1 + dc]
        u = index[0:H - dr, c0:c1][ok]
        v = index[dr:H, c0 + dc:c1 + dc][ok]
        G.add_weighted_edges_from(zip(u.tolist(), v.tolist(), [w] * len(u)), weight="weight")
    return G


def networkx8(G, start, goal):
    """networkx ``astar_path`` with the octile heuristic on :func:`grid_graph`."""
    import networkx as nx

    W = G.graph["width"]

    def octile(a, b):
        dr = abs(a // W - b // W)
        dc = abs(a % W - b % W)
        return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)

    s, g = start[0] * W + start[1], goal[0] * W + goal[1]
    try:
        path = nx.astar_path(G, s, g, heuristic=octile, weight="weight")
    except nx.NetworkXNoPath:
        return {"cost": math.inf, "found": False, "n_cells": 0}
    return {"cost": cost_of_cells([divmod(n, W) for n in path]), "found": True, "n_cells": len(path)}


def networkx_or_error(G, err, start, goal):
    if G is None:
        raise RuntimeError(f"no graph: {err}")
    return networkx8(G, start, goal)


def build_graph(occ):
    """(graph, error text, seconds to build): a failure is recorded, not raised."""
    t0 = time.perf_counter()
    try:
        G, err = grid_graph(occ), ""
    except Exception as exc:  # noqa: BLE001 - recorded, the run carries on
        G, err = None, error_text(exc)
    return G, err, time.perf_counter() - t0


def measure(label, fn, timing: Timing = Timing(), warmup=True, **kw):
    """Run and time fn (see :func:`run_timed`); a failure gives a row with an error string."""
    try:
        out, ns, n = run_timed(fn, timing, warmup=warmup, **kw)
        out = dict(out)
        out.pop("path", None)
        return {"planner": label, "ms": ns / 1e6, "timed_calls": n, "error": "", **out}
    except Exception as exc:  # noqa: BLE001 - recorded, never fatal
        return {"planner": label, "ms": math.nan, "timed_calls": 0, "error": error_text(exc),
                "cost": math.nan, "expanded": math.nan, "found": False, "n_cells": 0}


def warm_up() -> None:
    """Compile (numba) and load every planner once, before any timing."""
    tiny = np.zeros((8, 8), dtype=np.uint8)
    for h in heuristic_names:
        for c in (4, 8):
            ours(tiny, (0, 0), (7, 7), h, c)
    ours(tiny, (0, 0), (7, 7), "diagonal", 8, "jps")
    ours(tiny, (0, 0), (7, 7), "diagonal", 8, "jps_plus")
    pyastar4(pyastar_weights(tiny), (0, 0), (7, 7))
    mcp(mcp_costs(tiny), (0, 0), (7, 7), True)
    networkx8(grid_graph(tiny), (0, 0), (7, 7))


# --------------------------------------------------------------------------- the lot


@dataclass(frozen=True)
class LotQuery:
    slot: int
    way: str
    goal_pose: tuple  # (x, y, heading) in metres
    goal: tuple  # (row, col)


@dataclass(frozen=True, eq=False)
class LotProblem:
    """The lot's configuration space, the start pose and one query per slot (to its route goal)."""

    grid: object  # GridMap
    start_pose: tuple
    start: tuple
    queries: tuple
    inflation_radius_m: float


def lot_problem(lot: Lot, occupied=(), config: MissionConfig = MissionConfig()) -> LotProblem:
    """The 14 queries of the benchmark: entrance to ``route_goal(slot, way)`` for each slot's first way.

    Planned on ``cspace(lot, occupied, config)``, as the mission plans.
    """
    grid = cspace(lot, occupied, config)
    start_pose = lot.start_pose.as_tuple()
    queries = []
    for slot in lot.slots:
        way = slot.ways_of_parking[0]
        goal = route_goal(slot, way, config.manoeuvre).as_tuple()
        queries.append(LotQuery(slot.number, way, goal, grid.cell(goal[:2])))
    return LotProblem(grid, start_pose, grid.cell(start_pose[:2]), tuple(queries),
                      config.planner.inflation_radius_m(config.robot))


def lot_queries(problem: LotProblem, timing: Timing = Timing()) -> pd.DataFrame:
    """Ours on every query, every heuristic, 8 and 4 connectivity, through ``plan_route``."""
    rows = []
    for heuristic in heuristic_names:
        for connectivity in (8, 4):
            config = PlannerConfig(heuristic=heuristic, connectivity=connectivity)
            for q in problem.queries:
                row = measure("ours", lambda: ours_route(problem.grid, problem.start_pose, q.goal_pose, config),
                              timing)
                rows.append({"slot": q.slot, "goal": str(q.goal), "heuristic": heuristic,
                             "connectivity": connectivity, **row})
    df = pd.DataFrame(rows)
    df["ns_per_expanded"] = df["ms"] * 1e6 / df["expanded"]
    # The optimal cost of each query and connectivity: the zero heuristic (Dijkstra).
    optimal = df[df.heuristic == "zero"].set_index(["connectivity", "slot"])["cost"]
    df["optimal_cost"] = [optimal.get((c, s), math.nan) for c, s in zip(df.connectivity, df.slot)]
    df["optimal"] = [agree(a, b) for a, b in zip(df.cost, df.optimal_cost)]
    return df


def _summarise(df):
    ok = df[df.error == ""]
    return pd.Series({
        "queries": len(df),
        "errors": int((df.error != "").sum()),
        "median ms": ok.ms.median(),
        "min ms": ok.ms.min(),
        "max ms": ok.ms.max(),
        "sum ms (14 queries)": ok.ms.sum(),
        "median expanded": ok.expanded.median(),
        "ns per expanded node": ok.ms.sum() * 1e6 / ok.expanded.sum(),
        "total path cost": ok.cost.sum(),
        "optimal paths": f"{int(ok.optimal.sum())}/{len(df)}",
        "admissible": heuristic_admissible(df.heuristic.iloc[0], int(df.connectivity.iloc[0])),
    })


def lot_summary(lot_ours: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(numbers, formatted table) per heuristic and connectivity."""
    summary = (lot_ours.groupby(["heuristic", "connectivity"], sort=False)[lot_ours.columns.tolist()]
               .apply(_summarise).reset_index())
    table = summary.copy()
    for col in ("median ms", "min ms", "max ms", "sum ms (14 queries)"):
        table[col] = table[col].map(lambda v: f"{v:.3f}")
    table["median expanded"] = table["median expanded"].map(lambda v: f"{v:.0f}")
    table["ns per expanded node"] = table["ns per expanded node"].map(lambda v: f"{v:.0f}")
    table["total path cost"] = table["total path cost"].map(lambda v: f"{v:.2f}")
    return summary, table


def _paired_ns(fa, fb, pairs: int):
    """(last result of fa, last of fb, ns of fa's calls, ns of fb's calls): the two called in turn, ``pairs``
    times each, after one untimed call of each, so that both see the same load (their ratio pairs them)."""
    ra, rb = fa(), fb()
    ta, tb = [], []
    for _ in range(pairs):
        t0 = time.perf_counter_ns()
        ra = fa()
        t1 = time.perf_counter_ns()
        rb = fb()
        t2 = time.perf_counter_ns()
        ta.append(t1 - t0)
        tb.append(t2 - t1)
    return ra, rb, np.array(ta, dtype=float), np.array(tb, dtype=float)


def lot_jps(problem: LotProblem, lot_ours: pd.DataFrame, timing: Timing = Timing()):
    """(JPS rows, table of A* beside JPS per slot): diagonal heuristic, 8 connectivity.

    A* and JPS are called in turn on each query, ``timing.repeats`` pairs after one warm-up call of each;
    ``ms`` and ``astar_ms`` are the medians, and the speed-up is the median of the pairs' A* / JPS ratios,
    with its quartiles (``speedup_q1``, ``speedup_q3``): the spread a timing claim needs
    (:mod:`parking.studies.timing`). ``lot_ours`` gives A*'s cost, which JPS must equal.
    """
    astar = PlannerConfig(heuristic="diagonal", connectivity=8)
    config = PlannerConfig(heuristic="diagonal", connectivity=8, algorithm="jps")
    rows = []
    for q in problem.queries:
        try:
            ra, rj, ta, tj = _paired_ns(lambda: ours_route(problem.grid, problem.start_pose, q.goal_pose, astar),
                                        lambda: ours_route(problem.grid, problem.start_pose, q.goal_pose, config),
                                        timing.repeats)
            q1, med, q3, n = quartiles(ta / tj)
            rows.append({"slot": q.slot, "goal": str(q.goal), "planner": "ours JPS", "ms": float(np.median(tj)) / 1e6,
                         "astar_ms": float(np.median(ta)) / 1e6, "timed_calls": n, "error": "",
                         "speedup": med, "speedup_q1": q1, "speedup_q3": q3, "astar_expanded": ra["expanded"],
                         **{k: v for k, v in rj.items() if k != "path"}})
        except Exception as exc:  # noqa: BLE001 - recorded, never fatal
            rows.append({"slot": q.slot, "goal": str(q.goal), "planner": "ours JPS", "ms": math.nan,
                         "astar_ms": math.nan, "timed_calls": 0, "error": error_text(exc), "speedup": math.nan,
                         "speedup_q1": math.nan, "speedup_q3": math.nan, "astar_expanded": math.nan,
                         "cost": math.nan, "expanded": math.nan, "found": False, "n_cells": 0})
    jps = pd.DataFrame(rows)
    a8 = lot_ours[(lot_ours.heuristic == "diagonal") & (lot_ours.connectivity == 8)].set_index("slot")
    table = pd.DataFrame({
        "slot": jps.slot,
        "A* ms": jps.astar_ms.map("{:.3f}".format),
        "JPS ms": jps.ms.map("{:.3f}".format),
        "speed-up (A* / JPS)": jps.speedup.map("{:.1f}".format),
        "speed-up IQR": [f"{a:.1f}-{b:.1f}" for a, b in zip(jps.speedup_q1, jps.speedup_q3)],
        "A* expanded cells": [f"{a8.loc[s, 'expanded']:.0f}" for s in jps.slot],
        "JPS expanded jump points": jps.expanded.map("{:.0f}".format),
        "same cost": [agree(c, a8.loc[s, "cost"]) for s, c in zip(jps.slot, jps.cost)],
        "error": jps.error,
    })
    return jps, table


def paper_comparison(table1: pd.DataFrame, summary: pd.DataFrame, ours_jps_ms: float):
    """(numbers, table): the paper's PGT (Table 1, minutes) beside our median search time on the lot."""
    pgt_ms = table1.pgt_min.to_numpy() * 60_000.0
    diag8 = summary[(summary.heuristic == "diagonal") & (summary.connectivity == 8)].iloc[0]
    ours_ms = float(diag8["median ms"])
    paper = {
        "pgt_min_median": float(np.median(table1.pgt_min)), "pgt_min_min": float(table1.pgt_min.min()),
        "pgt_min_max": float(table1.pgt_min.max()),
        "pgt_ms_median": float(np.median(pgt_ms)), "pgt_ms_min": float(pgt_ms.min()), "pgt_ms_max": float(pgt_ms.max()),
        "ours_diagonal8_median_ms": ours_ms,
        "ours_diagonal8_max_ms": float(diag8["max ms"]),
    }
    paper["ratio_median"] = paper["pgt_ms_median"] / ours_ms
    paper["ratio_min"] = paper["pgt_ms_min"] / ours_ms
    paper["ratio_max"] = paper["pgt_ms_max"] / ours_ms
    paper["ratio_fastest_paper_to_slowest_ours"] = paper["pgt_ms_min"] / paper["ours_diagonal8_max_ms"]
    paper["ours_jps_median_ms"] = ours_jps_ms
    paper["ratio_median_jps"] = paper["pgt_ms_median"] / ours_jps_ms
    table = pd.DataFrame([
        ("paper PGT, median of Table 1", f"{paper['pgt_min_median']:.3f} min = {paper['pgt_ms_median']:.0f} ms"),
        ("paper PGT, min and max", f"{paper['pgt_min_min']:.2f} to {paper['pgt_min_max']:.2f} min"),
        ("ours, diagonal / 8, median per query", f"{ours_ms:.3f} ms"),
        ("ours, diagonal / 8, slowest query", f"{paper['ours_diagonal8_max_ms']:.3f} ms"),
        ("paper median / ours median", f"{paper['ratio_median']:,.0f}"),
        ("paper min / ours median ... paper max / ours median",
         f"{paper['ratio_min']:,.0f} ... {paper['ratio_max']:,.0f}"),
        ("paper fastest / ours slowest", f"{paper['ratio_fastest_paper_to_slowest_ours']:,.0f}"),
        ("ours, jump point search (diagonal / 8), median per query", f"{ours_jps_ms:.3f} ms"),
        ("paper median / ours JPS median", f"{paper['ratio_median_jps']:,.0f}"),
    ], columns=["quantity", "value"])
    return paper, table


_OURS_REF = {4: ("manhattan", 4), 8: ("diagonal", 8)}


def lot_peers(problem: LotProblem, lot_ours: pd.DataFrame, ours_jps_ms: float, timing: Timing = Timing()) -> dict:
    """The peers on the lot's queries beside ours on the same problem.

    Returns {"queries", "summary", "table", "per_slot", "graph_build_s", "graph"}: ours with Manhattan / 4
    beside the 4-connected peers, diagonal / 8 beside the 8-connected ones.
    """
    occ = problem.grid.occupancy
    start = problem.start
    weights, costs = pyastar_weights(occ), mcp_costs(occ)
    G, G_error, graph_s = build_graph(occ)
    rows = []
    for q in problem.queries:
        goal = q.goal
        cases = [
            (PYASTAR, 4, lambda: pyastar4(weights, start, goal), True, {}),
            (MCP8, 8, lambda: mcp(costs, start, goal, True), False, {}),
            (MCP4, 4, lambda: mcp(costs, start, goal, False), False, {}),
            (NETWORKX, 8, lambda: networkx_or_error(G, G_error, start, goal), False,
             {"n_max": 3, "n_min": 1, "budget_s": 1.0}),
        ]
        for label, connectivity, fn, warm, kw in cases:
            row = measure(label, fn, timing, warmup=warm, **kw)
            if label == MCP8:
                try:
                    row["corner_cuts"] = corner_cuts(occ, mcp(costs, start, goal, True)["path"])
                except Exception as exc:  # noqa: BLE001
                    row["corner_cuts"] = math.nan
                    row["error"] = row["error"] or error_text(exc)
            rows.append({"slot": q.slot, "goal": str(goal), "connectivity": connectivity, **row})
    peers = pd.DataFrame(rows)
    ours_by = lot_ours.set_index(["heuristic", "connectivity", "slot"])
    peers["ours_ms"] = [ours_by.loc[(*_OURS_REF[c], s), "ms"] for c, s in zip(peers.connectivity, peers.slot)]
    peers["ours_cost"] = [ours_by.loc[(*_OURS_REF[c], s), "cost"] for c, s in zip(peers.connectivity, peers.slot)]
    peers["cost_difference"] = peers.cost - peers.ours_cost
    peers["same_cost"] = [agree(a, b) for a, b in zip(peers.cost, peers.ours_cost)]

    def peer_summary(df):
        ok = df[(df.error == "") & np.isfinite(df.ours_ms)]  # both ran
        c = int(df.connectivity.iloc[0])
        h, _ = _OURS_REF[c]
        return pd.Series({
            "problem": f"{c}-connected",
            "ours as": f"{h} / {c}",
            "errors": int((df.error != "").sum()),
            "peer median ms": ok.ms.median(),
            "ours median ms": ok.ours_ms.median(),
            "median ratio (peer / ours)": median_ratio(ok.ms, ok.ours_ms),
            "sum ratio (peer / ours)": ok.ms.sum() / ok.ours_ms.sum(),
            "same cost": f"{int(ok.same_cost.sum())}/{len(df)}",
            "cost difference (peer - ours), min to max": value_range(ok.cost_difference, "{:.4f}"),
            "median ratio (peer / ours JPS)": ok.ms.median() / ours_jps_ms if c == 8 else math.nan,
        })

    summary = peers.groupby("planner", sort=False)[peers.columns.tolist()].apply(peer_summary).reset_index()
    table = summary.copy()
    for col in ("peer median ms", "ours median ms"):
        table[col] = table[col].map(lambda v: f"{v:.3f}")
    for col in ("median ratio (peer / ours)", "sum ratio (peer / ours)", "median ratio (peer / ours JPS)"):
        table[col] = table[col].map(lambda v: "" if not math.isfinite(v) else f"{v:.2f}")
    per_slot = []
    for q in problem.queries:
        o8 = ours_by.loc[("diagonal", 8, q.slot)]
        o4 = ours_by.loc[("manhattan", 4, q.slot)]
        peer = peers[peers.slot == q.slot].set_index("planner")
        per_slot.append({
            "slot": q.slot, "goal (row, col)": str(q.goal),
            "ours diagonal/8 ms": f"{o8.ms:.3f}", "expanded": f"{o8.expanded:.0f}", "cost": f"{o8.cost:.2f}",
            "networkx ms": f"{peer.loc[NETWORKX, 'ms']:.1f}",
            "MCP (8) ms": f"{peer.loc[MCP8, 'ms']:.1f}",
            "MCP (8) cost": f"{peer.loc[MCP8, 'cost']:.2f}",
            "ours manhattan/4 ms": f"{o4.ms:.3f}",
            "pyastar2d ms": f"{peer.loc[PYASTAR, 'ms']:.3f}",
            "cost (4)": f"{o4.cost:.0f}",
        })
    return {"queries": peers, "summary": summary, "table": table, "per_slot": pd.DataFrame(per_slot),
            "graph_build_s": graph_s, "graph_nodes": G.number_of_nodes() if G is not None else 0}


# --------------------------------------------------------------------------- Moving AI


def load_movingai(root=paths.MOVINGAI):
    """(maps {name: occupancy}, scenarios {name: [BenchmarkQuery]}, load errors {name: text}), sorted by name."""
    names = sorted(p.name[: -len(".map")] for p in root.glob("*.map"))
    maps, scenarios, errors = {}, {}, {}
    for name in names:
        try:
            maps[name] = read_map(root / f"{name}.map")
            scenarios[name] = read_scenarios(root / f"{name}.map.scen")
        except Exception as exc:  # noqa: BLE001 - recorded
            errors[name] = error_text(exc)
    return maps, scenarios, errors


def movingai_rows(scenarios, run_all: bool, row_step: int):
    """The rows the sweep runs: all of them, or every ``row_step``-th of each file."""
    if isinstance(row_step, bool) or not isinstance(row_step, int) or row_step < 1:
        raise ValueError(f"row_step must be an integer >= 1, got {row_step!r}")
    return scenarios if run_all else scenarios[::row_step]


def movingai_sweep(maps, scenarios, run_all: bool = True, row_step: int = 10) -> dict:
    """Every (or every k-th) scenario row with ours, A*, JPS and JPS+ (diagonal, 8), against the optimal lengths.

    One timed call per row and algorithm. Returns {"sweep", "mismatches", "sweep_s", "summary", "table"}.
    """
    rows, mismatches = [], []
    t_start = time.perf_counter()
    for name, occ in maps.items():
        for index, sc in enumerate(movingai_rows(scenarios[name], run_all, row_step)):
            try:
                t0 = time.perf_counter_ns()
                p = plan(occ, sc.start, sc.goal, heuristic="diagonal", connectivity=8)
                ns = time.perf_counter_ns() - t0
                ok = within(p.cost, sc.optimal_length)
                t0 = time.perf_counter_ns()
                pj = plan(occ, sc.start, sc.goal, heuristic="diagonal", connectivity=8, algorithm="jps")
                ns_jps = time.perf_counter_ns() - t0
                ok_jps = within(pj.cost, sc.optimal_length)
                t0 = time.perf_counter_ns()
                pp = plan(occ, sc.start, sc.goal, heuristic="diagonal", connectivity=8, algorithm="jps_plus")
                ns_plus = time.perf_counter_ns() - t0
                ok_plus = within(pp.cost, sc.optimal_length)
                rows.append((name, ns, p.expanded, ok, ns_jps, pj.expanded, ok_jps, ns_plus, ok_plus))
                if not (ok and ok_jps and ok_plus):
                    mismatches.append({"map": name, "row": index, "start": str(sc.start), "goal": str(sc.goal),
                                       "optimal_length": sc.optimal_length, "ours": p.cost, "ours JPS": pj.cost,
                                       "ours JPS+": pp.cost, "error": ""})
            except Exception as exc:  # noqa: BLE001 - recorded
                rows.append((name, math.nan, 0, False, math.nan, 0, False, math.nan, False))
                mismatches.append({"map": name, "row": index, "start": str(sc.start), "goal": str(sc.goal),
                                   "optimal_length": sc.optimal_length, "ours": math.nan, "ours JPS": math.nan,
                                   "ours JPS+": math.nan, "error": error_text(exc)})
    sweep_s = time.perf_counter() - t_start
    sweep = pd.DataFrame(rows, columns=["map", "ns", "expanded", "match", "ns_jps", "expanded_jps", "match_jps",
                                        "ns_jps_plus", "match_jps_plus"])
    mismatch_table = pd.DataFrame(mismatches, columns=["map", "row", "start", "goal", "optimal_length", "ours",
                                                       "ours JPS", "ours JPS+", "error"])

    def sweep_summary(df):
        name = df["map"].iloc[0]
        return pd.Series({
            "size (h x w)": "{} x {}".format(*maps[name].shape),
            "rows in file": len(scenarios[name]),
            "rows run": len(df),
            "match optimal": f"{int(df.match.sum())}/{len(df)}",
            "median ms": df.ns.median() / 1e6,
            "max ms": df.ns.max() / 1e6,
            "median expanded": df.expanded.median(),
            "ns per expanded node": df.ns.sum() / df.expanded.sum(),
            "total s": df.ns.sum() / 1e9,
            "JPS match optimal": f"{int(df.match_jps.sum())}/{len(df)}",
            "JPS median ms": df.ns_jps.median() / 1e6,
            "JPS median expanded": df.expanded_jps.median(),
            "JPS total s": df.ns_jps.sum() / 1e9,
            "JPS+ match optimal": f"{int(df.match_jps_plus.sum())}/{len(df)}",
            "JPS+ median ms": df.ns_jps_plus.median() / 1e6,
            "JPS+ total s": df.ns_jps_plus.sum() / 1e9,
        })

    summary = sweep.groupby("map", sort=True)[sweep.columns.tolist()].apply(sweep_summary).reset_index()
    table = summary.copy()
    for col, fmt in (("median ms", "{:.3f}"), ("max ms", "{:.1f}"), ("median expanded", "{:.0f}"),
                     ("ns per expanded node", "{:.0f}"), ("total s", "{:.1f}"), ("JPS median ms", "{:.3f}"),
                     ("JPS median expanded", "{:.0f}"), ("JPS total s", "{:.1f}"), ("JPS+ median ms", "{:.3f}"), ("JPS+ total s", "{:.1f}")):
        table[col] = table[col].map(fmt.format)
    return {"sweep": sweep, "mismatches": mismatch_table, "sweep_s": sweep_s, "summary": summary, "table": table}


def subsample(items, n):
    """Indices of every k-th item, k = len // n, at most n of them (spans the whole list)."""
    step = max(1, len(items) // max(1, n))
    return list(range(0, len(items), step))[:n]


def reference(planner):
    """Which of our planners a peer is compared with."""
    return OURS_4 if planner == PYASTAR else OURS_8


def movingai_peers(maps, scenarios, rows_per_map: int, networkx_rows: int, timing: Timing = Timing()) -> dict:
    """Ours and the peers side by side, query by query, on a subsample of each map's rows.

    Returns {"queries", "summary", "table", "graph_build_s"}.
    """
    rows, graph_s = [], {}
    fast = {"budget_s": timing.peer_seconds_per_case}
    for name, occ in maps.items():
        weights, costs = pyastar_weights(occ), mcp_costs(occ)
        picked = subsample(scenarios[name], rows_per_map)
        spread = np.linspace(0, len(picked) - 1, min(networkx_rows, len(picked))).round().astype(int)
        nx_picked = {picked[i] for i in np.unique(spread)}
        G, G_error, graph_s[name] = build_graph(occ) if nx_picked else (None, "", 0.0)
        for index in picked:
            sc = scenarios[name][index]
            cases = [
                (OURS_8, lambda: ours(occ, sc.start, sc.goal, "diagonal", 8), True, fast),
                (OURS_JPS, lambda: ours(occ, sc.start, sc.goal, "diagonal", 8, "jps"), True, fast),
                (OURS_4, lambda: ours(occ, sc.start, sc.goal, "manhattan", 4), True, fast),
                (PYASTAR, lambda: pyastar4(weights, sc.start, sc.goal), True, fast),
                (MCP8, lambda: mcp(costs, sc.start, sc.goal, True), False,
                 {"n_max": 3, "n_min": 1, "budget_s": timing.peer_seconds_per_case}),
            ]
            if index in nx_picked:
                cases.append((NETWORKX, lambda: networkx_or_error(G, G_error, sc.start, sc.goal), False,
                              {"n_max": 1, "n_min": 1}))
            for label, fn, warm, kw in cases:
                row = measure(label, fn, timing, warmup=warm, **kw)
                rows.append({"map": name, "row": index, "optimal_length": sc.optimal_length, **row})
        del G
    cmp = pd.DataFrame(rows)
    by_query = cmp.set_index(["map", "row", "planner"])
    out = []
    for (name, planner), df in cmp.groupby(["map", "planner"], sort=False):
        ok = df[df.error == ""]
        ref = reference(planner)
        ref_rows = by_query.loc[[(name, r, ref) for r in ok.row]]
        ref_ok = ref_rows.error.to_numpy() == ""
        entry = {"map": name, "planner": planner, "rows": len(df), "errors": int((df.error != "").sum()),
                 "median ms": ok.ms.median()}
        if planner.startswith("ours"):
            if planner in (OURS_8, OURS_JPS):
                good = [within(c, L) for c, L in zip(ok.cost, ok.optimal_length)]
                entry["cost check"] = f"{sum(good)}/{len(df)} match optimal"
            else:
                entry["cost check"] = "4-connected (no published optimum)"
            entry["ours median ms (same rows)"] = ok.ms.median()
            entry["ratio (peer / ours)"] = 1.0
        else:
            # Ratio on the rows where both ran.
            entry["ours median ms (same rows)"] = ref_rows.ms[ref_ok].median()
            entry["ratio (peer / ours)"] = median_ratio(ok.ms[ref_ok], ref_rows.ms[ref_ok])
            diff = ok.cost.to_numpy(dtype=float) - ref_rows.cost.to_numpy(dtype=float)
            same = int(sum(agree(a, b) for a, b in zip(ok.cost, ref_rows.cost)))
            entry["cost check"] = (f"{same}/{len(df)} equal to {ref}"
                                   + (f"; peer - ours {value_range(diff)}" if same < len(df) else ""))
        out.append(entry)
    summary = pd.DataFrame(out)
    table = summary.copy()
    for col in ("median ms", "ours median ms (same rows)"):
        table[col] = table[col].map(lambda v: f"{v:.3f}")
    table["ratio (peer / ours)"] = table["ratio (peer / ours)"].map(lambda v: f"{v:.2f}")
    return {"queries": cmp, "summary": summary, "table": table, "graph_build_s": graph_s}


# --------------------------------------------------------------------------- scaling


def scaling_grid(n: int, obstacle_fraction: float, seed: int) -> np.ndarray:
    """An n x n grid, each cell blocked with probability ``obstacle_fraction`` (rng seeded by [seed, n]),
    the 3 x 3 corners cleared."""
    if not 0.0 <= obstacle_fraction < 1.0:
        raise ValueError(f"obstacle_fraction must be in [0, 1), got {obstacle_fraction!r}")
    rng = np.random.default_rng([seed, n])
    occ = (rng.random((n, n)) < obstacle_fraction).astype(np.uint8)
    occ[:3, :3] = 0
    occ[-3:, -3:] = 0
    return occ


def scaling_study(sizes, networkx_sizes, obstacle_fraction: float, seed: int, repeats: int,
                  timing: Timing = Timing()):
    """(raw rows, formatted table): one corner-to-corner query per grid size, each planner ``repeats`` calls."""
    rows = []
    for n in sizes:
        occ = scaling_grid(n, obstacle_fraction, seed)
        start, goal = (0, 0), (n - 1, n - 1)
        weights = pyastar_weights(occ)
        cases = [
            (OURS_8, lambda: ours(occ, start, goal, "diagonal", 8), True),
            (OURS_JPS, lambda: ours(occ, start, goal, "diagonal", 8, "jps"), True),
            (OURS_4, lambda: ours(occ, start, goal, "manhattan", 4), True),
            (PYASTAR, lambda: pyastar4(weights, start, goal), True),
        ]
        G = None
        if n in networkx_sizes:
            G, G_error, _ = build_graph(occ)
            cases.append((NETWORKX, lambda: networkx_or_error(G, G_error, start, goal), False))
        for label, fn, warm in cases:
            row = measure(label, fn, timing, warmup=warm, n_max=repeats, n_min=repeats)
            rows.append({"size": n, "cells": n * n, **row})
        del G, weights
    scaling = pd.DataFrame(rows)
    if "expanded" in scaling:
        scaling["ns_per_expanded"] = scaling.ms * 1e6 / scaling.expanded
    # Cost agreement at each size: pyastar2d vs ours (manhattan, 4), networkx vs ours (diagonal, 8).
    ref_cost = scaling.set_index(["size", "planner"]).cost
    scaling["ours cost"] = [ref_cost.get((n, reference(p)), math.nan) if not p.startswith("ours") else c
                            for n, p, c in zip(scaling["size"], scaling.planner, scaling.cost)]
    scaling["same cost as ours"] = [agree(a, b) for a, b in zip(scaling.cost, scaling["ours cost"])]
    table = scaling[["size", "cells", "planner", "ms", "timed_calls", "expanded", "ns_per_expanded", "cost",
                     "same cost as ours", "error"]].copy()
    table["ms"] = table.ms.map(lambda v: f"{v:.2f}")
    table["expanded"] = table.expanded.map(lambda v: "" if pd.isna(v) else f"{v:.0f}")
    table["ns_per_expanded"] = table.ns_per_expanded.map(lambda v: "" if pd.isna(v) else f"{v:.0f}")
    table["cost"] = table.cost.map(lambda v: f"{v:.2f}")
    table = table.rename(columns={"ms": "median ms", "ns_per_expanded": "ns per expanded node",
                                  "timed_calls": "timed calls"})
    return scaling, table


# --------------------------------------------------------------------------- targets and record


def _row_of(df, **match):
    sel = np.ones(len(df), dtype=bool)
    for k, v in match.items():
        sel &= (df[k] == v).to_numpy()
    return df[sel].iloc[0] if sel.any() else None


def _all_of(fraction: str) -> bool:
    a, b = fraction.split("/")
    return a == b


def _judged(comparison, fmt: str, unit: str = "") -> tuple[str, str]:
    """(what was measured, the verdict) of a timing target: the sample's median with its quartiles and size,
    judged by the rule of :mod:`parking.studies.timing` (three spreads), not by the median alone."""
    c = comparison
    if not c.n:
        return "n/a (not measured)", "too few samples"
    return (f"{fmt.format(c.median)}{unit} (IQR {fmt.format(c.q1)}-{fmt.format(c.q3)}{unit}, n = {c.n})",
            c.verdict)


def targets(lot_ours: pd.DataFrame, lot_jps: pd.DataFrame, lot_peer_queries: pd.DataFrame,
            sweep: pd.DataFrame, n_in_files: int, movingai_cmp: pd.DataFrame, scaling: pd.DataFrame,
            notebook_s: float) -> pd.DataFrame:
    """The benchmark's targets, what this run measured, and whether each was met.

    A speed target is a timing claim: it is judged on its sample (the lot's 14 queries, the rows of a map,
    the sizes of the scaling grids), with the verdict of :func:`parking.studies.timing.sample` (*holds*,
    *within the spread*, *contradicted*), never on a median alone; ratios are judged on a logarithmic
    scale. The cost and row checks are deterministic: *yes* or *no*.
    """
    out = []

    def timed(target, values, op, bound, fmt, unit="", log=False):
        out.append((target, *_judged(timing_.sample(values, op, bound, target, log=log), fmt, unit)))

    a8 = lot_ours[(lot_ours.heuristic == "diagonal") & (lot_ours.connectivity == 8) & (lot_ours.error == "")]
    jps = lot_jps[lot_jps.error == ""]
    timed("lot: ours, plain A* (diagonal, 8), median per query under 2 ms", a8.ms, "<", 2.0, "{:.3f}", " ms")
    timed("lot: ours, jump point search (diagonal, 8), median per query under 2 ms", jps.ms, "<", 2.0, "{:.3f}",
          " ms")
    q = lot_peer_queries[lot_peer_queries.error == ""]
    py = q[q.planner == PYASTAR]
    if len(py):
        timed("lot: ours (manhattan, 4) at least as fast as pyastar2d (per-query ratio pyastar2d / ours > 1)",
              py.ms / py.ours_ms, ">", 1.0, "{:.2f}", log=True)
        out.append(("lot: pyastar2d cost equals ours (manhattan, 4)", f"{int(py.same_cost.sum())}/{len(py)}",
                    "yes" if py.same_cost.all() and len(py) == len(lot_peer_queries[lot_peer_queries.planner == PYASTAR]) else "no"))
    nx = q[q.planner == NETWORKX]
    if len(nx):
        timed("lot: ours, plain A* (diagonal, 8), at least 100x faster than networkx (per-query ratio)",
              nx.ms / nx.ours_ms, ">", 100.0, "{:.0f}", "x", log=True)
        jps_ms = jps.set_index("slot").ms
        timed("lot: ours, jump point search (diagonal, 8), at least 100x faster than networkx (per-query ratio)",
              nx.ms.to_numpy() / jps_ms.reindex(nx.slot).to_numpy(), ">", 100.0, "{:.0f}", "x", log=True)
        out.append(("lot: networkx cost equals ours (diagonal, 8)", f"{int(nx.same_cost.sum())}/{len(nx)}",
                    "yes" if nx.same_cost.all() and len(nx) == len(lot_peer_queries[lot_peer_queries.planner == NETWORKX]) else "no"))
    n_rows, n_match, n_match_jps = len(sweep), int(sweep.match.sum()), int(sweep.match_jps.sum())
    out.append(("Moving AI: every scenario row run, and all match the optimal length (A*)",
                f"{n_match}/{n_rows} match; {n_rows}/{n_in_files} rows run",
                "yes" if n_match == n_rows == n_in_files else "no"))
    out.append(("Moving AI: every scenario row run, and all match the optimal length (JPS)",
                f"{n_match_jps}/{n_rows} match; {n_rows}/{n_in_files} rows run",
                "yes" if n_match_jps == n_rows == n_in_files else "no"))
    ok = movingai_cmp[movingai_cmp.error == ""]

    def per_row(peer: str, ours: str) -> pd.DataFrame:
        both = ok[ok.planner == peer].merge(ok[ok.planner == ours], on=["map", "row"], suffixes=("_peer", "_ours"))
        return both.assign(ratio=both.ms_peer / both.ms_ours)

    for peer, ours, bound, words, fmt, unit in (
            (PYASTAR, OURS_4, 1.0, "ours (manhattan, 4) at least as fast as pyastar2d", "{:.2f}", ""),
            (NETWORKX, OURS_8, 100.0, "ours, plain A* (diagonal, 8), at least 100x faster than networkx", "{:.0f}", "x"),
            (NETWORKX, OURS_JPS, 100.0, "ours, jump point search (diagonal, 8), at least 100x faster than networkx",
             "{:.0f}", "x")):
        rows = per_row(peer, ours)
        if not len(rows):
            continue
        judged = {m: timing_.sample(g.ratio, ">", bound, m, log=True) for m, g in rows.groupby("map")}
        verdicts = [c.verdict for c in judged.values()]
        held = sum(v == "holds" for v in verdicts)
        medians = [c.median for c in judged.values()]
        out.append((f"Moving AI subsample: {words}, every map (per-row ratio per map)",
                    f"holds on {held}/{len(judged)} maps; medians {fmt.format(min(medians))}{unit} to "
                    f"{fmt.format(max(medians))}{unit}", timing_.overall(verdicts)))
    py_sc = scaling[(scaling.planner == PYASTAR) & (scaling.error == "")]
    if len(py_sc):
        ours_sc = scaling[(scaling.planner == OURS_4)].set_index("size").ms
        ratios = py_sc.set_index("size").ms / ours_sc.reindex(py_sc["size"])
        timed("scaling: ours (manhattan, 4) at least as fast as pyastar2d (ratio per grid size)", ratios, ">", 1.0,
              "{:.2f}", log=True)
    # A budget for this notebook's own running time in `make reproduce`: one value, so reported, not judged.
    out.append(("whole notebook within about 6 minutes (up to this cell)", f"{notebook_s:.0f} s",
                "one value: not judged"))
    return pd.DataFrame(out, columns=["target", "measured", "met"])


def records(df: pd.DataFrame) -> list:
    return json.loads(df.to_json(orient="records"))


def record(**parts) -> str:
    """The JSON record of a run: DataFrames become lists of rows, the rest is kept as is."""
    def convert(value):
        if isinstance(value, pd.DataFrame):
            return records(value)
        if isinstance(value, dict):
            return {k: convert(v) for k, v in value.items()}
        if isinstance(value, Timing):
            return asdict(value)
        return value
    return json.dumps({k: convert(v) for k, v in parts.items()}, indent=1, default=str)


# --------------------------------------------------------------------------- figures


def plot_lot_heuristics(lot_ours: pd.DataFrame):
    """Time per query on the lot per heuristic, one dot per slot, a bar at the median (8 and 4 connectivity)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ax, connectivity in zip(axes, (8, 4)):
        sub = lot_ours[(lot_ours.connectivity == connectivity) & (lot_ours.error == "")]
        data = [sub[sub.heuristic == h].ms.to_numpy() for h in heuristic_names]
        for i, d in enumerate(data):
            ax.plot(np.full(len(d), i) + np.linspace(-0.15, 0.15, len(d)), d, "o", ms=4, alpha=0.7)
            ax.hlines(np.median(d) if len(d) else np.nan, i - 0.3, i + 0.3, color="black")
        ax.set_xticks(range(len(heuristic_names)), heuristic_names, rotation=20)
        ax.set_yscale("log")
        ax.set_ylabel("ms per query (median of repeats)")
        ax.set_title(f"Lot, {connectivity}-connected: {len(data[0])} queries (bar = median)")
        ax.grid(True, which="both", axis="y", alpha=0.3)
    return fig


def plot_movingai(summary: pd.DataFrame, names):
    """Median time per query per map and planner (log scale)."""
    import matplotlib.pyplot as plt

    planners = [OURS_8, OURS_JPS, OURS_4, PYASTAR, MCP8, NETWORKX]
    fig, ax = plt.subplots(figsize=(10, 4.2))
    width = 0.135
    names = list(names)
    for i, planner in enumerate(planners):
        vals = []
        for n in names:
            sel = (summary["map"] == n) & (summary.planner == planner)
            vals.append(summary.loc[sel, "median ms"].squeeze() if sel.any() else np.nan)
        ax.bar(np.arange(len(names)) + (i - 2.5) * width, np.asarray(vals, dtype=float), width, label=planner)
    ax.set_xticks(range(len(names)), names)
    ax.set_yscale("log")
    ax.set_ylabel("median ms per query")
    ax.set_title("Moving AI maps, subsample of rows (networkx: fewer rows)")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(True, which="both", axis="y", alpha=0.3)
    return fig


def plot_scaling(scaling: pd.DataFrame, obstacle_fraction: float):
    """Time per query against grid cells (log-log, slope-1 line) and our time per expanded node."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    markers = {OURS_8: "o-", OURS_JPS: "D-", OURS_4: "s-", PYASTAR: "^--", NETWORKX: "x:"}
    ok = scaling[scaling.error == ""]
    for planner, style in markers.items():
        sub = ok[ok.planner == planner]
        if len(sub):
            axes[0].plot(sub.cells, sub.ms, style, label=planner)
        if planner.startswith("ours") and len(sub):
            axes[1].plot(sub.cells, sub.ns_per_expanded, style, label=planner)
    cells = np.array(sorted(set(ok.cells)), dtype=float)
    ref_ms = ok[(ok.planner == OURS_8)].ms
    if len(cells) and len(ref_ms):
        axes[0].plot(cells, ref_ms.iloc[0] * cells / cells[0], color="grey", lw=0.8, label="slope 1 (linear in cells)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("grid cells")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_yscale("log")
    axes[1].set_ylim(bottom=0)
    axes[0].set_ylabel("ms per query (median)")
    axes[0].set_title(f"Corner to corner, {obstacle_fraction:.0%} random obstacles")
    axes[1].set_ylabel("ns per expanded node")
    axes[1].set_title("Ours: time per expanded node")
    return fig


# --------------------------------------------------------------------------- grid search at the state of the art

#: warthog (ShortestPathLab, C++, MIT; https://github.com/ShortestPathLab/warthog) as quoted in the project's
#: issue 14: mean microseconds per query over every scenario row of each map, warthog's own timer, 8-connected
#: without corner cutting, "measured on this kind of machine" (a shared 2-core x86-64 virtual machine) on
#: 2026-12-14. warthog is not on the package registries, so it is not run here. "ours before" are the issue's
#: figures for our planner before the search context (parking.plan on every 7th row, from the second).
WARTHOG_DATE = "2026-12-14"
WARTHOG_MACHINE = "this kind of machine (shared 2-core x86-64 virtual machine), warthog's own timer, all rows"
WARTHOG = pd.DataFrame([
    ("8room_000", 5807.0, 720.0, 5984.0, 872.0),
    ("AR0011SR", 1500.0, 10.9, 2155.0, 173.0),
    ("den602d", 2176.0, 94.0, 2840.0, 276.0),
    ("maze512-4-0", 15320.0, 519.0, 14877.0, 989.0),
    ("random512-10-0", 1742.0, 1054.0, 2049.0, 1514.0),
    ("random512-30-0", 5295.0, 2704.0, 4598.0, 3325.0),
], columns=["map", "warthog A* us", "warthog JPS us", "ours before A* us", "ours before JPS us"])
#: The issue's trivial query before the context (neighbouring cells on an empty 512 x 512 grid).
TRIVIAL_BEFORE_US = {"astar": 129.0, "jps": 493.0}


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


# --------------------------------------------------------------------------- the chapter's timing claims

#: The paper lot's slots behind the central island (the second group of :func:`lot_queries`).
BEHIND_THE_ISLAND = range(8, 15)


def expansion_gain(sweep: pd.DataFrame) -> pd.Series:
    """Per map, the median over the rows of A*'s expansions over JPS's jump points (deterministic: what the
    chapter's "JPS gains least on the random maps" rests on, whatever the clock says)."""
    ok = sweep[(sweep.expanded_jps > 0) & np.isfinite(sweep.ns)]
    return (ok.expanded / ok.expanded_jps).groupby(ok["map"]).median()


def timing_claims(lot_jps: pd.DataFrame, sweep: pd.DataFrame, jps_ba: pd.DataFrame,
                  trivial: pd.DataFrame) -> dict:
    """The chapter's timing claims, each as :class:`parking.studies.timing.Comparison`\\ s measured in this run:
    ``{claim: {member: Comparison}}`` (see :mod:`parking.studies.timing` for the rule and the verdicts). The
    ratios are judged on a logarithmic scale; the difference of the maps' gains on its own.

    * JPS more than ten times as fast as A* behind the island: per slot, the A* / JPS ratios of the
      pairs of :func:`lot_jps`.
    * The random maps gain least from JPS: each random map's per-row A* / JPS time ratios against each
      other map's (:func:`parking.studies.timing.difference`; one call per row in the sweep).
    * Our JPS faster than before, and JPS+ faster than our JPS: per map, the per-round medians of
      :func:`before_after_rounds`.
    * A context cheaper than a plain array for the trivial query: per algorithm, the pairs' ratios.
    """
    slots = lot_jps.set_index("slot")
    island = {f"slot {s}": timing_.from_quartiles(r.speedup_q1, r.speedup, r.speedup_q3, r.timed_calls, ">", 10.0,
                                                  what=f"A* / JPS, slot {s}", log=True)
              for s, r in slots.iterrows() if s in BEHIND_THE_ISLAND}
    ok = sweep[np.isfinite(sweep.ns) & np.isfinite(sweep.ns_jps)]
    gain = (ok.ns / ok.ns_jps).groupby(ok["map"])
    names = sorted(gain.groups)
    random = [m for m in names if m.startswith("random")]
    random_least = {f"{r} < {o}": timing_.difference(gain.get_group(r), gain.get_group(o), "<",
                                                     what=f"A* / JPS time, {r} minus {o}")
                    for r in random for o in names if o not in random}
    ba = before_after_claims(jps_ba)
    context = trivial[trivial.face == "parking.plan(SearchContext)"].dropna(subset=["ratio_median"])
    context = context[context["query"] == "east neighbour"]
    trivial_claims = {r.planner: timing_.from_quartiles(r.ratio_q1, r.ratio_median, r.ratio_q3, r.pairs, "<", 1.0,
                                                        what=f"context / plain array, {r.planner}", log=True)
                      for r in context.itertuples()}
    return {"JPS more than 10x faster than A* behind the island (A* / JPS per pair)": island,
            "the random maps gain least from JPS (difference of A* / JPS per row)": random_least,
            "our JPS faster than before (JPS / before, per round)": ba["JPS / before"],
            "JPS+ faster than our JPS (JPS+ / JPS, per round)": ba["JPS+ / JPS"],
            "a context cheaper than a plain array, trivial query east (per pair)": trivial_claims}


def timing_facts(claims: dict, sweep: pd.DataFrame) -> dict:
    """The chapter's sentences for :func:`timing_claims`, worded by their verdicts, and the claims' numbers."""
    island, random_least, before, plus, context = claims.values()
    ok = sweep[np.isfinite(sweep.ns) & np.isfinite(sweep.ns_jps)]
    gain = (ok.ns / ok.ns_jps).groupby(ok["map"]).median()
    random = [m for m in gain.index if m.startswith("random")]
    others = gain.drop(random)
    expansions = expansion_gain(sweep)
    seen = "the random maps' smaller gain in time, each against each other map with the two maps' spreads added"

    def span(values, fmt):
        lo, hi = fmt.format(values.min()), fmt.format(values.max())
        return lo if lo == hi else f"{lo} to {hi}"

    return {
        "island_speedup": "Timed in turn with A* on each query, JPS was more than an order of magnitude faster "
                          + timing_.tally(island, "slots behind the island", "{:.0f}", "x") + ".",
        "random_gain": (f"A*'s expansions over JPS's jump points (median per row) were "
                        f"{span(expansions[random], '{:.1f}x')} on the random maps and "
                        f"{span(expansions.drop(random), '{:.1f}x')} on the others. In time (one call per row) "
                        f"A* over JPS, median per row, was {span(gain[random], '{:.2f}x')} on the random maps and "
                        f"{span(others, '{:.2f}x')} on the others; "
                        + timing_.phrase(timing_.overall(c.verdict for c in random_least.values()), seen) + "."),
        "jps_vs_before": "Our JPS was faster than before " + timing_.tally(before, "maps", "{:.2f}", "x") + ".",
        "jps_plus_vs_jps": "JPS+ was faster than our JPS " + timing_.tally(plus, "maps", "{:.2f}", "x") + ".",
        "trivial_context": "With a context, the trivial query (east; the context's time over the plain array's, "
                           "per pair of calls) cost less than with a plain array "
                           + timing_.tally(context, "algorithms", "{:.2f}", "x") + ".",
        "timing": {claim: {m: c.record() for m, c in members.items()} for claim, members in claims.items()},
    }
