"""The robustness study: randomised parking trials that survive being killed, and their summaries.

The paper runs each of its scenarios (Section 4) once, with sensors that are
never wrong; this study repeats the whole mission of Section 3 (read the slot
rays, choose the lowest free slot, plan with A*, drive and park) over random
conditions. Each trial is drawn from its own seed (``[seed, trial]``), so a
trial's parameters and result never depend on which other trials ran, in
which order, or on which worker:

* a random occupancy pattern (each slot taken with probability
  ``p_occupied``);
* a start pose jittered around the entrance (``jitter_m`` along and across
  the entrance, ``jitter_deg`` in heading), redrawn until the robot stands
  clear of the walls;
* GPS, gyroscope and wheel-speed noise (:class:`TrialNoise` times
  ``noise_scale``);
* optionally, with probability ``lying_rate``, one taken slot whose ray
  wrongly reports it free.

The mission then reads the rays, chooses, plans, drives and parks
(:func:`parking.mission.scenario.run_scenario`). Every finished trial is written at
once to its own small JSON file, atomically (temporary file, then rename), in
the output directory; a rerun skips the trials already there, so a run killed
halfway resumes where it stopped, and no trial is lost or counted twice.
:func:`collect` gathers the files into one table.

A trial's row is built here rather than by :class:`parking.studies.records.RunRecord`:
a trial is judged over *all* its attempts (TD, TT, PGT, contacts and line
crossings are sums over the attempts the sonar stopped and the last one, and
the row has ``attempts``, ``emergency_stops`` and ``found_occupied``), while a
record holds the last attempt only; the columns of ``data/results/montecarlo*.csv``
are those of this row. The list columns (``occupied``, ``lying``,
``found_occupied``) are lists in the frames, as in records, and the CSVs are
written with :func:`parking.studies.records.write_frame`.

The rest of the module builds the notebook's sets of trials
(:func:`trial_sets`), runs them with a stamp that invalidates stale results
(:func:`run_set`), and turns them into the chapter's tables: summaries with
Wilson's interval (:func:`summarise`, :func:`wilson_interval`), the noise
sweep, the failure reasons, the per-slot table (:func:`slot_table`), the
lying-sensor sets (:func:`lying_table`), the fault-injection runs and the
sonar's stopping rule; and the chapter's figures. One module a job: :mod:`.trials`,
:mod:`.cache` (the resumable store), :mod:`.sets`, :mod:`.tables`, :mod:`.facts`,
:mod:`.figures` and :mod:`.cli`; every name is also here.

    python -m parking.studies.robustness --trials 1000 --out data/results/montecarlo
"""

from parking.studies.robustness.trials import (  # noqa: F401
    TrialNoise, TrialSpec, clear_of_walls, make_trials, run_trial,
)
from parking.studies.robustness.cache import (  # noqa: F401
    pending, run_trials, collect,
)
from parking.studies.robustness.sets import (  # noqa: F401
    SINGLE_SOURCES, scale_name, lowest_free, lie_below_first_free, trial_sets, set_key, run_set, run_sets,
    with_total,
)
from parking.studies.robustness.tables import (  # noqa: F401
    wilson_interval, false_alarms, summarise, summary_table, default_failures, way_metrics, REASONS, reasons,
    noise_table, failure_table, SINGLE_COLUMNS, single_source_table, touched, contacts_table, per_slot,
    chosen_slot, sent_to, slot_table, lying_row, lying_table, acted_lies, fault_runs, sonar_table,
)
from parking.studies.robustness.facts import (  # noqa: F401
    contacts_sentence, facts,
)
from parking.studies.robustness.figures import (  # noqa: F401
    noise_figure, slots_figure, faults_figure,
)
from parking.studies.robustness.cli import (  # noqa: F401
    main,
)
