"""The size of the experiment notebooks, counted when the book is built (tools/count_notebook_lines.py).

The Reproduction notes quote these numbers as MyST substitutions, so the text can
never disagree with the notebooks it describes: ``{{ notebook_lines_thinned }}``
(lines of code in the nine notebooks the study layer thinned from 2,653, ``THINNED``),
``{{ notebook_lines_all }}`` and ``{{ notebook_functions_all }}``.
"""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _counts():
    spec = importlib.util.spec_from_file_location("count_notebook_lines", ROOT / "tools" / "count_notebook_lines.py")
    counter = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(counter)
    rows = [counter.count(p) for p in sorted((ROOT / "experiments").glob("[0-9]*.ipynb"))]
    thinned = [r for r in rows if r["notebook"].removesuffix(".ipynb") in counter.THINNED]
    return {
        "notebook_lines_thinned": f"{sum(r['code_lines'] for r in thinned):,}",
        "notebook_count_all": str(len(rows)),
        "notebook_lines_all": f"{sum(r['code_lines'] for r in rows):,}",
        "notebook_functions_all": str(sum(r["functions"] for r in rows)),
    }


def _add(app, config):
    subs = dict(getattr(config, "myst_substitutions", {}) or {})
    subs.update(_counts())
    config.myst_substitutions = subs


def setup(app):
    app.connect("config-inited", _add)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
