"""Put the workflow's results where the project and the book read them, and nothing else.

Each Snakemake job writes only into its own ``build/runs/NAME/`` (the
notebook's ``output_root``) and ``build/executed/NAME.ipynb``, and lists what
it wrote in ``build/runs/NAME/files.json`` (:data:`.runner.RUN_FILES`);
Snakemake removes the job's outputs when it fails or is interrupted. A run
whose files do not match its list (one deleted or changed since) is not
published: :func:`plan` refuses it by name. The manifest the workflow
writes last (``build/workflow/book.json``) names the runs it completed and
the workflow's own tables and figures. :func:`publish` then makes

* ``data/results/`` the union of the runs' ``data/results/``,
* ``book/generated/`` the union of their ``book/generated/`` and the
  workflow's own files (the timings table, the DAG figure),
* ``book/notebooks/`` their executed notebooks,

copying a file only when its content differs (so Sphinx rebuilds only what
changed), each copy atomic, and removing every file there that no declared
run produced: the results of a removed run, of a failed one, temporary files.
Two runs writing the same file is an error naming both.
"""

from __future__ import annotations

import argparse
import csv
import filecmp
import io
import json
import shutil
import sys
from pathlib import Path

from parking import paths
from parking.errors import PublishError
from parking.io import atomic_path, write_text
from parking.workflow.runner import read_run_files, run_file_problems

MANIFEST = "build/workflow/book.json"


def plan(manifest: Path, results: Path, generated: Path, notebooks: Path) -> dict[Path, Path]:
    """Destination -> source for every file the manifest's runs and the workflow produced."""
    manifest = Path(manifest)
    if not manifest.is_file():
        raise PublishError(f"{manifest} not found: run the workflow first (`make experiments`)")
    data = json.loads(manifest.read_text(encoding="utf-8"))
    base = manifest.parent
    wanted: dict[Path, Path] = {}
    owner: dict[Path, str] = {}

    def add(dst: Path, src: Path, who: str):
        if dst in wanted and wanted[dst] != src:
            raise PublishError(f"{dst} is written by both {owner[dst]} and {who}")
        wanted[dst], owner[dst] = src, who

    for run in data["runs"]:
        root = (base / run["root"]).resolve()
        executed = (base / run["executed"]).resolve()
        if not executed.is_file():
            raise PublishError(f"run {run['name']}: {executed} is missing: run the workflow first")
        # Only a run whose files are all there as it wrote them is published; what else lies in its
        # directory is not the run's.
        problems = run_file_problems(root)
        if problems:
            shown = "; ".join(problems[:3]) + (f"; and {len(problems) - 3} more" if len(problems) > 3 else "")
            raise PublishError(f"run {run['name']} is incomplete: {shown}. `make reproduce` reruns it")
        add(Path(notebooks) / f"{run['name']}.ipynb", executed, run["name"])
        for rel in sorted(read_run_files(root)):
            for sub, dst_dir in (("data/results/", results), ("book/generated/", generated)):
                if rel.startswith(sub):
                    add(Path(dst_dir) / rel[len(sub):], root / rel, run["name"])
    for rel, src in data.get("generated", {}).items():
        add(Path(generated) / rel, (base / src).resolve(), "the workflow")
    return wanted


def publish(manifest=paths.ROOT / MANIFEST, results=paths.RESULTS, generated=paths.BOOK / "generated",
            notebooks=paths.BOOK / "notebooks", notebook_transform=None, table_transform=None) -> dict[str, int]:
    """Make the three directories hold exactly what the manifest's runs produced; counts of what changed.

    ``notebook_transform`` (destination -> notebook JSON, to destination -> bytes) makes the book's copies of
    the executed notebooks (the book polishes them); ``table_transform`` (file name, bytes -> bytes) the book's
    copies of the display tables, ``generated/tables/*.csv`` (the book gives them human headers,
    :func:`parking.studies.display.display_csv`). A file is written only when its bytes change.
    """
    wanted = plan(manifest, results, generated, notebooks)
    pages = {dst: src for dst, src in wanted.items() if dst.parent == Path(notebooks)}
    tables = Path(generated) / "tables"
    copied = removed = 0
    for dst, src in wanted.items():
        if dst in pages:
            continue
        if table_transform is not None and dst.parent == tables and dst.suffix == ".csv":
            data = table_transform(dst.name, src.read_bytes())
            if dst.is_file() and dst.read_bytes() == data:
                continue
            with atomic_path(dst) as tmp:
                tmp.write_bytes(data)
        elif dst.is_file() and filecmp.cmp(src, dst, shallow=False):
            continue
        else:
            with atomic_path(dst) as tmp:
                shutil.copyfile(src, tmp)
        copied += 1
    # The notebooks last: a transform may read the figures just published.
    if notebook_transform is None:
        contents = {dst: src.read_bytes() for dst, src in pages.items()}
    else:
        contents = notebook_transform({dst: json.loads(src.read_text(encoding="utf-8")) for dst, src in pages.items()})
    for dst, data in contents.items():
        if dst.is_file() and dst.read_bytes() == data:
            continue
        with atomic_path(dst) as tmp:
            tmp.write_bytes(data)
        copied += 1
    for top in (Path(results), Path(generated), Path(notebooks)):
        if not top.is_dir():
            continue
        for path in sorted(top.rglob("*"), reverse=True):
            if path.is_dir():
                if not any(path.iterdir()):
                    path.rmdir()
            elif path not in wanted:
                path.unlink()
                removed += 1
    return {"files": len(wanted), "copied": copied, "removed": removed}


def write_manifest(path, names) -> Path:
    """The manifest of the runs ``names`` (build/runs/NAME, build/executed/NAME.ipynb beside ``path``'s
    parent) and the workflow's own files in ``path``'s directory."""
    path = Path(path)
    manifest = {
        "runs": [{"name": n, "root": f"../runs/{n}", "executed": f"../executed/{n}.ipynb"} for n in names],
        "generated": {"tables/reproduce_runs.csv": "reproduce_runs.csv",
                      "figures/workflow_dag.svg": "workflow_dag.svg"},
    }
    return write_text(json.dumps(manifest, indent=1) + "\n", path)


def write_timings(path, runs: list[dict], benchmarks) -> Path:
    """Each run's wall-clock seconds from its Snakemake benchmark file, as a CSV table for the book.

    ``runs``: dicts with ``run``, ``notebook`` and ``exclusive``, in the order of the runs file.
    """
    from parking.workflow.runner import benchmark_seconds

    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["run", "notebook", "exclusive", "seconds"])
    for r in runs:
        writer.writerow([r["run"], r["notebook"], r["exclusive"],
                         round(benchmark_seconds(Path(benchmarks) / f"{r['run']}.tsv"), 1)])
    return write_text(out.getvalue(), path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking.workflow.publish", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    m = sub.add_parser("manifest", help="write the manifest of the runs named")
    m.add_argument("path")
    m.add_argument("names", nargs="*")
    t = sub.add_parser("timings", help="write the timings table from the runs' benchmark files")
    t.add_argument("path")
    t.add_argument("--runs", required=True, help="JSON list of {run, notebook, exclusive}")
    t.add_argument("--benchmarks", required=True)
    p = sub.add_parser("publish", help="copy the manifest's results into data/results and the book")
    p.add_argument("--manifest", default=str(paths.ROOT / MANIFEST))
    args = parser.parse_args(argv)
    if args.command == "manifest":
        write_manifest(args.path, args.names)
    elif args.command == "timings":
        write_timings(args.path, json.loads(args.runs), args.benchmarks)
    else:
        try:
            counts = publish(args.manifest)
        except PublishError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"published {counts['files']} files ({counts['copied']} copied, {counts['removed']} removed)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
