"""The Performance chapter's targets and timing claims, judged by the one timing rule (:mod:`parking.studies.timing`)."""

from __future__ import annotations


import json
from dataclasses import asdict

import numpy as np
import pandas as pd

from parking.studies import timing as timing_
from parking.studies.benchmark.machine import NETWORKX, OURS_4, OURS_8, OURS_JPS, PYASTAR, Timing
from parking.studies.benchmark.sota import before_after_claims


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


# --------------------------------------------------------------------------- the chapter's timing claims

#: The paper lot's slots behind the central island (the second group of :func:`~parking.studies.benchmark.lot.lot_queries`).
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
      pairs of :func:`~parking.studies.benchmark.lot.lot_jps`.
    * The random maps gain least from JPS: each random map's per-row A* / JPS time ratios against each
      other map's (:func:`parking.studies.timing.difference`; one call per row in the sweep).
    * Our JPS faster than before, and JPS+ faster than our JPS: per map, the per-round medians of
      :func:`~parking.studies.benchmark.sota.before_after_rounds`.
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
