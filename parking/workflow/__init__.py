"""The build layer: what runs the book's experiments and writes their results.

Nothing in the model imports from here. The studies use two of its pieces, the
atomic writers (:mod:`parking.io`) and the hash of the package's
source (:func:`parking.workflow.runner.source_hash`, which keys the robustness
trials' cache); the notebooks, ``workflow/Snakefile`` and ``make reproduce`` use the rest. The pipeline is
``workflow/Snakefile`` (Snakemake): :mod:`parking.workflow.runner` checks the runs of
``experiments/runs.yaml`` and executes one through papermill (a job);
:mod:`parking.workflow.deps` finds what a job depends on; :mod:`parking.workflow.pipeline` runs Snakemake with
a quiet log; :mod:`parking.workflow.publish` puts the completed runs' results into
``data/results`` and the book; :mod:`parking.io` writes tables and figures
atomically.
"""
