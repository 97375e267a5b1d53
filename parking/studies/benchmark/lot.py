"""Grid search on the paper's lot: one query from the entrance to each slot, ours beside the peers and Table 1's PGT."""

from __future__ import annotations


import math
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from parking.config import MissionConfig, PlannerConfig
from parking.grid.context import heuristic_admissible, heuristic_names
from parking.mission.planner import cspace, route_goal
from parking.lot.model import Lot
from parking.studies.timing import quartiles
from parking.studies.benchmark.machine import MCP4, MCP8, NETWORKX, PYASTAR, Timing, agree, corner_cuts, error_text, median_ratio, value_range
from parking.studies.benchmark.peers import build_graph, mcp, mcp_costs, measure, networkx_or_error, ours_route, pyastar4, pyastar_weights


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
