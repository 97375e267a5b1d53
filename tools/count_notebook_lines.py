"""Count the code in the experiment notebooks: lines and function definitions per notebook.

    python tools/count_notebook_lines.py [--csv OUT.csv] [NOTEBOOK ...]

``code_lines`` counts every line of every code cell (as the issue that set the
budget counted them: 2,653 before the study layer); ``statements`` leaves out
blank lines and comment-only lines. Defaults to every ``experiments/[0-9]*.ipynb``. The Reproduction notes chapter
quotes the total; ``tests/test_notebooks.py`` holds the notebooks to their budget.
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# The nine notebooks the study layer thinned from 2,653 lines (numbered 01-09 then; the notebooks
# were renumbered to follow the book's chapters, so they are named here rather than by number).
THINNED = ("01_parking_lot", "02_path_planning", "03_robot_control", "04_table1", "05_scenarios",
           "06_figures45", "07_sweeps", "08_robustness", "11_performance")


def count(path: Path) -> dict:
    """{"notebook", "code_lines", "statements", "functions"} of one notebook."""
    nb = json.loads(Path(path).read_text(encoding="utf-8"))
    sources = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    lines = [line for src in sources for line in src.splitlines()]
    statements = [line for line in lines if line.strip() and not line.strip().startswith("#")]
    functions = 0
    for src in sources:
        try:
            tree = ast.parse(src)
        except SyntaxError:  # IPython magics: count "def" lines instead
            functions += sum(1 for line in src.splitlines() if line.lstrip().startswith(("def ", "async def ")))
            continue
        functions += sum(isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) for node in ast.walk(tree))
    return {"notebook": Path(path).name, "code_lines": len(lines), "statements": len(statements),
            "functions": functions}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("notebooks", nargs="*", type=Path)
    parser.add_argument("--csv", type=Path, help="also write the counts here")
    args = parser.parse_args(argv)
    paths = args.notebooks or sorted((ROOT / "experiments").glob("[0-9]*.ipynb"))
    rows = [count(p) for p in paths]
    keys = ("code_lines", "statements", "functions")
    rows.append({"notebook": "total", **{k: sum(r[k] for r in rows) for k in keys}})
    for r in rows:
        print(f"{r['notebook']:32s} {r['code_lines']:5d} lines {r['statements']:5d} statements "
              f"{r['functions']:3d} functions")
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        lines = ["notebook," + ",".join(keys)] + [",".join([r["notebook"]] + [str(r[k]) for k in keys]) for r in rows]
        args.csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
