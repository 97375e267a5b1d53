"""The book's experiments as importable, tested functions (the study layer).

Each notebook in ``experiments/`` takes its parameters, calls one study per
table, writes the result through :func:`parking.paths.outputs`, draws a plot
and asserts what its chapter states. Every table row comes from
:class:`records.RunRecord`.
"""
