"""The Performance chapter's figures."""

from __future__ import annotations



import numpy as np
import pandas as pd

from parking.grid.context import heuristic_names
from parking.studies.benchmark.machine import MCP8, NETWORKX, OURS_4, OURS_8, OURS_JPS, PYASTAR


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
