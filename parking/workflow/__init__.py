"""The build layer: what runs the book's experiments and writes their results.

Nothing in the model or the studies imports from here: what the studies share
with the build (the atomic writers and the hash of the package's source, which
keys the robustness trials' cache) is :mod:`parking.io`, beneath them all; the
notebooks, ``workflow/Snakefile`` and ``make reproduce`` use this package. The pipeline is
``workflow/Snakefile`` (Snakemake): :mod:`parking.workflow.runner` checks the runs of
``experiments/runs.yaml`` and executes one through papermill (a job);
:mod:`parking.workflow.deps` finds what a job depends on; :mod:`parking.workflow.pipeline` runs Snakemake with
a quiet log; :mod:`parking.workflow.publish` puts the completed runs' results into
``data/results`` and the book.
"""
