"""The book's experiments as importable, tested functions (the study layer).

Each notebook in ``experiments/`` takes its parameters, calls one study per
table, writes the result through :func:`parking.paths.outputs`, draws a plot
and asserts what its chapter states. Every row of a parking or a scenario
comes from :class:`records.RunRecord`; a Monte Carlo trial, which sums over
every attempt of its scenario, has its own row (:func:`robustness.run_trial`),
written and read by the same list-aware writers.
"""
