"""Each chapter links its notebooks and ends with what a reader can download.

A chapter names the notebooks behind it as ```experiments/NN_name.ipynb```. When the
book is read (Sphinx's ``source-read``), each such mention outside a literal block
becomes a link to the notebook's executed page (``notebooks/RUN``, the first run when
one notebook runs several times), and the chapter gets a last section, "Downloads",
with

* each notebook it names, as the ``.ipynb`` that ``make reproduce`` runs, and its
  executed pages;
* every table the chapter shows (the ``:file:`` of its csv-tables);
* the result files its notebooks' runs wrote to ``data/results/`` (the top level:
  the robustness trials' per-trial folders are not listed), read from the manifest
  of the runs the workflow last completed (``build/workflow/book.json``).

The links are ``{download}`` roles, so Sphinx copies each file into the site and they
work offline and in the PDF's single-page build. Nothing here is typed by hand: a new
notebook, table or result appears in its chapter by itself. ``tools/check_book.py``
checks that every chapter naming a notebook links it and offers its downloads.
"""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MANIFEST = ROOT / "build" / "workflow" / "book.json"
MENTION = re.compile(r"`experiments/(\d\d_\w+)\.ipynb`")
TABLE_FILE = re.compile(r"\s*:file:\s*(generated/tables/\S+\.csv)\s*$")
#: The pages that are not chapters: they get no Downloads section (tools/check_book.py asks nothing of them).
NOT_CHAPTERS = frozenset({"intro", "api", "glossary"})

_spec = importlib.util.spec_from_file_location("myst_blocks", ROOT / "tools" / "myst_blocks.py")
myst_blocks = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(myst_blocks)


def _runs() -> dict[str, list[tuple[str, list[str]]]]:
    """Notebook stem -> [(run name, the files its run wrote to data/results/)] for the runs the workflow
    last completed."""
    import yaml

    if not MANIFEST.is_file():
        return {}
    roots = {r["name"]: (MANIFEST.parent / r["root"]).resolve()
             for r in json.loads(MANIFEST.read_text(encoding="utf-8"))["runs"]}
    runs: dict[str, list[tuple[str, list[str]]]] = {}
    for run in yaml.safe_load((ROOT / "experiments" / "runs.yaml").read_text(encoding="utf-8"))["runs"]:
        stem = Path(run["notebook"]).stem
        name = run.get("name", stem)
        if name in roots:
            results = sorted(p.name for p in (roots[name] / "data" / "results").glob("*") if p.is_file())
            runs.setdefault(stem, []).append((name, results))
    return runs


def _link_mentions(text: str, runs: dict) -> tuple[str, list[str], list[str]]:
    """The text with each notebook mention outside literal blocks linked; the notebooks it names (their
    stems, in order) and the tables it shows, both outside literal blocks."""
    out, named, tables = [], [], []
    for line, literal in myst_blocks.literal_flags(text, keepends=True):
        if literal:
            out.append(line)
            continue

        def link(m):
            stem = m.group(1)
            if stem not in runs:
                return m.group(0)
            if stem not in named:
                named.append(stem)
            return f"[{m.group(0)}](notebooks/{runs[stem][0][0]}.ipynb)"

        out.append(MENTION.sub(link, line))
        shown = TABLE_FILE.match(line)
        if shown and shown.group(1) not in tables:
            tables.append(shown.group(1))
    return "".join(out), named, tables


def downloads_section(text: str, runs: dict) -> tuple[str, str]:
    """(the text with its notebook mentions linked, the Downloads section to append or '')."""
    text, named, tables = _link_mentions(text, runs)
    if not named and not tables:
        return text, ""
    lines = ["", "", "## Downloads", ""]
    for stem in named:
        pages = ", ".join(f"[{name}](notebooks/{name}.ipynb)" for name, _ in runs[stem])
        lines.append(f"- The notebook {{download}}`{stem}.ipynb <../experiments/{stem}.ipynb>` "
                     f"(executed: {pages})")
        results = sorted({name for _, files in runs[stem] for name in files})
        if results:
            lines.append("  and the results it writes: " + ", ".join(
                f"{{download}}`{name} <../data/results/{name}>`" for name in results))
    if tables:
        lines.append("- The tables shown on this page: " + ", ".join(
            f"{{download}}`{Path(t).name} <{t}>`" for t in tables))
    return text, "\n".join(lines) + "\n"


def _source_read(app, docname, source):
    if docname.startswith("notebooks/") or docname in NOT_CHAPTERS:
        return
    text, section = downloads_section(source[0], _RUNS)
    source[0] = text + section


_RUNS: dict = {}


def _builder_inited(app):
    _RUNS.clear()
    _RUNS.update(_runs())


def _outdated(app, env, added, changed, removed):
    """Every chapter again when the runs or their result files changed since the last build: the
    Downloads sections list them, and Sphinx would otherwise reread only the pages whose text changed."""
    key = json.dumps(_RUNS, sort_keys=True)
    if getattr(env, "parking_downloads_key", None) == key:
        return []
    env.parking_downloads_key = key
    return [d for d in env.found_docs if not d.startswith("notebooks/")]


def setup(app):
    app.connect("builder-inited", _builder_inited)
    app.connect("env-get-outdated", _outdated)
    app.connect("source-read", _source_read)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
