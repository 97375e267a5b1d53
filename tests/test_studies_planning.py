"""The path-planning study on one or two queries, against scipy's Dijkstra, analytic limits and hand computations."""

import math

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra
from naive import grid_graph

import parking
from parking.studies import planning


@pytest.fixture(scope="module")
def q(lot):
    return planning.query(lot, [1, 5, 10], 8)


def test_the_goal_is_the_manoeuvre_entry_not_the_approach_point(lot, q):
    entry = parking.plan_manoeuvre(lot.slot(8), "parallel").entry
    assert q.way == "parallel" and q.goal == q.cspace.cell((entry.x_m, entry.y_m))
    assert q.start == q.cspace.cell((lot.start_pose.x_m, lot.start_pose.y_m))
    approach = lot.slot(8).approach
    assert math.hypot(entry.x_m - approach.x_m, entry.y_m - approach.y_m) == pytest.approx(0.874, abs=5e-4)
    assert q.occupied == tuple(n for n in range(1, 15) if n not in (1, 5, 10))


def test_astar_cost_equals_scipy_dijkstra_on_the_same_grid(q):
    table, runs = planning.heuristics(q, connectivities=(8,))
    graph, index = grid_graph(q.cspace.occupancy == 0)
    cost = dijkstra(graph, indices=index[q.start])[index[q.goal]]
    for h in ("zero", "diagonal", "euclidean", "chebyshev"):  # the admissible ones on 8-connectivity
        assert runs[h, 8].cost == pytest.approx(cost, rel=1e-12)
    lengths = table.set_index("heuristic")["path length (m)"]
    assert lengths["diagonal"] == round(cost * q.cspace.m_per_px, 4)
    assert runs["manhattan", 8].cost >= cost - 1e-9


def test_the_route_is_the_plan_route_path(q):
    raw = planning.astar_path(q)
    _, runs = planning.heuristics(q, connectivities=(8,))
    np.testing.assert_array_equal(raw, runs["diagonal", 8].path)
    assert tuple(raw[0].astype(int)) == q.start and tuple(raw[-1].astype(int)) == q.goal


def test_weight_smooth_zero_returns_the_input_path(q):
    raw = np.array([[140, 60], [140, 61], [141, 62], [142, 62], [143, 62]], dtype=float)  # in the north aisle
    table, smoothed = planning.smoothing(q, raw, weight_smooth_values=[0.0, 0.5])
    np.testing.assert_array_equal(smoothed[0.0], raw)
    free = table[~table["grid constraint"]].set_index("weight_smooth")
    hand_length = (3 + math.sqrt(2)) * q.cspace.m_per_px  # steps 1, sqrt 2, 1, 1
    assert free.loc[0.0, "length (m)"] == round(hand_length, 4) and free.loc[0.0, "max turn (deg)"] == 45.0
    assert free.loc[0.5, "length (m)"] < free.loc[0.0, "length (m)"]


def test_convergence_limits_are_the_analytic_ones():
    for wd in (0.1, 0.3):
        limits = planning.convergence_limits(200, wd).set_index("order")["largest converging weight_smooth"]
        assert limits["gauss-seidel"] == round((2 - wd) / 2, 4) and limits["jacobi"] == round((2 - wd) / 4, 4)


def test_spectral_radius_below_one_is_convergence_on_a_short_path():
    raw = np.column_stack([np.arange(12.0), (np.arange(12) % 3 == 0).astype(float)])
    conv = planning.convergence(raw, 0.1, [0.2, 0.5, 0.9, 0.99], max_iterations=20000)
    assert (conv.converged == (conv["spectral radius"] < 1)).all()
    assert conv.set_index(["weight_smooth", "order"]).loc[(0.99, "gauss-seidel"), "spectral radius"] > 1


def test_intrusion_depth_by_hand():
    occupancy = np.zeros((30, 30), np.uint8)
    occupancy[:, 10:15] = 1                  # a wall 5 cells thick
    grid = parking.GridMap(occupancy)
    depth_m, touching = planning.intrusion(np.array([[5.0, 2.0], [5.0, 25.0]]), grid)
    assert depth_m == pytest.approx(3 * grid.m_per_px, rel=1e-3)   # the middle column is 3 cells from free floor
    assert touching == 1
    assert planning.intrusion(np.array([[5.0, 2.0], [25.0, 2.0]]), grid) == (0.0, 0)


def test_dense_sampling_and_clearance_by_hand():
    pts = planning.dense(np.array([[0.0, 0.0], [0.0, 1.0]]), step=0.25)
    np.testing.assert_allclose(pts, [[0, 0], [0, 0.25], [0, 0.5], [0, 0.75], [0, 1]])
    occupancy = np.zeros((20, 20), np.uint8)
    occupancy[10, :] = 1
    grid = parking.GridMap(occupancy)
    assert planning.min_clearance_m(grid, np.array([[4.0, 2.0], [4.0, 15.0]])) == pytest.approx(
        6 * grid.m_per_px, abs=0.6 * grid.m_per_px)


def test_the_last_bend_is_where_the_step_last_changes():
    raw = np.array([[0, 0], [1, 1], [2, 2], [2, 3], [2, 4], [2, 5]], dtype=float)
    assert tuple(planning.close_ups(raw)["last bend before the goal"][0]) == (2.0, 2.0)


def test_into_the_wall_the_paper_smoother_cuts_paint_and_ours_does_not(q):
    table, _ = planning.into_wall(q)
    touching = table.set_index(["grid", "path"])["segments touching obstacles"]
    assert touching[planning.CAMERA, "paper's smoother"] > 0
    assert touching[planning.CAMERA, "with grid constraint"] == 0 and touching[planning.CAMERA, "A* path"] == 0


def test_manhattan8_counts_every_slot(q):
    table = planning.manhattan8(q)
    assert table.queries.tolist() == [14]


@pytest.mark.parametrize("call, match", [
    (lambda lot: planning.query(lot, [1, 5, 99], 8), r"free_slots: slot 99 is not in lot"),
    (lambda lot: planning.query(lot, [1], 0), r"has no slot 0"),
    (lambda lot: planning.manhattan8(planning.query(lot, [1], 2), rows_per_map=0), "rows_per_map"),
])
def test_bad_input_is_a_value_error(lot, call, match):
    with pytest.raises(ValueError, match=match):
        call(lot)


def test_facts_check_the_papers_smoothing_claim():
    import pandas as pd

    rows = [dict(**{"grid constraint": g, "weight_smooth": w, "length (m)": length, "max turn (deg)": turn,
                    "segments touching inflated cells": cut})
            for g in (False, True) for w, length, turn, cut in ((0.0, 7.49, 45.0, 0), (0.65, 7.41, 8.82, 3))]
    row = planning.facts(pd.DataFrame(rows), slot=8)["claims"][0]
    assert row["verdict"] == "holds"
    assert row["numbers"] == ("on the path to slot 8, at the paper's weights: sharpest turn 45° → 8.82°, "
                              "length 7.49 → 7.41 m; but 3 of its segments cut into the grown obstacles")
    rows[1]["max turn (deg)"] = 50.0
    assert planning.facts(pd.DataFrame(rows), slot=8)["claims"][0]["verdict"] == "fails"
