"""The build layer: what runs the book's experiments and writes their results.

Nothing in the model (``parking``'s other modules) or in the studies
(:mod:`parking.studies`) imports from here; the notebooks and ``make
reproduce`` do. :mod:`.runner` executes the notebooks of
``experiments/runs.yaml`` through papermill on Dask; :mod:`.results` writes
tables and figures atomically.
"""
