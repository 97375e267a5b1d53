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

One module a job: :mod:`.machine` (the record and the timing protocol),
:mod:`.peers` (the planners), :mod:`.lot`, :mod:`.movingai` (with the scaling
grids), :mod:`.sota` (warthog and the earlier commit), :mod:`.claims` (the
targets and the timing claims) and :mod:`.figures`; every name is also here.
"""

from parking.studies.benchmark.machine import (  # noqa: F401
    SQRT2, LIBRARIES, OURS_8, OURS_JPS, OURS_4, PYASTAR, MCP8, MCP4, NETWORKX, Timing, cpu_model, version,
    load_average, environment, environment_table, run_timed, median_ratio, error_text, cost_of_cells,
    corner_cuts, value_range, agree, within,
)
from parking.studies.benchmark.peers import (  # noqa: F401
    ours, ours_route, pyastar_weights, pyastar4, mcp_costs, mcp, grid_graph, networkx8, networkx_or_error,
    build_graph, measure, warm_up,
)
from parking.studies.benchmark.lot import (  # noqa: F401
    LotQuery, LotProblem, lot_problem, lot_queries, lot_summary, lot_jps, paper_comparison, lot_peers,
)
from parking.studies.benchmark.movingai import (  # noqa: F401
    load_movingai, movingai_rows, movingai_sweep, subsample, reference, movingai_peers, scaling_grid,
    scaling_study,
)
from parking.studies.benchmark.sota import (  # noqa: F401
    WARTHOG_DATE, WARTHOG_MACHINE, WARTHOG, TRIVIAL_BEFORE_US, sota_rows, SOTA_ALGORITHMS, grid_search_sota,
    sota_table, trivial_queries, trivial_table, planner_at, jps_before_after, BEFORE_AFTER_RATIOS,
    before_after_rounds, before_after_claims, before_after_table,
)
from parking.studies.benchmark.claims import (  # noqa: F401
    targets, records, record, BEHIND_THE_ISLAND, expansion_gain, timing_claims, timing_facts,
)
from parking.studies.benchmark.figures import (  # noqa: F401
    plot_lot_heuristics, plot_movingai, plot_scaling,
)
