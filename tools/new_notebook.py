"""Write a clean (output-free) notebook from a Python source file.

The source uses ``# %%`` to start a code cell and ``# %% [markdown]`` for a
markdown cell (whose lines are ``# ``-prefixed); a cell whose first line is
``# %% parameters`` is tagged for papermill. This keeps the notebooks' text
reviewable: edit the notebook in Jupyter, or regenerate it from a script.

    python tools/new_notebook.py source.py experiments/NN_name.ipynb
"""

import sys

import nbformat


def cells_from(source: str):
    cells, kind, tags, lines = [], None, [], []

    def flush():
        if kind is None:
            return
        text = "\n".join(lines).strip("\n")
        if kind == "markdown":
            text = "\n".join(line[2:] if line.startswith("# ") else line.lstrip("#") for line in text.splitlines())
            cells.append(nbformat.v4.new_markdown_cell(text))
        else:
            cell = nbformat.v4.new_code_cell(text)
            if tags:
                cell.metadata["tags"] = list(tags)
            cells.append(cell)

    for line in source.splitlines():
        if line.startswith("# %%"):
            flush()
            rest = line[4:].strip()
            kind = "markdown" if rest == "[markdown]" else "code"
            tags = ["parameters"] if rest == "parameters" else []
            lines = []
        else:
            lines.append(line)
    flush()
    return cells


def main(src: str, dst: str) -> None:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.metadata["language_info"] = {"name": "python"}
    with open(src, encoding="utf-8") as f:
        nb.cells = cells_from(f.read())
    for i, cell in enumerate(nb.cells):
        cell.id = f"cell-{i:02d}"
    nbformat.write(nb, dst)


if __name__ == "__main__":
    main(*sys.argv[1:])
