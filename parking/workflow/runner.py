"""Run the experiment notebooks through papermill on Dask: the engine of ``make reproduce``.

``experiments/runs.yaml`` lists the runs: a notebook, the parameters that
override its tagged ``parameters`` cell, and whether it must run alone (a
timing benchmark should not share the two cores with anything else)::

    runs:
      - notebook: 05_table1.ipynb
        parameters: {seed: 0}
      - notebook: 02_performance.ipynb
        exclusive: true

Before anything runs, every run's parameters are checked against its
notebook's parameters cell (papermill itself only warns): an unknown name or
a value of the wrong type stops the whole job with a message naming it.

Runs then execute as tasks on ``dask.distributed``: a local cluster that the
runner starts itself by default (two worker processes, nothing to set up), or
the cluster at ``--scheduler tcp://host:8786``. Shared
runs go first, as many at a time as the cluster has threads, then the
exclusive ones, one by one. A failed run stops nothing else: its partly
executed notebook is kept as ``<name>.failed.ipynb``, and the job ends with a
summary naming each failure, its parameters and its error, and exit status 1.

An executed notebook is written to a temporary file and moved into place
when complete, so an interrupted job leaves no half-written notebook. Beside
it a stamp records a hash of the run's inputs (the notebook, its parameters,
the package's source and the data it reads); a rerun skips every run whose
stamp matches, unless ``--force``.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import json
import os
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .. import paths
from .results import atomic_path, write_text

RUNS_FILE = paths.RUNS_FILE
EXECUTED = paths.EXECUTED
# What a notebook's results depend on besides the notebook and its parameters.
INPUT_GLOBS = ("parking/**/*.py", "data/scenes/**/*", "data/paper/**/*", "data/benchmarks/**/*")


class RunError(ValueError):
    """A runs file or a run's parameters that cannot be used, with a message that says why."""


@dataclass(frozen=True)
class Run:
    notebook: Path
    name: str
    parameters: dict = field(default_factory=dict)
    exclusive: bool = False

    @property
    def executed(self) -> Path:
        return EXECUTED / f"{self.name}.ipynb"


def load_runs(path=RUNS_FILE, executed_dir: Path | None = None) -> list[Run]:
    """The runs listed in a YAML file, with notebook paths resolved beside it."""
    path = Path(path)
    if not path.is_file():
        raise RunError(f"runs file not found: {path}")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise RunError(f"{path}: malformed YAML: {exc}") from None
    if not isinstance(raw, dict) or not isinstance(raw.get("runs"), list):
        raise RunError(f"{path}: expected a mapping with a list under 'runs'")
    unknown_top = set(raw) - {"runs"}
    if unknown_top:
        raise RunError(f"{path}: unknown key(s) {sorted(unknown_top)}; only 'runs' is allowed")
    runs, names = [], set()
    for i, entry in enumerate(raw["runs"], start=1):
        where = f"{path.name}: run {i}"
        if not isinstance(entry, dict) or "notebook" not in entry:
            raise RunError(f"{where}: each run needs a 'notebook'")
        unknown = set(entry) - {"notebook", "name", "parameters", "exclusive"}
        if unknown:
            raise RunError(f"{where}: unknown key(s) {sorted(unknown)}")
        notebook = (path.parent / str(entry["notebook"])).resolve()
        if not notebook.is_file():
            raise RunError(f"{where}: notebook not found: {notebook}")
        name = str(entry.get("name") or notebook.stem)
        if name in names:
            raise RunError(f"{where}: the name {name!r} is used twice; give one run a 'name'")
        names.add(name)
        params = entry.get("parameters") or {}
        if not isinstance(params, dict):
            raise RunError(f"{where}: 'parameters' must be a mapping")
        exclusive = entry.get("exclusive", False)
        if not isinstance(exclusive, bool):
            raise RunError(f"{where}: 'exclusive' must be true or false")
        runs.append(Run(notebook, name, dict(params), exclusive))
    return runs


def _type_name(value) -> str:
    return type(value).__name__


def _compatible(value, default) -> bool:
    if default is None:
        return True
    if isinstance(default, bool) or isinstance(value, bool):
        return isinstance(value, bool) and isinstance(default, bool)
    if isinstance(default, float):
        return isinstance(value, (int, float))
    if isinstance(default, (list, tuple)):
        return isinstance(value, (list, tuple))
    return isinstance(value, type(default))


def check_parameters(run: Run) -> dict:
    """The notebook's parameters as the run will set them: its declared defaults, overridden by the run's.

    Raises :class:`RunError` naming any parameter the notebook does not declare or whose type differs.
    """
    import papermill

    declared = papermill.inspect_notebook(str(run.notebook))
    if not declared:
        if run.parameters:
            raise RunError(f"{run.name}: {run.notebook.name} has no cell tagged 'parameters' to receive "
                           f"{sorted(run.parameters)}")
        return {}
    unknown = sorted(set(run.parameters) - set(declared))
    if unknown:
        raise RunError(f"{run.name}: unknown parameter(s) {unknown} for {run.notebook.name}; "
                       f"it declares {sorted(declared)}")
    for name, value in run.parameters.items():
        try:
            default = ast.literal_eval(declared[name]["default"])
        except (ValueError, SyntaxError):
            continue  # a default computed by code: nothing to compare with
        if not _compatible(value, default):
            raise RunError(f"{run.name}: parameter {name!r} must be {_type_name(default)} like its default "
                           f"{declared[name]['default']}, got {_type_name(value)} {value!r}")
    effective = {}
    for name, spec in declared.items():
        try:
            effective[name] = ast.literal_eval(spec["default"])
        except (ValueError, SyntaxError):
            effective[name] = spec["default"]  # computed by code: its source text
    effective.update(run.parameters)
    return effective


def _hash_inputs(h, root: Path, globs=INPUT_GLOBS) -> None:
    files = sorted({p for pattern in globs for p in root.glob(pattern) if p.is_file()})
    for p in files:
        if "__pycache__" in p.parts:
            continue
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())


def source_hash(root: Path = paths.ROOT, globs=INPUT_GLOBS) -> str:
    """A hash of what every result depends on besides a notebook and its parameters: the package's source and
    the data files it reads (``INPUT_GLOBS``). Also the key of the robustness study's cached trials."""
    h = hashlib.sha256()
    _hash_inputs(h, Path(root), globs)
    return h.hexdigest()


def inputs_hash(run: Run, root: Path = paths.ROOT) -> str:
    """A hash of everything the run's results depend on."""
    h = hashlib.sha256()
    h.update(run.notebook.read_bytes())
    h.update(json.dumps(run.parameters, sort_keys=True).encode())
    _hash_inputs(h, root)
    return h.hexdigest()


def _stamp(run: Run, executed_dir: Path) -> Path:
    return executed_dir / f"{run.name}.stamp.json"


def up_to_date(run: Run, key: str, executed_dir: Path) -> bool:
    stamp = _stamp(run, executed_dir)
    if not (stamp.is_file() and (executed_dir / f"{run.name}.ipynb").is_file()):
        return False
    try:
        return json.loads(stamp.read_text(encoding="utf-8")).get("inputs") == key
    except (OSError, ValueError):
        return False


def execute(run: Run, key: str, executed_dir: str, kernel: str = "python3") -> dict:
    """Execute one run (on a Dask worker); never raises: the outcome is in the returned dict."""
    import papermill

    executed_dir = Path(executed_dir)
    executed_dir.mkdir(parents=True, exist_ok=True)
    final = executed_dir / f"{run.name}.ipynb"
    failed = executed_dir / f"{run.name}.failed.ipynb"
    t0 = time.perf_counter()
    outcome = {"name": run.name, "notebook": run.notebook.name, "parameters": run.parameters, "ok": False,
               "error": "", "seconds": 0.0, "skipped": False}
    try:
        with atomic_path(final) as tmp:
            try:
                papermill.execute_notebook(str(run.notebook), str(tmp), parameters=run.parameters,
                                           cwd=str(run.notebook.parent), kernel_name=kernel,
                                           progress_bar=False, log_output=False)
            except BaseException:
                if tmp.is_file():
                    os.replace(tmp, failed)
                raise
        failed.unlink(missing_ok=True)
        outcome["ok"] = True
        outcome["seconds"] = time.perf_counter() - t0
        write_text(json.dumps({"inputs": key, "parameters": run.parameters, "seconds": outcome["seconds"]},
                              sort_keys=True), _stamp(run, executed_dir))
    except Exception as exc:  # noqa: BLE001 - every failure is reported, none stops the job
        ename = getattr(exc, "ename", type(exc).__name__)
        evalue = getattr(exc, "evalue", str(exc))
        outcome["error"] = f"{ename}: {evalue}".strip()
        outcome["traceback"] = traceback.format_exc(limit=3)
    if not outcome["ok"]:
        outcome["seconds"] = time.perf_counter() - t0
    return outcome


def _client(scheduler: str | None, workers: int):
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler, timeout="20s"), None
    # Worker processes, not threads: papermill changes the working directory of the process it runs in
    # for as long as a notebook runs, so two notebooks in one process would trip over each other.
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    return Client(cluster), cluster


def run_all(runs: list[Run], scheduler: str | None = None, workers: int = 2, force: bool = False,
            executed_dir: Path = EXECUTED, progress: bool = True, log=print) -> list[dict]:
    """Check, then execute every run that is not up to date; return one outcome dict per run."""
    from distributed import as_completed
    from tqdm import tqdm

    for run in runs:
        check_parameters(run)
    executed_dir = Path(executed_dir)
    outcomes, todo = [], []
    for run in runs:
        key = inputs_hash(run)
        if not force and up_to_date(run, key, executed_dir):
            outcomes.append({"name": run.name, "notebook": run.notebook.name, "parameters": run.parameters,
                             "ok": True, "error": "", "seconds": 0.0, "skipped": True})
        else:
            todo.append((run, key))
    if not todo:
        return outcomes
    client, cluster = _client(scheduler, workers)
    try:
        bar = tqdm(total=len(todo), desc="notebooks", unit="run", disable=not progress, file=sys.stderr)
        for batch in ([t for t in todo if not t[0].exclusive], [t for t in todo if t[0].exclusive]):
            exclusive = bool(batch) and batch[0][0].exclusive
            pending = list(batch)
            while pending:
                now, pending = (pending[:1], pending[1:]) if exclusive else (pending, [])
                futures = [client.submit(execute, run, key, str(executed_dir), key=f"run-{run.name}-{key[:12]}",
                                         pure=False) for run, key in now]
                for future in as_completed(futures):
                    outcome = future.result()
                    outcomes.append(outcome)
                    bar.set_postfix_str(f"{outcome['name']} {'ok' if outcome['ok'] else 'FAILED'}")
                    bar.update(1)
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    order = {run.name: i for i, run in enumerate(runs)}
    return sorted(outcomes, key=lambda o: order[o["name"]])


def timings(runs: list[Run], executed_dir: Path = EXECUTED) -> list[dict]:
    """How long each run's last successful execution took (from its stamp), for the book."""
    rows = []
    for run in runs:
        stamp = _stamp(run, executed_dir)
        try:
            seconds = float(json.loads(stamp.read_text(encoding="utf-8")).get("seconds", "nan"))
        except (OSError, ValueError):
            seconds = float("nan")
        rows.append({"run": run.name, "notebook": run.notebook.name, "exclusive": run.exclusive,
                     "seconds": round(seconds, 1)})
    return rows


def summary(outcomes: list[dict]) -> str:
    lines = []
    for o in outcomes:
        status = "skipped (up to date)" if o["skipped"] else ("ok" if o["ok"] else "FAILED")
        lines.append(f"  {o['name']:<28} {status:<22} {o['seconds']:7.1f} s")
    failures = [o for o in outcomes if not o["ok"]]
    for o in failures:
        lines.append(f"FAILED {o['name']} ({o['notebook']}) with parameters {json.dumps(o['parameters'])}:\n"
                     f"    {o['error']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking.workflow.runner", description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", default=str(RUNS_FILE), help="the YAML file listing the runs")
    parser.add_argument("--scheduler", default=os.environ.get("SCHEDULER") or None,
                        help="address of a running Dask scheduler (default: a local cluster of two worker processes)")
    parser.add_argument("--workers", type=int, default=2, help="notebooks at a time on the local cluster")
    parser.add_argument("--only", nargs="*", default=None, help="run only these names")
    parser.add_argument("--force", action="store_true", help="rerun even when the inputs have not changed")
    parser.add_argument("--executed-dir", default=str(EXECUTED), help="where executed notebooks go")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--timings", default="", help="write each run's last execution time to this CSV")
    args = parser.parse_args(argv)
    # Two notebooks share two cores: a multithreaded BLAS in each would only fight the other.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    try:
        args.executed_dir = str(Path(args.executed_dir).resolve())
        if args.timings:
            args.timings = str(Path(args.timings).resolve())
        runs = load_runs(args.runs)
        if args.only is not None:
            unknown = sorted(set(args.only) - {r.name for r in runs})
            if unknown:
                raise RunError(f"--only: no run named {unknown}; the runs are {[r.name for r in runs]}")
            runs = [r for r in runs if r.name in args.only]
        t0 = time.perf_counter()
        outcomes = run_all(runs, args.scheduler, args.workers, args.force, Path(args.executed_dir),
                           progress=not args.no_progress)
    except RunError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(summary(outcomes))
    failed = [o for o in outcomes if not o["ok"]]
    wall_s = time.perf_counter() - t0
    print(f"{len(outcomes) - len(failed)} of {len(outcomes)} runs ok in {wall_s:.1f} s"
          + (f"; {len(failed)} failed" if failed else ""))
    if args.timings:
        import pandas as pd

        from .results import write_csv

        table = pd.DataFrame(timings(runs, Path(args.executed_dir)))
        write_csv(table, args.timings)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
