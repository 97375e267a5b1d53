"""A* on the paper's lot returns exactly main's paths (golden fixture, see tests/data/capture_lot_astar_paths.py).

The fixture holds every A* query the Table 1 parkings and scenarios 1-3 make,
with the path, cost and expansion count main returned before the A* kernel's
decrease-key heap. Any change of expansion order or tie-breaking shows here.
"""

from pathlib import Path

import numpy as np
import pytest

import parking
from parking.grid.context import SearchContext

FIXTURE = Path(__file__).parent / "data" / "lot_astar_paths.npz"


@pytest.fixture(scope="module")
def golden():
    with np.load(FIXTURE) as data:
        return {key: data[key] for key in data.files}


def _queries(golden):
    ends = np.cumsum(golden["path_len"])
    for q in range(len(golden["start"])):
        yield (q, golden[f"grid{golden['grid_index'][q]}"], tuple(int(v) for v in golden["start"][q]),
               tuple(int(v) for v in golden["goal"][q]), str(golden["heuristic"][q]), int(golden["connectivity"][q]),
               golden["paths"][ends[q] - golden["path_len"][q]:ends[q]])


def test_fixture_covers_table1_and_scenarios(golden):
    sources = set(golden["source"].tolist())
    assert sources == {"table1", "scenarios"}
    assert (golden["source"] == "table1").sum() >= 22  # one route per Table 1 parking (and the warm-up)
    assert golden["found"].all()


@pytest.mark.parametrize("face", ["context", "array"])
def test_lot_paths_are_main_s(golden, face):
    contexts = {}
    for q, grid, start, goal, heuristic, connectivity, path in _queries(golden):
        if face == "context":
            key = int(golden["grid_index"][q])
            target = contexts.setdefault(key, SearchContext(grid))
        else:
            target = grid
        p = parking.plan(target, start, goal, heuristic=heuristic, connectivity=connectivity)
        assert np.array_equal(p.path, path), f"query {q}: the path differs from main's"
        assert p.cost == golden["cost"][q], f"query {q}"
        assert p.expanded == golden["expanded"][q], f"query {q}"
