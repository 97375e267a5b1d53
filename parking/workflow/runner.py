"""The runs of ``make reproduce`` and the job that executes one: what Snakemake does not do itself.

``experiments/runs.yaml`` lists the runs: a notebook, the parameters that
override its tagged ``parameters`` cell, an optional name (one notebook can run
several times) and whether it must run alone::

    runs:
      - notebook: 04_table1.ipynb
        parameters: {seed: 0}
      - notebook: 11_performance.ipynb
        exclusive: true

``workflow/Snakefile`` turns each run into one Snakemake rule. Snakemake
decides what is stale, runs jobs two at a time, removes the outputs of a job
that fails or is interrupted, and goes on with the others. This module gives
it three things:

* :func:`load_runs` and :func:`check_parameters`, called while the Snakefile
  is read, before anything runs: a malformed runs file, a run name that is not
  a plain file name, a parameter the notebook does not declare or a value of
  the wrong type (list and dict elements included) stops the workflow with a
  message naming it. Papermill itself only warns.
* :func:`execute`, the job (``python -m parking.workflow.runner``): papermill
  runs the notebook with ``output_root`` set to the job's own directory, on a
  kernel reached over IPC sockets (no unencrypted TCP, no warning about it),
  and prints one line when it starts and one when it ends. A failure prints
  its parameters, the cell that failed and the error, and leaves the partly
  executed notebook and the traceback in ``build/logs``; an interrupt ends the
  job quietly, without a traceback.
* :func:`summary`, the closing report of a workflow run.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import json
import logging
import os
import re
import shutil
import signal
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from parking import paths
from parking.errors import RunError

RUNS_FILE = paths.RUNS_FILE
# A run's name becomes file names under build/: letters, digits, '_', '-', '.', and no '..'.
NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


@dataclass(frozen=True)
class Run:
    notebook: Path
    name: str
    parameters: dict = field(default_factory=dict)
    exclusive: bool = False


def load_runs(path=RUNS_FILE) -> list[Run]:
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
        if not NAME.match(name) or ".." in name:
            raise RunError(f"{where}: the name {name!r} is not a plain file name (letters, digits, '_', '-', "
                           f"'.', starting with a letter or digit, no '..'): it names files under build/")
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


# ---------------------------------------------------------------- parameter types

_SCALARS = {"int": int, "float": float, "str": str, "bool": bool}


def _type_name(value) -> str:
    return type(value).__name__


def _like(value, default) -> bool:
    """``value`` has the shape of ``default``: the same scalar type (an int does for a float), and for a
    list or dict, elements each like one of the default's elements (anything, when the default is empty)."""
    if default is None:
        return True
    if isinstance(default, bool) or isinstance(value, bool):
        return isinstance(value, bool) and isinstance(default, bool)
    if isinstance(default, float):
        return isinstance(value, (int, float))
    if isinstance(default, (list, tuple)):
        return isinstance(value, (list, tuple)) and (
            not default or all(any(_like(v, d) for d in default) for v in value))
    if isinstance(default, dict):
        return isinstance(value, dict) and (
            not default or all(any(_like(k, d) for d in default) and any(_like(v, d) for d in default.values())
                               for k, v in value.items()))
    return isinstance(value, type(default))


def _annotated(value, node) -> bool | None:
    """``value`` matches the annotation ``node`` (``int``, ``list[int]``, ``dict[str, list[float]]``,
    ``int | None``, ...); None when the annotation is not one of these."""
    if isinstance(node, ast.Name):
        if node.id in _SCALARS:
            kind = _SCALARS[node.id]
            return _like(value, kind())
        if node.id in ("list", "tuple"):
            return isinstance(value, (list, tuple))
        if node.id == "dict":
            return isinstance(value, dict)
        return None
    if isinstance(node, ast.Constant) and node.value is None:
        return value is None
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitOr):
        left, right = _annotated(value, node.left), _annotated(value, node.right)
        return None if left is None or right is None else left or right
    if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name):
        args = node.slice.elts if isinstance(node.slice, ast.Tuple) else [node.slice]
        if node.value.id in ("list", "tuple") and len(args) == 1 or node.value.id == "tuple":
            if not isinstance(value, (list, tuple)):
                return False
            if node.value.id == "tuple" and len(args) > 1:
                if len(args) != len(value):
                    return False
                checks = [_annotated(v, a) for v, a in zip(value, args)]
            else:
                checks = [_annotated(v, args[0]) for v in value]
            return None if None in checks else all(checks)
        if node.value.id == "dict" and len(args) == 2:
            if not isinstance(value, dict):
                return False
            checks = [c for k, v in value.items() for c in (_annotated(k, args[0]), _annotated(v, args[1]))]
            return None if None in checks else all(checks)
    return None


def check_parameters(run: Run) -> dict:
    """The notebook's parameters as the run will set them: its declared defaults, overridden by the run's.

    A value must match the parameter's annotation when the parameters cell gives one (``slots: list[int] =
    []``), or else have the shape of its default: the same type, and for a list or dict, elements of the
    types of the default's elements. Raises :class:`RunError` naming any parameter the notebook does not
    declare or whose value does not fit.
    """
    import papermill

    try:
        declared = papermill.inspect_notebook(str(run.notebook))
    except Exception as exc:  # noqa: BLE001 - an unreadable notebook is the run's problem, named
        raise RunError(f"{run.name}: cannot read the parameters of {run.notebook}: {exc}") from None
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
        spec = declared[name]
        annotation = spec.get("inferred_type_name") or "None"
        if annotation != "None":
            try:
                ok = _annotated(value, ast.parse(annotation, mode="eval").body)
            except SyntaxError:
                ok = None
            if ok is False:
                raise RunError(f"{run.name}: parameter {name!r} must be {annotation}, got {value!r}")
            if ok is True:
                continue
        try:
            default = ast.literal_eval(spec["default"])
        except (ValueError, SyntaxError):
            continue  # a default computed by code: nothing to compare with
        if not _like(value, default):
            raise RunError(f"{run.name}: parameter {name!r} must be {_type_name(default)} like its default "
                           f"{spec['default']}, got {_type_name(value)} {value!r}")
    effective = {}
    for name, spec in declared.items():
        try:
            effective[name] = ast.literal_eval(spec["default"])
        except (ValueError, SyntaxError):
            effective[name] = spec["default"]  # computed by code: its source text
    effective.update(run.parameters)
    return effective


# ---------------------------------------------------------------- the job


@contextlib.contextmanager
def _ipc_kernel_manager(stderr_path: Path):
    """A kernel manager class whose kernels listen on IPC sockets in a private temporary directory and
    write their own messages (not the notebook's output) to ``stderr_path``."""
    from jupyter_client.manager import AsyncKernelManager
    from traitlets import default

    with tempfile.TemporaryDirectory(prefix="parking-kernel-") as sockets, \
            open(stderr_path, "w", encoding="utf-8") as stderr:
        class IPCKernelManager(AsyncKernelManager):
            @default("transport")
            def _default_transport(self):
                return "ipc"

            @default("ip")
            def _default_ip(self):
                return os.path.join(sockets, "kernel")

            async def _async_pre_start_kernel(self, **kw):
                kw.setdefault("stderr", stderr)
                return await super()._async_pre_start_kernel(**kw)

        yield IPCKernelManager


def _first_line(source: str) -> str:
    lines = [line for line in source.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    return lines[0].strip() if lines else ""


# IPython colours its tracebacks; the logs are read in editors and CI pages, which show the codes as noise.
ANSI = re.compile(r"\x1b\[[0-9;?]*[ -/]*[@-~]")


def strip_ansi(text: str) -> str:
    return ANSI.sub("", text)


def raising_line(source: str, traceback_text: str) -> tuple[int, str] | None:
    """The line of the cell that raised (its number in the cell, its text), from IPython's traceback.

    IPython names a cell's frame ``Cell In[N], line K``; the last such frame is the one in the failing
    cell (a deeper frame, in the package, comes after it as ``File ...``). None when the traceback
    names no line of the cell (a syntax error, a kernel that died).
    """
    found = re.findall(r"Cell In\[\d*\], line (\d+)", strip_ansi(traceback_text))
    lines = source.splitlines()
    if not found or not 1 <= int(found[-1]) <= len(lines):
        return None
    number = int(found[-1])
    return number, lines[number - 1].strip()


def where_raised(traceback_text: str) -> str:
    """``FILE, line N`` of the innermost frame outside the notebook, when the error came from a module."""
    text = strip_ansi(traceback_text)
    frames = re.findall(r"^File (\S+?):(\d+), in ", text, re.M) or re.findall(r'File "([^"]+)", line (\d+)', text)
    last_cell = text.rfind("Cell In[")
    if not frames or last_cell < 0 or text.rfind(f"{frames[-1][0]}:{frames[-1][1]}") < last_cell:
        return ""
    path, line = frames[-1]
    with contextlib.suppress(ValueError):
        path = str(Path(path).resolve().relative_to(paths.ROOT))
    return f"{path}, line {line}"


def _strip_ansi_file(path: Path) -> None:
    with contextlib.suppress(OSError):
        text = path.read_text(encoding="utf-8", errors="replace")
        if ANSI.search(text):
            path.write_text(strip_ansi(text), encoding="utf-8")


# ---------------------------------------------------------------- the run's own record of its files

#: Written into a run's directory when its notebook has finished: every file the run wrote, with its size
#: and SHA-256. It is the job's declared output; the Snakefile declares any listed file that has gone
#: missing as an output too (so Snakemake reruns the job and names the file), and publishing refuses a
#: run whose files do not match it.
RUN_FILES = "files.json"


def _sha256(path: Path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_run_files(root) -> Path:
    """Record every file under ``root`` (but the record itself) in ``root/files.json``, atomically."""
    from parking.io import write_text

    root = Path(root)
    files = {str(p.relative_to(root)): {"bytes": p.stat().st_size, "sha256": _sha256(p)}
             for p in sorted(root.rglob("*")) if p.is_file() and p.name != RUN_FILES}
    return write_text(json.dumps({"files": files}, indent=1, sort_keys=True) + "\n", root / RUN_FILES)


def read_run_files(root) -> dict[str, dict] | None:
    """The files a run recorded (relative path -> size and hash); None when it has no readable record."""
    try:
        data = json.loads((Path(root) / RUN_FILES).read_text(encoding="utf-8"))
        files = data["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return files if isinstance(files, dict) else None


def missing_run_files(root) -> list[Path]:
    """The files a run's record lists that are no longer there (cheap: no hashing, for the Snakefile)."""
    root = Path(root)
    return [root / rel for rel in sorted(read_run_files(root) or {}) if not (root / rel).is_file()]


def run_file_problems(root) -> list[str]:
    """What does not match a run's record: the record missing or unreadable, a file missing or changed."""
    root = Path(root)
    files = read_run_files(root)
    if files is None:
        return [f"{root / RUN_FILES} is missing or unreadable"]
    problems = []
    for rel, meta in sorted(files.items()):
        path = root / rel
        if not path.is_file():
            problems.append(f"{path} is missing")
        elif path.stat().st_size != meta.get("bytes") or _sha256(path) != meta.get("sha256"):
            problems.append(f"{path} changed after its run wrote it")
    return problems


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def _ignore_interrupts():
    """Once a job is being stopped, a second signal (Snakemake follows Ctrl-C with SIGTERM) must not cut
    its cleanup short: the log that says it was interrupted, the removal of its partial outputs."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)


def execute(notebook, name: str, parameters: dict, root, executed, log=None, out=sys.stdout) -> int:
    """Run one notebook with papermill into ``root`` (its ``output_root``); the exit status of the job.

    0: done. 1: the notebook failed; the message names the run, its parameters, the cell and the error,
    the traceback goes to ``log`` and the partly executed notebook beside it as ``NAME.failed.ipynb``.
    130: interrupted. On anything but success ``root`` and ``executed`` are removed.
    """
    import papermill
    from papermill.exceptions import PapermillExecutionError

    notebook, root, executed = Path(notebook), Path(root), Path(executed)
    log = Path(log) if log else executed.with_suffix(".log")
    failed_copy = log.with_name(f"{name}.failed.ipynb")
    for stale in (log, failed_copy):
        stale.unlink(missing_ok=True)
    log.parent.mkdir(parents=True, exist_ok=True)
    # A job starts from an empty directory: nothing an earlier run left there (a cache, a file it no longer
    # writes) can pass for this run's output.
    shutil.rmtree(root, ignore_errors=True)
    root.mkdir(parents=True, exist_ok=True)
    executed.parent.mkdir(parents=True, exist_ok=True)
    # Two notebooks share two cores: a multithreaded BLAS in each would only fight the other.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    signal.signal(signal.SIGTERM, _raise_interrupt)
    given = dict(parameters)
    parameters = dict(parameters, output_root=str(root.resolve()))
    scheduler = os.environ.get("PARKING_DASK_SCHEDULER", "")
    if scheduler and "scheduler" in papermill.inspect_notebook(str(notebook)):
        parameters["scheduler"] = scheduler
    t0 = time.perf_counter()
    print(f"started  {name} ({notebook.name})", file=out, flush=True)
    status, message = 1, ""
    try:
        with _ipc_kernel_manager(log.with_name(f"{name}.kernel.log")) as manager:
            try:
                papermill.execute_notebook(str(notebook.resolve()), str(executed), parameters=parameters,
                                           cwd=str(notebook.parent), progress_bar=False, log_output=False,
                                           kernel_manager_class=manager)
            finally:
                _strip_ansi_file(log.with_name(f"{name}.kernel.log"))
        status = 0
    except KeyboardInterrupt:
        _ignore_interrupts()
        status, message = 130, f"interrupted {name}"
        # Ctrl-C reaches the kernel too, and when it dies first nbclient's cell task ends in DeadKernelError,
        # which asyncio reports with a traceback ("Task exception was never retrieved") as the process exits.
        # That death is the interrupt's own doing, already named in the message: not worth a traceback.
        logging.getLogger("asyncio").setLevel(logging.CRITICAL)
    except PapermillExecutionError as exc:
        trace = strip_ansi("\n".join(exc.traceback) if isinstance(exc.traceback, list) else str(exc.traceback))
        line = raising_line(exc.source, trace)
        if line:
            cell = f"cell {exc.cell_index}, line {line[0]}: `{line[1]}`"
        else:
            cell = f"cell {exc.cell_index}" + (f" `{_first_line(exc.source)}`" if _first_line(exc.source) else "")
        inner = where_raised(trace)
        message = f"{exc.ename}: {exc.evalue}".strip()
        message = (f"FAILED   {name} ({notebook.name}) with parameters {json.dumps(given, sort_keys=True)}\n"
                   f"         in {cell}" + (f"\n         raised at {inner}" if inner else "") + f"\n         {message}")
        log.write_text(trace + "\n", encoding="utf-8")
    except Exception as exc:  # noqa: BLE001 - a kernel that died, an unreadable notebook: named, not a traceback
        message = (f"FAILED   {name} ({notebook.name}) with parameters {json.dumps(given, sort_keys=True)}\n"
                   f"         {type(exc).__name__}: {exc}")
        log.write_text(strip_ansi(traceback.format_exc()), encoding="utf-8")
    if status == 0:
        try:
            write_run_files(root)
        except KeyboardInterrupt:
            _ignore_interrupts()
            status, message = 130, f"interrupted {name}"
    seconds = time.perf_counter() - t0
    if status == 0:
        log.write_text(f"finished {name} in {seconds:.1f} s\n", encoding="utf-8")
        print(f"finished {name} in {seconds:.1f} s", file=out, flush=True)
        return 0
    if status == 130:
        log.write_text(message + "\n", encoding="utf-8")
    if status == 1 and executed.is_file():
        shutil.move(executed, failed_copy)
        message += f"\n         the notebook as it failed: {failed_copy}; the traceback: {log}"
    executed.unlink(missing_ok=True)
    shutil.rmtree(root, ignore_errors=True)
    print(message, file=sys.stderr, flush=True)
    return status


# ---------------------------------------------------------------- the closing report


def benchmark_seconds(path) -> float:
    """Wall-clock seconds from a Snakemake benchmark file (NaN if there is none)."""
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
        return float(dict(zip(lines[0].split("\t"), lines[1].split("\t")))["s"])
    except (OSError, IndexError, KeyError, ValueError):
        return float("nan")


def summary(runs: list[Run], build: Path, since: float, due: set[str] | None = None) -> str:
    """One line per run: run now (with its time), up to date, failed, interrupted or not run; and a count.

    ``due``: the names of the runs this invocation was to run; one of them that did not run is "not run",
    whatever an earlier run left behind (None: every run with an executed notebook counts as up to date).
    """
    lines, counts = [], {"ran": 0, "up to date": 0, "FAILED": 0, "interrupted": 0, "not run": 0}
    for run in runs:
        executed = build / "executed" / f"{run.name}.ipynb"
        log = build / "logs" / f"{run.name}.log"
        bench = build / "benchmarks" / f"{run.name}.tsv"
        if not executed.is_file() and log.is_file() and log.stat().st_mtime >= since:
            interrupted = log.read_text(encoding="utf-8", errors="replace").startswith("interrupted")
            status, seconds = "interrupted" if interrupted else "FAILED", ""
        elif executed.is_file() and bench.is_file() and bench.stat().st_mtime >= since:
            status, seconds = "ran", f"{benchmark_seconds(bench):7.1f} s"
        elif executed.is_file() and (due is None or run.name not in due):
            status, seconds = "up to date", ""
        else:
            status, seconds = "not run", ""
        counts[status] += 1
        lines.append(f"  {run.name:<28} {status:<11} {seconds}")
    lines.append(", ".join(f"{n} {k}" for k, n in counts.items() if n) + f" ({len(runs)} runs)")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking.workflow.runner",
                                     description="Execute one run of the workflow (a Snakemake job).")
    parser.add_argument("--notebook", required=True)
    parser.add_argument("--name", required=True)
    parser.add_argument("--parameters", default="{}", help="the run's parameters as JSON")
    parser.add_argument("--root", required=True, help="output_root: where the notebook writes its results")
    parser.add_argument("--executed", required=True, help="the executed notebook")
    parser.add_argument("--log", default=None, help="the traceback of a failure goes here")
    args = parser.parse_args(argv)
    try:
        parameters = json.loads(args.parameters)
    except ValueError as exc:
        parser.error(f"--parameters is not JSON: {exc}")
    try:
        return execute(args.notebook, args.name, parameters, args.root, args.executed, args.log)
    except KeyboardInterrupt:  # before the job's own handler was in place, or a second signal in it
        _ignore_interrupts()
        message = f"interrupted {args.name}"
        if args.log:
            with contextlib.suppress(OSError):
                Path(args.log).parent.mkdir(parents=True, exist_ok=True)
                Path(args.log).write_text(message + "\n", encoding="utf-8")
        print(message, file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
