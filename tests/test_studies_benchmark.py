"""parking.studies.benchmark: the peers' adapters solve the problems they claim to, and the harness counts right.

Independent references: scipy's Dijkstra on a sparse graph of the grid (the
same graph as tests/test_priority.py's), the Moving AI optimal lengths, and
medians and ratios worked out by hand.
"""

import math

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

import parking
from parking import paths
from parking.studies import benchmark as bm

from naive import grid_graph


@pytest.fixture(scope="module")
def small():
    """A 40 x 40 grid with 25% random obstacles and a wall with a gap; queries between free cells."""
    rng = np.random.default_rng(7)
    occ = (rng.random((40, 40)) < 0.25).astype(np.uint8)
    occ[20, 2:] = 1
    occ[:2, :2] = 0
    free = occ == 0
    cells = np.argwhere(free)
    picks = rng.choice(len(cells), size=(12, 2), replace=False)
    queries = [(tuple(map(int, cells[a])), tuple(map(int, cells[b]))) for a, b in picks]
    queries.append(((0, 0), (0, 0)))
    return occ, queries


def reference_costs(occ, queries, connectivity):
    graph, index = grid_graph(occ == 0, connectivity)
    out = []
    for s, g in queries:
        dist = dijkstra(graph, indices=index[s])
        out.append(float(dist[index[g]]))
    return out


def test_ours_and_networkx_match_scipy_dijkstra_on_8(small):
    occ, queries = small
    expected = reference_costs(occ, queries, 8)
    G = bm.grid_graph(occ)
    for (s, g), want in zip(queries, expected):
        assert bm.ours(occ, s, g, "diagonal", 8)["cost"] == pytest.approx(want, abs=1e-9)
        assert bm.ours(occ, s, g, "diagonal", 8, "jps")["cost"] == pytest.approx(want, abs=1e-9)
        assert bm.networkx8(G, s, g)["cost"] == pytest.approx(want, abs=1e-9)


def test_pyastar2d_and_mcp4_match_scipy_dijkstra_on_4(small):
    occ, queries = small
    expected = reference_costs(occ, queries, 4)
    weights, costs = bm.pyastar_weights(occ), bm.mcp_costs(occ)
    for (s, g), want in zip(queries, expected):
        assert bm.pyastar4(weights, s, g)["cost"] == pytest.approx(want, abs=1e-9)
        assert bm.ours(occ, s, g, "manhattan", 4)["cost"] == pytest.approx(want, abs=1e-9)
        if math.isfinite(want) and s != g:
            # MCP's cumulative cost counts half of each end cell: the same number of unit steps.
            assert bm.mcp(costs, s, g, False)["cost"] == pytest.approx(want, abs=1e-9)


def test_mcp8_cuts_corners_and_is_never_dearer(small):
    occ, queries = small
    expected = reference_costs(occ, queries, 8)
    costs = bm.mcp_costs(occ)
    for (s, g), want in zip(queries, expected):
        if s != g and math.isfinite(want):
            assert bm.mcp(costs, s, g, True)["cost"] <= want + 1e-9
    # A diagonal squeeze past one blocked cell: 2 steps of 1 for us, one of sqrt(2) for MCP.
    occ = np.array([[0, 1], [0, 0]], dtype=np.uint8)
    out = bm.mcp(bm.mcp_costs(occ), (0, 0), (1, 1), True)
    assert out["cost"] == pytest.approx(math.sqrt(2))
    assert bm.corner_cuts(occ, out["path"]) == 1
    assert bm.ours(occ, (0, 0), (1, 1), "diagonal", 8)["cost"] == 2.0


def test_unreachable_goal_is_infinite_for_every_adapter():
    occ = np.zeros((5, 5), dtype=np.uint8)
    occ[:, 2] = 1
    s, g = (0, 0), (4, 4)
    assert bm.ours(occ, s, g, "diagonal", 8)["found"] is False
    assert bm.pyastar4(bm.pyastar_weights(occ), s, g)["cost"] == math.inf
    assert bm.mcp(bm.mcp_costs(occ), s, g, True)["cost"] == math.inf
    assert bm.networkx8(bm.grid_graph(occ), s, g)["cost"] == math.inf


def test_adapters_match_movingai_optimal_lengths():
    occ = parking.read_map(paths.MOVINGAI / "AR0011SR.map")
    rows = parking.read_scenarios(paths.MOVINGAI / "AR0011SR.map.scen")[::160]
    G = bm.grid_graph(occ)
    for sc in rows[:4]:
        for cost in (bm.ours(occ, sc.start, sc.goal, "diagonal", 8)["cost"],
                     bm.ours(occ, sc.start, sc.goal, "diagonal", 8, "jps")["cost"],
                     bm.networkx8(G, sc.start, sc.goal)["cost"]):
            assert bm.within(cost, sc.optimal_length)


def test_run_timed_takes_the_median_of_the_timed_calls():
    calls = []
    result, ns, n = bm.run_timed(lambda: calls.append(1) or len(calls), bm.Timing(repeats=7, min_repeats=7),
                                 budget_s=0.0)
    assert n == 7 and len(calls) == 8  # one warm-up call, then seven timed
    assert result == 8 and ns > 0
    # The budget stops early, but never below n_min.
    _, _, n = bm.run_timed(lambda: None, bm.Timing(repeats=50, min_repeats=3), budget_s=0.0, warmup=False)
    assert n == 3


def test_median_ratio_on_known_numbers():
    assert bm.median_ratio([1.0, 3.0, 100.0], [2.0, 2.0]) == pytest.approx(1.5)
    assert bm.median_ratio([4.0, math.nan, 6.0], [1.0, 2.0, 3.0, 4.0]) == pytest.approx(5.0 / 2.5)
    assert math.isnan(bm.median_ratio([], [1.0]))
    assert bm.value_range([3.0, math.inf, -1.0]) == "-1.000 to 3.000"
    assert bm.value_range([math.nan]) == "none"
    assert bm.agree(1.0, 1.0 + 1e-9) and not bm.agree(1.0, 1.01) and not bm.agree(math.inf, math.inf)
    assert bm.within(100.0 + 0.019, 100.0) and not bm.within(100.0 + 0.03, 100.0)
    assert bm.subsample(list(range(10)), 3) == [0, 3, 6]


def test_measure_records_an_error_instead_of_raising():
    row = bm.measure("boom", lambda: 1 / 0, bm.Timing(repeats=2, min_repeats=1))
    assert row["planner"] == "boom" and row["error"].startswith("ZeroDivisionError")
    assert math.isnan(row["ms"]) and row["found"] is False


def test_environment_has_machine_and_library_versions():
    env = bm.environment()
    assert set(bm.LIBRARIES) <= set(env["versions"])
    for name in ("numpy", "numba", "pandas", "networkx", "scikit-image", "pyastar2d"):
        assert env["versions"][name][0].isdigit(), name
    import numba
    assert env["versions"]["numba"] == numba.__version__ and env["versions"]["numpy"] == np.__version__
    assert env["logical_cpus"] >= 1 and env["python"].count(".") == 2
    assert all(len(env[f"parking_grid_{m}_sha256"]) == 64 for m in ("astar", "context", "jps"))


def test_timing_and_rows_reject_bad_input():
    with pytest.raises(ValueError, match="repeats"):
        bm.Timing(repeats=0)
    with pytest.raises(ValueError, match="max_seconds_per_case"):
        bm.Timing(max_seconds_per_case=math.nan)
    with pytest.raises(ValueError, match="row_step"):
        bm.movingai_rows([1, 2, 3], False, 0)
    with pytest.raises(ValueError, match="obstacle_fraction"):
        bm.scaling_grid(16, 1.5, 0)


def test_lot_queries_go_to_the_route_goal(lot):
    problem = bm.lot_problem(lot)
    assert len(problem.queries) == len(lot.slots)
    for q, slot in zip(problem.queries, lot.slots):
        entry = parking.route_goal(slot, slot.ways_of_parking[0])
        assert q.goal_pose == entry.as_tuple()
        assert q.goal == problem.grid.cell((entry.x_m, entry.y_m))
        assert problem.grid.occupancy[q.goal] == 0


def test_sota_table_on_known_numbers():
    import pandas as pd

    rows = []
    for alg, us, exp, prep in (("astar", (1000.0, 3000.0), (10, 30), 0.5), ("jps", (10.0, 30.0), (1, 3), 2.0),
                               ("jps_plus", (4.0, 6.0), (1, 3), 40.0)):
        for i in range(2):
            rows.append({"map": "AR0011SR", "row": i, "algorithm": alg, "us": us[i], "expanded": exp[i],
                         "cost": 1.0, "optimal_length": 1.0, "optimal": i == 0 or alg != "jps_plus",
                         "prepare_ms": prep})
    summary, table = bm.sota_table(pd.DataFrame(rows))
    s = summary.iloc[0]
    assert s["rows run"] == 2
    assert s["ours A* us"] == 2000.0 and s["ours A* expanded"] == 20.0
    assert s["ours A* ns per expansion"] == pytest.approx(2000.0 * 1e3 / 20.0)
    assert s["ours / warthog A*"] == pytest.approx(2000.0 / 1500.0)  # warthog A* on AR0011SR: 1,500 us
    assert s["ours / warthog JPS"] == pytest.approx(20.0 / 10.9)
    assert table.iloc[0]["ours / warthog A*"] == "1.33x" and table.iloc[0]["ours JPS optimal"] == "2/2"
    # JPS+ beside warthog's JPS, with its own preprocessing; no "before" figure of its own.
    assert s["ours JPS+ / warthog JPS"] == pytest.approx(5.0 / 10.9) and s["ours JPS+ ns per expansion"] == 2500.0
    assert s["ours JPS+ preprocessing ms"] == 40.0 and s["ours JPS preprocessing ms"] == 2.0
    assert table.iloc[0]["ours JPS+ optimal"] == "1/2" and "ours before JPS+ us (quoted)" not in table.columns
    assert table.iloc[0]["ours JPS+ / warthog JPS"] == "0.46x"


def test_sota_rows_and_the_quoted_figures():
    assert bm.sota_rows(list(range(20)), 7) == [1, 8, 15]
    with pytest.raises(ValueError, match="row_step"):
        bm.sota_rows([1], 0)
    # The table: ours before / warthog, as it printed the ratios.
    w = bm.WARTHOG.set_index("map")
    assert round(w.loc["AR0011SR", "ours before JPS us"] / w.loc["AR0011SR", "warthog JPS us"], 1) == 15.9
    assert round(w.loc["maze512-4-0", "ours before A* us"] / w.loc["maze512-4-0", "warthog A* us"], 2) == 0.97
    assert set(w.index) == {p.name[:-4] for p in paths.MOVINGAI.glob("*.map")}


def test_sweep_and_sota_check_every_algorithm_on_one_map():
    maps, scenarios, errors = bm.load_movingai()
    assert not errors
    name = "AR0011SR"
    one = {name: maps[name]}
    sweep = bm.movingai_sweep(one, {name: scenarios[name]}, run_all=False, row_step=400)
    rows = len(scenarios[name][::400])
    assert len(sweep["sweep"]) == rows and sweep["mismatches"].empty
    t = sweep["table"].iloc[0]
    for col in ("match optimal", "JPS match optimal", "JPS+ match optimal"):
        assert t[col] == f"{rows}/{rows}"
    sota = bm.grid_search_sota(one, {name: scenarios[name]}, row_step=600, repeats=1)
    assert set(sota.algorithm) == {"astar", "jps", "jps_plus"} and sota.optimal.all()
    assert (sota.prepare_ms > 0).all()
    summary, table = bm.sota_table(sota)
    assert summary.iloc[0]["rows run"] == len(bm.sota_rows(scenarios[name], 600))
    assert "ours JPS+ / warthog JPS" in table.columns and "ours JPS+ preprocessing ms" in table.columns


def _before_after_rows(ratios_by_round):
    """Rows of jps_before_after's shape: two queries per round on map "m", JPS before at 100 us, JPS and JPS+
    at the given ratios (the same for both queries of a round)."""
    import pandas as pd

    rows = []
    for r, (jps, plus) in enumerate(ratios_by_round):
        for row in (0, 1):
            for label, us in (("JPS before", 100.0), ("JPS", 100.0 * jps), ("JPS+", 100.0 * plus)):
                rows.append({"round": r, "map": "m", "row": row, "planner": label, "us": us, "expanded": 5,
                             "optimal": True})
    return pd.DataFrame(rows)


def test_before_after_claims_take_their_spread_from_the_rounds():
    # JPS / before 0.5 in every round but one (0.6): holds; JPS+ / JPS 0.9 +- 0.1: within the spread.
    rows = _before_after_rows([(0.5, 0.45), (0.5, 0.5), (0.6, 0.42), (0.5, 0.45), (0.5, 0.40)])
    per_round = bm.before_after_rounds(rows)
    assert per_round["JPS / before"].tolist() == [0.5, 0.5, 0.6, 0.5, 0.5]
    assert per_round["JPS+ / JPS"].round(6).tolist() == [0.9, 1.0, 0.7, 0.9, 0.8]
    claims = bm.before_after_claims(rows)
    assert claims["JPS / before"]["m"].verdict == "holds"           # median 0.5, IQR 0
    plus = claims["JPS+ / JPS"]["m"]
    assert (round(plus.median, 6), round(plus.spread, 6), plus.n) == (0.9, 0.1, 5) and plus.verdict == "within the spread"
    summary, table = bm.before_after_table(rows)
    s = summary.iloc[0]
    assert s["rounds"] == 5 and s["rows run"] == 2 and s["JPS / before (median)"] == 0.5
    assert s["JPS+ / JPS IQR over rounds"] == "0.80-0.90" and s["JPS before optimal"] == "2/2"


def test_timing_facts_word_each_claim_by_its_verdict():
    import pandas as pd

    lot_jps = pd.DataFrame({"slot": [7, 8, 9], "speedup": [2.0, 30.0, 11.0], "speedup_q1": [1.9, 29.0, 10.0],
                            "speedup_q3": [2.1, 31.0, 12.0], "timed_calls": [15, 15, 15]})
    sweep = pd.DataFrame({"map": ["random-a"] * 4 + ["maze"] * 4, "ns": [2.0, 2.2, 2.1, 2.3, 40, 44, 42, 46],
                          "ns_jps": [1.0] * 8, "expanded": [20, 22, 21, 23, 400, 440, 420, 460],
                          "expanded_jps": [10] * 8})
    rows = _before_after_rows([(0.5, 0.45), (0.5, 0.5), (0.6, 0.42), (0.5, 0.45), (0.5, 0.40)])
    trivial = pd.DataFrame([{"query": "east neighbour", "planner": "ours A*", "face": "parking.plan(SearchContext)",
                             "us": 1.0, "ratio_median": 0.1, "ratio_q1": 0.09, "ratio_q3": 0.11, "pairs": 100},
                            {"query": "east neighbour", "planner": "ours A*", "face": "parking.plan(plain array)",
                             "us": 10.0}])
    claims = bm.timing_claims(lot_jps, sweep, rows, trivial)
    island = list(claims.values())[0]
    assert set(island) == {"slot 8", "slot 9"}                       # slot 7 is before the island
    assert island["slot 8"].verdict == "holds" and island["slot 9"].verdict == "within the spread"
    assert list(claims.values())[1]["random-a < maze"].verdict == "holds"   # 2.15 against 43, spreads 0.15 + 3
    assert bm.expansion_gain(sweep).round(9).to_dict() == {"maze": 43.0, "random-a": 2.15}
    facts = bm.timing_facts(claims, sweep)
    assert facts["island_speedup"] == ("Timed in turn with A* on each query, JPS was more than an order of magnitude "
                                       "faster on 1 of 2 slots behind the island beyond three spreads (median 30x); "
                                       "within the spread on slot 9 (median 11x, IQR 10-12x, n = 15).")
    assert facts["jps_vs_before"].startswith("Our JPS was faster than before on 1 of 1 maps beyond three spreads")
    assert "within the spread on m (median 0.90x" in facts["jps_plus_vs_jps"]
    assert "seen in this run, beyond three spreads" in facts["random_gain"]
    assert facts["trivial_context"].startswith("With a context, the trivial query (east; the context's time over the "
                                               "plain array's, per pair of calls) cost less than with a plain array "
                                               "on 1 of 1 algorithms beyond three spreads")
    assert facts["timing"]["JPS+ faster than our JPS (JPS+ / JPS, per round)"]["m"]["verdict"] == "within the spread"


def test_targets_judge_each_speed_target_by_its_spread_not_its_median():
    import pandas as pd

    from parking.studies import benchmark as b

    slots = list(range(1, 8))
    # Plain A*: medians ~1 ms but spread across 0.2-5 ms, so "under 2 ms" is not decided; JPS far below.
    a8 = [0.2, 0.5, 0.9, 1.0, 1.1, 4.0, 5.0]
    lot_ours = pd.DataFrame({"heuristic": "diagonal", "connectivity": 8, "error": "", "ms": a8, "slot": slots})
    lot_jps = pd.DataFrame({"slot": slots, "ms": [0.01] * 7, "error": ""})
    peers = pd.DataFrame({"slot": slots * 2, "planner": [b.PYASTAR] * 7 + [b.NETWORKX] * 7,
                          "ms": [0.5] * 7 + [500.0] * 7, "ours_ms": [1.0] * 7 + a8, "error": "",
                          "same_cost": [True] * 13 + [False]})
    sweep = pd.DataFrame({"match": [True, True], "match_jps": [True, True]})
    cmp = pd.DataFrame({"map": "m", "row": list(range(5)) * 2, "planner": [b.PYASTAR] * 5 + [b.OURS_4] * 5,
                        "ms": [3.0, 3.1, 2.9, 3.0, 3.2] + [1.0] * 5, "error": ""})
    scaling = pd.DataFrame({"size": [256, 512, 1024] * 2, "planner": [b.PYASTAR] * 3 + [b.OURS_4] * 3,
                            "ms": [2.0, 8.0, 30.0, 1.0, 4.0, 15.0], "error": ""})
    t = b.targets(lot_ours, lot_jps, peers, sweep, 2, cmp, scaling, 100.0).set_index("target").met
    assert t["lot: ours, plain A* (diagonal, 8), median per query under 2 ms"] == "within the spread"
    assert t["lot: ours, jump point search (diagonal, 8), median per query under 2 ms"] == "holds"
    assert t["lot: ours (manhattan, 4) at least as fast as pyastar2d (per-query ratio pyastar2d / ours > 1)"] \
        == "contradicted"  # pyastar2d takes half our time on every query
    assert t["lot: networkx cost equals ours (diagonal, 8)"] == "no" and \
        t["lot: pyastar2d cost equals ours (manhattan, 4)"] == "yes"
    assert t["Moving AI subsample: ours (manhattan, 4) at least as fast as pyastar2d, every map (per-row ratio per map)"] \
        == "holds"
    assert t["scaling: ours (manhattan, 4) at least as fast as pyastar2d (ratio per grid size)"] == "holds"
    assert t["Moving AI: every scenario row run, and all match the optimal length (A*)"] == "yes"
