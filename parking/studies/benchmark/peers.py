"""The planners the benchmark times, each behind one function: ours, pyastar2d, scikit-image's MCP, networkx."""

from __future__ import annotations


import math
import time

import numpy as np

from parking.grid.astar import plan
from parking.config import PlannerConfig
from parking.grid.context import heuristic_names
from parking.mission.planner import plan_route
from parking.studies.benchmark.machine import SQRT2, Timing, cost_of_cells, error_text, run_timed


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
