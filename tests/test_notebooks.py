"""Experiment notebooks are committed clean, take papermill parameters, and stay thin.

The shape every notebook follows (see parking.studies): a tagged parameters
cell with ``output_root``, one study call per table, writing through
``paths.outputs``, a plot, and asserts of what its chapter states.
"""

import ast
import importlib.util
import json

import pytest
import yaml

from parking.paths import ROOT, RUNS_FILE

NOTEBOOKS = sorted((ROOT / "experiments").glob("[0-9]*.ipynb"))
# The budget the study layer set for the nine notebooks it thinned (counter.THINNED): at most 1,300
# lines of code cells in all, from 2,653. Every notebook, including later ones, stays under a cap of its own.
TOTAL_CODE_LINES = 1300
NOTEBOOK_CODE_LINES = 200

_spec = importlib.util.spec_from_file_location("count_notebook_lines", ROOT / "tools" / "count_notebook_lines.py")
counter = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(counter)


def _code(path):
    nb = json.loads(path.read_text())
    return nb, [c for c in nb["cells"] if c["cell_type"] == "code"]


def test_there_are_notebooks():
    assert NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_clean_and_parameterised(path):
    nb, code = _code(path)
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in code), "commit notebooks without outputs"
    tagged = [c for c in code if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, "exactly one cell tagged 'parameters' for papermill"
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    names = {t.id for node in ast.parse("".join(tagged[0]["source"])).body if isinstance(node, ast.Assign)
             for t in node.targets if isinstance(t, ast.Name)}
    assert "output_root" in names, "every notebook can write into a scratch root (paths.outputs(output_root))"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_thin_and_checks_its_chapter(path):
    _, code = _code(path)
    source = "\n".join("".join(c["source"]) for c in code)
    for cell in code:
        for node in ast.walk(ast.parse("".join(cell["source"]))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                # A trivial helper (one statement) may stay; anything more belongs in parking.studies, with a test.
                assert len(node.body) == 1, f"function {node.name} belongs in parking.studies, with a test"
    assert "paths.outputs(" in source, "write through paths.outputs(output_root)"
    for fixed in ("paths.RESULTS", "paths.FIGURES", "paths.TABLES"):
        assert fixed not in source, f"{fixed} ignores output_root"
    asserts = sum(isinstance(node, ast.Assert) for c in code for node in ast.walk(ast.parse("".join(c["source"]))))
    assert asserts >= 1, "a notebook asserts what its chapter states"


def test_notebooks_stay_within_their_budget():
    thinned = [p for p in NOTEBOOKS if p.stem in counter.THINNED]
    assert len(thinned) == 9
    total = sum(counter.count(p)["code_lines"] for p in thinned)
    assert total <= TOTAL_CODE_LINES, f"{total} lines of code in the nine thinned notebooks; the budget is {TOTAL_CODE_LINES}"
    for path in NOTEBOOKS:
        lines = counter.count(path)["code_lines"]
        assert lines <= NOTEBOOK_CODE_LINES, f"{path.name}: {lines} lines of code; at most {NOTEBOOK_CODE_LINES}"


def test_every_notebook_is_run_by_the_pipeline():
    runs = yaml.safe_load(RUNS_FILE.read_text())["runs"]
    assert {p.name for p in NOTEBOOKS} == {r["notebook"] for r in runs}
