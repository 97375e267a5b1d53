"""tools/new_notebook.py --new writes a notebook that runs as it is, into a scratch output_root."""

import importlib.util
import json
from pathlib import Path

import nbformat
import pandas as pd
import papermill
import pytest

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("new_notebook", ROOT / "tools" / "new_notebook.py")
new_notebook = importlib.util.module_from_spec(spec)
spec.loader.exec_module(new_notebook)


def test_new_notebook_has_the_current_shape(tmp_path):
    path = new_notebook.new(tmp_path / "13_my_study.ipynb", "My study")
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    params = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(params) == 1 and 'output_root = ""' in params[0].source
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "paths.outputs(output_root)" in code and "save_figure(" in code and "assert " in code
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in nb.cells if c.cell_type == "code")
    assert nb.cells[0].source.startswith("# My study")


def test_new_notebook_refuses_bad_names_and_overwriting(tmp_path):
    with pytest.raises(ValueError, match="name"):
        new_notebook.new(tmp_path / "my study.ipynb")
    with pytest.raises(ValueError, match="ipynb"):
        new_notebook.new(tmp_path / "13_my_study.py")
    new_notebook.new(tmp_path / "10_a.ipynb")
    with pytest.raises(ValueError, match="exists"):
        new_notebook.new(tmp_path / "10_a.ipynb")


def test_new_notebook_runs_into_a_scratch_output_root(tmp_path):
    path = new_notebook.new(tmp_path / "13_my_study.ipynb")
    out = tmp_path / "out"
    papermill.execute_notebook(str(path), str(tmp_path / "executed.ipynb"), parameters={"output_root": str(out)},
                               cwd=str(ROOT / "experiments"), progress_bar=False, kernel_name="python3")
    table = pd.read_csv(out / "book" / "generated" / "tables" / "13_my_study.csv")
    # Slot 1 of Table 1, both ways, as the paper lists it.
    assert sorted(table["way"]) == ["backward", "forward"] and set(table["slot"]) == {1}
    assert list(table["paper_td_cm"].sort_values()) == [254, 479]
    assert (out / "book" / "generated" / "figures" / "13_my_study.png").stat().st_size > 0
    assert not (ROOT / "book" / "generated" / "tables" / "13_my_study.csv").exists()
    executed = json.loads((tmp_path / "executed.ipynb").read_text())
    assert not any(o.get("output_type") == "error" for c in executed["cells"] for o in c.get("outputs", []))
