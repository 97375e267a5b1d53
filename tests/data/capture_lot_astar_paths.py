"""Write the golden A* queries of the paper's lot: every A* query the Table 1 parkings and scenarios make.

Run with the ``parking`` package whose answers are the reference (the fixture
``lot_astar_paths.npz`` was written by main at commit 6876641, before the A*
kernel's decrease-key heap)::

    PYTHONPATH=/path/to/a/copy/of/main python tests/data/capture_lot_astar_paths.py tests/data/lot_astar_paths.npz

It wraps the planner's call of ``parking.plan``, runs Table 1 as notebook 05
does by default (occupancy "filling", seed 0, forward path into the slot) and
scenarios 1-3 as notebook 06 does, and stores each A* query's grid (deduplicated),
start, goal and settings with the returned path, cost and expansion count.
``tests/test_lot_paths.py`` replays them.
"""

import hashlib
import sys

import numpy as np

import parking
import parking.mission.planner as planner
from parking.studies import scenarios, table1


def main(out_path):
    queries, grids = [], {}
    plan_cells = planner.plan_cells
    source = ["table1"]

    def recording(ctx, start, goal, **settings):
        p = plan_cells(ctx, start, goal, **settings)
        if settings["algorithm"] == "astar":
            occ = np.ascontiguousarray(ctx.occupancy, dtype=np.uint8)
            key = hashlib.sha256(occ.tobytes() + str(occ.shape).encode()).hexdigest()
            grids.setdefault(key, occ)
            queries.append((key, tuple(start), tuple(goal), settings, p, source[0]))
        return p

    planner.plan_cells = recording
    lot = parking.load_lot("paper")
    config = parking.MissionConfig(manoeuvre=parking.ManoeuvreConfig(min_turn_radius_m=0.0, forward_path="into_slot"))
    table1.table1_records(lot, config, occupancy="filling", seed=0)
    source[0] = "scenarios"
    scenarios.scenarios_records(lot, [1, 5, 10], [11, 12, 13], ("forward", "backward"), parking.MissionConfig(), 0)
    planner.plan_cells = plan_cells

    keys = list(grids)
    index = {k: i for i, k in enumerate(keys)}
    out = {f"grid{i}": grids[k] for i, k in enumerate(keys)}
    out.update(
        grid_index=np.array([index[q[0]] for q in queries], np.int64),
        start=np.array([q[1] for q in queries], np.int64),
        goal=np.array([q[2] for q in queries], np.int64),
        heuristic=np.array([q[3]["heuristic"] for q in queries]),
        connectivity=np.array([q[3]["connectivity"] for q in queries], np.int64),
        cost=np.array([q[4].cost for q in queries]),
        expanded=np.array([q[4].expanded for q in queries], np.int64),
        found=np.array([q[4].found for q in queries]),
        source=np.array([q[5] for q in queries]),
        path_len=np.array([len(q[4].path) for q in queries], np.int64),
        paths=np.concatenate([q[4].path for q in queries]).astype(np.int32),
    )
    np.savez_compressed(out_path, **out)
    print(f"{len(queries)} A* queries on {len(keys)} grids -> {out_path}")


if __name__ == "__main__":
    main(sys.argv[1])
