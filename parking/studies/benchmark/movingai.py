"""Grid search on the Moving AI sample maps (a correctness oracle with known optimal lengths) and on growing grids."""

from __future__ import annotations


import math
import time

import numpy as np
import pandas as pd

from parking import paths
from parking.grid.astar import plan
from parking.grid.movingai import read_map, read_scenarios
from parking.studies.benchmark.machine import MCP8, NETWORKX, OURS_4, OURS_8, OURS_JPS, PYASTAR, Timing, agree, error_text, median_ratio, value_range, within
from parking.studies.benchmark.peers import build_graph, mcp, mcp_costs, measure, networkx_or_error, ours, pyastar4, pyastar_weights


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
