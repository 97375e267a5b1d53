"""The build layer: what runs the book's experiments and writes their results.

Nothing in the model (``parking``'s other modules) imports from here; the
notebooks, ``workflow/Snakefile`` and ``make reproduce`` do. The pipeline is
``workflow/Snakefile`` (Snakemake): :mod:`.runner` checks the runs of
``experiments/runs.yaml`` and executes one through papermill (a job);
:mod:`.deps` finds what a job depends on; :mod:`.pipeline` runs Snakemake with
a quiet log; :mod:`.publish` puts the completed runs' results into
``data/results`` and the book; :mod:`.results` writes tables and figures
atomically.
"""
