"""Put what the book needs into book/ before Sphinx runs.

First the workflow's results (parking.workflow.publish): the tables, figures and
executed notebooks of the runs that workflow/Snakefile last completed go to
data/results, book/generated and book/notebooks (the book's last part), and
whatever else is there (a removed run's, a temporary file) is removed. A file is
written only when its content changes, so Sphinx rebuilds only what changed.

The notebooks' copies (never the executed notebooks) are made fit to read on
the way (``polish``): code cells collapsed (tag ``hide-input``), the figures the
run saved shown at the end of its page (with the alt text their chapter gives
them), the machine's paths and floating-point
noise taken out of the printed outputs, and a page title that says which run it
is when one notebook ran several times. The display tables
(``book/generated/tables/*.csv``) get their human headers and the paper's
precision on the way (``parking.studies.display``); data/results keeps the
code's column names.

MathJax comes from the pinned jupyter-server-mathjax wheel (MathJax 2.7), so the
rendered book typesets its equations without reaching a CDN. It goes to
book/_extra (copied to the site root by html_extra_path), not book/_static:
Jupyter Book adds every .js file under _static to every page. Last, it fails
early, with a message, when a figure the chapters refer to has not been made.
"""

import json
import re
import shutil
import sys
from collections import Counter
from pathlib import Path

import jupyter_server_mathjax

from parking.studies import display
from parking.workflow import publish

sys.path.insert(0, str(Path(__file__).resolve().parent))
import myst_blocks  # noqa: E402  (tools/: which lines are literal blocks)

BOOK = Path(__file__).resolve().parent.parent / "book"


def copy_mathjax() -> None:
    src = Path(jupyter_server_mathjax.__file__).parent / "static"
    dst = BOOK / "_extra" / "mathjax"
    if not (dst / "MathJax.js").is_file():
        shutil.rmtree(dst, ignore_errors=True)
        shutil.copytree(src, dst)


def generated_refs(text: str) -> list[str]:
    """The generated files a page names: what it shows (``:file:``, figures) and files its text points at.

    A directory (``book/generated/tables/``) or a path inside a literal block (a fence that opens no
    directive, such as an example of a chapter's source or a console session) is not a reference.
    """
    refs = []
    for line, literal in myst_blocks.literal_flags(text):
        if literal:
            continue
        refs += re.findall(r"(generated/[\w./-]*\w\.\w+)", line)
    return refs


def check_generated() -> None:
    missing = []
    for page in BOOK.glob("*.md"):
        for ref in generated_refs(page.read_text(encoding="utf-8")):
            if not (BOOK / ref).is_file():
                missing.append(f"{page.name}: {ref}")
    if missing:
        sys.exit("the book refers to generated files that do not exist (run `make experiments`):\n  " + "\n  ".join(missing))


def publish_results() -> None:
    try:
        counts = publish.publish(notebook_transform=polish, table_transform=display.display_csv)
    except publish.PublishError as exc:
        sys.exit(f"error: {exc}")
    print(f"published {counts['files']} files ({counts['copied']} written, {counts['removed']} removed)")


FIGURE_NAME = re.compile(r"""(f?)(["'])([^"'\n]*?\.(?:png|gif|svg))\2""")
LONG_FLOAT = re.compile(r"(?<![\w.])-?\d+\.\d{12,}(?:e[-+]?\d+)?")


def _parameters(nb: dict) -> dict:
    """The run's parameter values: the notebook's defaults, then papermill's injected ones."""
    values = {}
    for cell in nb["cells"]:
        tags = cell.get("metadata", {}).get("tags", [])
        if cell["cell_type"] == "code" and ({"parameters", "injected-parameters"} & set(tags)):
            try:
                exec("".join(cell["source"]), {}, values)  # the cells are plain assignments
            except Exception:  # noqa: BLE001 - a cell that does more is not needed here
                pass
    return values


def _chapter_figures(notebook: str) -> set[str]:
    """Figures of the chapters that say they are written by experiments/<notebook>."""
    found = set()
    for page in BOOK.glob("*.md"):
        text = page.read_text(encoding="utf-8")
        if f"experiments/{notebook}" in text:
            found.update(Path(ref).name for ref in re.findall(r"generated/figures/([\w./-]+)", text))
    return found


FIGURE_BLOCK = re.compile(r"^(`{3,}|:{3,})\{figure\}\s*(\S+)\n((?::[\w-]+:.*\n)*)", re.MULTILINE)


def chapter_alts() -> dict[str, str]:
    """The alt text (``:alt:``) the chapters give each generated figure, by file name."""
    return {name: figure["alt"] for name, figure in chapter_figures().items() if figure["alt"]}


def chapter_figures() -> dict[str, dict]:
    """Each generated figure a chapter shows, by file name: its chapter, label (``:name:``), alt text, width and caption.

    The first chapter (in file order) that shows a figure is the one it belongs to.
    """
    found = {}
    for page in sorted(BOOK.glob("*.md")):
        text = page.read_text(encoding="utf-8")
        for m in FIGURE_BLOCK.finditer(text):
            fence, target, options = m.groups()
            if "generated/figures/" not in target:
                continue
            end = re.compile(rf"^{re.escape(fence)}\s*$", re.MULTILINE).search(text, m.end())
            body = text[m.end():end.start() if end else len(text)].strip()
            option = lambda key: (re.search(rf"^:{key}:\s*(.+)$", options, re.MULTILINE) or [None, ""])[1].strip()
            found.setdefault(Path(target).name, {
                "chapter": page.stem, "label": option("name"), "alt": option("alt"), "width": option("width"),
                "paper_numbered": "paper-numbered" in option("figclass"),
                "caption": re.sub(r"\s+", " ", body.split("\n\n")[0]) if body else ""})
    return found


def figures_cell(names: list[str], figures: dict[str, dict]) -> str:
    """The notebook page's last cell: each figure the run saved, unnumbered, under its chapter's number and caption.

    The chapter shows the figure as a numbered figure; the notebook page shows the same image with a
    reference to that number and the chapter's caption (what to look at), so that one figure never has
    two numbers.
    """
    lines = ["## Figures this run saved", "",
             "The notebook saves its figures to files (in `book/generated/figures/`) rather than showing them; "
             "each is shown here with the number and caption it has in its chapter.", ""]
    for name in names:
        figure = figures.get(name, {})
        alt = [f":alt: {figure['alt']}"] if figure.get("alt") else []
        width = [f":width: {figure['width']}"] if figure.get("width") else []
        lines += [f"```{{image}} ../generated/figures/{name}", *alt, *width, "```", ""]
        caption = figure.get("caption", "")
        if figure.get("label") and figure.get("paper_numbered"):
            # Shown under the paper's name, with no number of ours (book/_ext/papernumbers.py): named, not numbered.
            name_of, _, caption = caption.partition(". ")
            where = f"{{ref}}`{name_of.rstrip('.')} <{figure['label']}>` in {{doc}}`../{figure['chapter']}`"
        elif figure.get("label"):
            where = f"{{numref}}`{figure['label']}` in {{doc}}`../{figure['chapter']}`"
        elif figure:
            where = f"In {{doc}}`../{figure['chapter']}`"
        else:
            where = f"`{name}`, shown in no chapter"
        lines += [f"{where}: {caption}".rstrip(": "), ""]
    return "\n".join(lines)


def run_figures(nb: dict, figures: Path) -> list[str]:
    """The figures a run saved: names in its code (f-strings filled with its parameters), found in ``figures``.

    A name the code builds from a loop variable matches any file; those are kept only if a chapter
    that names the notebook shows them.
    """
    params = _parameters(nb)
    source = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    notebook = Path(nb.get("metadata", {}).get("papermill", {}).get("input_path", "")).name
    chapter = _chapter_figures(notebook) if notebook else set()
    existing = sorted(p.name for p in figures.iterdir()) if figures.is_dir() else []
    names = []
    for is_f, _, text in FIGURE_NAME.findall(source):
        text = Path(text).name
        exact = True
        if is_f:
            def field(m):
                nonlocal exact
                value = params.get(m.group(1).strip())
                if isinstance(value, (str, int)):
                    return re.escape(str(value))
                exact = False
                return r"[\w-]+"
            pattern = re.sub(r"\{([^{}]*)\}", field, re.escape(text).replace(r"\{", "{").replace(r"\}", "}"))
        else:
            pattern = re.escape(text)
        for name in existing:
            if re.fullmatch(pattern, name) and (exact or name in chapter) and name not in names:
                names.append(name)
    return names


def _clean_text(text: str, roots: list[str]) -> str:
    for root in roots:
        text = text.replace(root.rstrip("/") + "/", "")
    return LONG_FLOAT.sub(lambda m: repr(float(f"{float(m.group(0)):.12g}")), text)


def polish(notebooks: dict) -> dict:
    """The readable copies (destination path -> bytes) of the executed notebooks (destination path -> JSON)."""
    pages = {}

    def title(nb):
        for cell in nb["cells"]:
            if cell["cell_type"] == "markdown":
                m = re.match(r"#\s+(.+)", "".join(cell["source"]))
                return (cell, m.group(1).strip()) if m else (None, None)
        return None, None

    counts = Counter(title(nb)[1] for nb in notebooks.values())
    for path, nb in notebooks.items():
        input_path = nb.get("metadata", {}).get("papermill", {}).get("input_path", "")
        # Where the run happened (its repository root) and this checkout: neither means anything to a reader.
        roots = [str(BOOK.parent)] + ([str(Path(input_path).parent.parent)]
                                      if input_path and Path(input_path).is_absolute() else [])
        for cell in nb["cells"]:
            if cell["cell_type"] != "code":
                continue
            tags = cell.setdefault("metadata", {}).setdefault("tags", [])
            if not {"hide-input", "remove-input", "remove-cell"} & set(tags):
                tags.append("hide-input")
            for out in cell.get("outputs", []):
                if "text" in out:
                    out["text"] = _clean_text("".join(out["text"]), roots)
                for mime in ("text/plain", "text/html", "text/markdown"):
                    if mime in out.get("data", {}):
                        out["data"][mime] = _clean_text("".join(out["data"][mime]), roots)
        cell, heading = title(nb)
        if heading and counts[heading] > 1:
            run = json.dumps(nb.get("metadata", {}).get("papermill", {}).get("parameters", {}))
            source = "".join(cell["source"])
            cell["source"] = source.replace(heading, f"{heading} (run `{path.stem}`)", 1)
            cell["source"] += f"\n\nThis page is the run `{path.stem}` of `experiments/runs.yaml`, with parameters `{run}`."
        figures = run_figures(nb, BOOK / "generated" / "figures")
        if figures:
            nb["cells"].append({"cell_type": "markdown", "id": "book-figures", "metadata": {},
                                "source": figures_cell(figures, chapter_figures())})
        pages[path] = (json.dumps(nb, indent=1, ensure_ascii=False) + "\n").encode("utf-8")
    return pages


def remove_orphan_pages(book: Path = BOOK) -> int:
    """Remove built pages whose source page is gone (a notebook renamed or a run removed).

    Sphinx writes a page per source and never deletes one, so after a rename the old
    page would stay in the site, in its search index's reach and in the browser check.
    Only pages of the executed-notebooks part and chapters (a ``.html`` with a ``.md``
    or ``.ipynb`` source expected under book/) are considered; Sphinx's own pages
    (search, genindex, and the index that redirects to the first page) and assets are left alone.
    """
    built, removed = book / "_build" / "html", 0
    for page in built.rglob("*.html") if built.is_dir() else ():
        rel = page.relative_to(built).with_suffix("")
        if rel.parts[0].startswith("_") or rel.name in {"index", "search", "genindex", "py-modindex"}:
            continue
        if not any((book / rel).with_suffix(s).is_file() for s in (".md", ".ipynb")):
            page.unlink()
            for source in (built / "_sources" / rel.parent).glob(rel.name + ".*"):
                source.unlink()
            removed += 1
    return removed


if __name__ == "__main__":
    publish_results()
    copy_mathjax()
    check_generated()
    if n := remove_orphan_pages():
        print(f"removed {n} built pages whose source is gone")
