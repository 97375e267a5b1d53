"""The pipeline (workflow/Snakefile on Snakemake): runs and parameters checked, exactly the stale jobs rerun,
interrupts and failures leave nothing behind, the book holds what the declared runs produced.

The tests that run Snakemake itself (a few seconds to a minute each) are marked ``slow``: `make test` leaves
them out, `make test-slow`, `make test-all` and CI run them.

The workflow tests run the real Snakefile on stand-ins in a temporary directory: a two-module package
(``standin.plotting``, ``standin.model``), three small notebooks, lot files, and a runs file.
"""

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import nbformat
import pandas as pd
import pytest

import parking
from parking import paths
from parking.studies import records
from parking.workflow import deps, publish, runner
from parking.io import atomic_path, write_csv

ROOT = Path(__file__).resolve().parent.parent
SNAKEFILE = ROOT / "workflow" / "Snakefile"


def _notebook(path: Path, body: str, parameters: str):
    nb = nbformat.v4.new_notebook()
    params = nbformat.v4.new_code_cell(parameters)
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params, nbformat.v4.new_code_cell(body)]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


DRAWS = """from pathlib import Path
from standin import plotting
out = Path(output_root)
(out / "book/generated/figures").mkdir(parents=True, exist_ok=True)
plotting.draw(out / "book/generated/figures/fig.png")
(out / "data/results").mkdir(parents=True, exist_ok=True)
(out / "data/results/draws.csv").write_text(f"n\\n{n}\\n")"""

LOT = """from pathlib import Path
import time
from standin import model
lot = Path(lot_name) if lot_name.endswith(".toml") else Path("scenes") / f"{lot_name}_lot.toml"
out = Path(output_root)
(out / "data/results").mkdir(parents=True, exist_ok=True)
(out / f"data/results/lot_{tag}.csv").write_text(f"v\\n{model.value(lot.read_text())}\\n")
time.sleep(delay)"""

FAILS = """from pathlib import Path
out = Path(output_root)
(out / "data/results").mkdir(parents=True, exist_ok=True)
(out / "data/results/partial.csv").write_text("half a table")
x = 41
raise ValueError(f"the answer is not {x}")"""

RUNS = """runs:
  - notebook: draws.ipynb
  - notebook: lot.ipynb
    name: lot_paper
  - notebook: lot.ipynb
    name: lot_mine
    parameters: {lot_name: elsewhere/my_lot.toml, tag: b}
"""


def _project(d: Path, runs: str = RUNS) -> Path:
    (d / "standin").mkdir(parents=True)
    (d / "standin" / "__init__.py").write_text("")
    (d / "standin" / "plotting.py").write_text("# drawing\ndef draw(path):\n    path.write_text('figure')\n")
    (d / "standin" / "model.py").write_text("def value(lot_text):\n    return len(lot_text)\n")
    (d / "scenes").mkdir()
    (d / "scenes" / "paper_lot.toml").write_text("slots = 14\n")
    (d / "elsewhere").mkdir()
    (d / "elsewhere" / "my_lot.toml").write_text("slots = 3\n")
    (d / "constraints.txt").write_text("standin==1\n")
    _notebook(d / "draws.ipynb", DRAWS, 'n = 1\noutput_root = ""')
    _notebook(d / "lot.ipynb", LOT, 'lot_name = "paper"\ntag = "a"\ndelay = 0.0\nslots: list[int] = []\n'
                                     'output_root = ""')
    _notebook(d / "fails.ipynb", FAILS, 'output_root = ""')
    (d / "runs.yaml").write_text(runs)
    return d


def _config(d: Path) -> list[str]:
    return ["-d", str(d), "--config", f"runs={d / 'runs.yaml'}", f"src={d}", "package=standin", f"data={d}",
            f"scenes={d / 'scenes'}", f"constraints={d / 'constraints.txt'}"]


def _env():
    return dict(os.environ, PYTHONPATH=str(ROOT))


def pipeline(d: Path, *args, check=True) -> subprocess.CompletedProcess:
    """`make experiments` on the stand-ins: the launcher, its quiet log, its exit status."""
    proc = subprocess.run([sys.executable, "-m", "parking.workflow.pipeline", "--cores", "2", *args,
                           *_config(d)], capture_output=True, text=True, env=_env(), timeout=300)
    if check:
        assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def would_run(d: Path, *args) -> dict[str, int]:
    """The jobs a dry run (`snakemake -n`) lists, by rule: what would rerun now."""
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "-n", "--quiet", "rules",
                           "host", "--cores", "2", *args, *_config(d)], capture_output=True, text=True,
                          env=_env(), timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    text = proc.stdout + proc.stderr
    if "Nothing to be done" in text:
        return {}
    table = text.split("Job stats:", 1)[1].split("total", 1)[0]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M)}


def published(d: Path) -> dict:
    return publish.publish(d / publish.MANIFEST, d / "data" / "results", d / "book" / "generated",
                           d / "book" / "notebooks")


def _files(top: Path) -> set[str]:
    return {str(p.relative_to(top)) for p in top.rglob("*") if p.is_file()}


BOOKKEEPING = {"timings": 1, "book_inputs": 1, "all": 1}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A stand-in project run once through the pipeline."""
    d = _project(tmp_path_factory.mktemp("workflow"))
    proc = pipeline(d)
    return d, proc.stdout


# ---------------------------------------------------------------- runs file and parameters


def _runs(tmp_path, text):
    path = tmp_path / "runs.yaml"
    path.write_text(text)
    return path


@pytest.fixture
def tiny(tmp_path):
    _notebook(tmp_path / "writes.ipynb", "print(n)",
              'n = 1\nlabel = "a"\nvalues = [1, 2]\nratio = 0.5\npairs = [[1, "forward"]]\n'
              'table = {"a": [1]}\nslots: list[int] = []\noutput_root = ""')
    return tmp_path


def test_load_runs_errors_name_the_problem(tiny):
    with pytest.raises(runner.RunError, match="runs file not found"):
        runner.load_runs(tiny / "nope.yaml")
    with pytest.raises(runner.RunError, match="malformed YAML"):
        runner.load_runs(_runs(tiny, "runs: [\n"))
    with pytest.raises(runner.RunError, match="notebook not found"):
        runner.load_runs(_runs(tiny, "runs:\n  - notebook: missing.ipynb\n"))
    with pytest.raises(runner.RunError, match=r"unknown key\(s\) \['colour'\]"):
        runner.load_runs(_runs(tiny, "runs:\n  - notebook: writes.ipynb\n    colour: red\n"))
    with pytest.raises(runner.RunError, match="used twice"):
        runner.load_runs(_runs(tiny, "runs:\n  - notebook: writes.ipynb\n  - notebook: writes.ipynb\n"))
    with pytest.raises(runner.RunError, match="'exclusive' must be true or false"):
        runner.load_runs(_runs(tiny, "runs:\n  - notebook: writes.ipynb\n    exclusive: maybe\n"))
    for evil in ("../../../tmp/evil_run", "a/b", "..", ".hidden", "x..y", "with space"):
        with pytest.raises(runner.RunError, match="not a plain file name"):
            runner.load_runs(_runs(tiny, f"runs:\n  - notebook: writes.ipynb\n    name: {json.dumps(evil)}\n"))


@pytest.mark.parametrize("params, message", [
    ({"m": 3}, r"unknown parameter\(s\) \['m'\]"),
    ({"n": "three"}, r"parameter 'n' must be int like its default 1, got str 'three'"),
    ({"ratio": "x"}, r"parameter 'ratio' must be float"),
    ({"values": 3}, r"parameter 'values' must be list"),
    ({"values": ["a", "b"]}, r"parameter 'values' must be list like its default \[1, 2\], got list \['a', 'b'\]"),
    ({"values": [1, [2]]}, r"parameter 'values' must be list"),
    ({"pairs": [[1, 2.5]]}, r"parameter 'pairs' must be list"),
    ({"table": {"a": ["x"]}}, r"parameter 'table' must be dict"),
    ({"slots": ["a", "b"]}, r"parameter 'slots' must be list\[int\], got \['a', 'b'\]"),
    ({"slots": [1, True]}, r"parameter 'slots' must be list\[int\]"),
    ({"n": True}, r"parameter 'n' must be int"),
])
def test_bad_parameters_are_rejected_before_running(tiny, params, message):
    with pytest.raises(runner.RunError, match=message):
        runner.check_parameters(runner.Run(tiny / "writes.ipynb", "w", params))


def test_good_parameters_pass_and_override_the_defaults(tiny):
    given = {"n": 2, "ratio": 1, "values": [3], "label": "b", "pairs": [[8, "parallel"], [2, "backward"]],
             "table": {"b": [], "c": [4, 5]}, "slots": [1, 5]}
    effective = runner.check_parameters(runner.Run(tiny / "writes.ipynb", "w", given))
    assert {k: effective[k] for k in given} == given
    assert runner.check_parameters(runner.Run(tiny / "writes.ipynb", "w", {"n": 5}))["ratio"] == 0.5


def test_the_project_runs_file_is_valid():
    runs = runner.load_runs(runner.RUNS_FILE)
    assert {r.notebook.name for r in runs} == {p.name for p in (ROOT / "experiments").glob("[0-9]*.ipynb")}
    for run in runs:
        assert "output_root" in runner.check_parameters(run)


def test_zero_jobs_at_a_time_is_refused_not_waited_on(tmp_path):
    from parking.workflow import pipeline as launcher

    for args in (["--cores", "0"], ["--cores=0"], ["-j", "x"], ["--jobs"]):
        assert "positive number" in launcher.check_counts(args)
    assert launcher.check_counts(["--cores", "2", "--jobs", "all", "-n"]) is None
    proc = subprocess.run([sys.executable, "-m", "parking.workflow.pipeline", "--cores", "0"], capture_output=True,
                          text=True, env=_env(), timeout=60)
    assert proc.returncode == 2 and "--cores must be a positive number" in proc.stderr


@pytest.mark.slow
def test_a_bad_runs_file_stops_the_workflow_before_anything_runs(tmp_path):
    d = _project(tmp_path, "runs:\n  - notebook: lot.ipynb\n    name: ../../../tmp/evil_run\n")
    proc = pipeline(d, check=False)
    assert proc.returncode != 0
    assert "not a plain file name" in proc.stdout and "Traceback" not in proc.stdout
    (d / "runs.yaml").write_text('runs:\n  - notebook: lot.ipynb\n    parameters: {slots: ["a", "b"]}\n')
    proc = pipeline(d, check=False)
    assert proc.returncode != 0 and "parameter 'slots' must be list[int]" in proc.stdout
    assert not (d / "build" / "runs").exists()


# ---------------------------------------------------------------- what a job depends on


def test_imports_are_followed_through_the_package(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import f\n")
    (pkg / "a.py").write_text("from . import b\n")
    (pkg / "b.py").write_text("import math\n")
    (pkg / "c.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "d.py").write_text("from ..c import x\nfrom .. import paths\n")
    names = lambda src: [str(p.relative_to(tmp_path)) for p in deps.imported_modules(src, "pkg", tmp_path)]
    assert names("import numpy") == []
    assert names("import pkg") == ["pkg/__init__.py", "pkg/a.py", "pkg/b.py"]
    assert names("from pkg.sub import d") == ["pkg/__init__.py", "pkg/a.py", "pkg/b.py", "pkg/c.py",
                                              "pkg/sub/__init__.py", "pkg/sub/d.py"]


def test_editing_plotting_reruns_some_project_runs_not_all():
    plotting = paths.ROOT / "parking" / "plotting.py"
    closures = {nb.name: deps.imported_modules(deps.notebook_source(nb))
                for nb in sorted((ROOT / "experiments").glob("[0-9]*.ipynb"))}
    drawing = {name for name, modules in closures.items() if plotting in modules}
    assert drawing and drawing != set(closures), drawing
    for nb, modules in closures.items():
        if re.search(r"^\s*from parking import .*\bplotting\b", deps.notebook_source(ROOT / "experiments" / nb), re.M):
            assert nb in drawing


def test_a_comment_leaves_the_fingerprint_alone(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f(x):\n    return x + 1\n")
    before = deps.code_fingerprint(f)
    f.write_text("# a comment\ndef f(x):\n\n    return x + 1  # one more\n")
    assert deps.code_fingerprint(f) == before
    f.write_text("def f(x):\n    return x + 2\n")
    assert deps.code_fingerprint(f) != before


def test_data_and_lot_files_come_from_the_references_and_the_parameters(tmp_path):
    refs = deps.path_refs('t = paths.DATA / "paper" / "table1.csv"\nm = paths.BENCHMARKS / "movingai"', [])
    assert refs == {("DATA", ("paper", "table1.csv")), ("BENCHMARKS", ("movingai",))}
    files = deps.data_files(refs)
    assert paths.PAPER_TABLE1 in files and any(p.suffix == ".map" for p in files)
    assert not any(p.is_relative_to(paths.SCENES) for p in files)
    d = _project(tmp_path)
    assert deps.lot_files({"lot_name": "paper"}, d, d / "scenes") == [(d / "scenes" / "paper_lot.toml").resolve()]
    mine = (d / "elsewhere" / "my_lot.toml").resolve()
    assert deps.lot_files({"lot_name": "elsewhere/my_lot.toml"}, d, d / "scenes") == [mine]
    assert set(deps.lot_files({"lots": ["paper", str(mine)]}, d, d / "scenes")) == {
        mine, (d / "scenes" / "paper_lot.toml").resolve()}
    with pytest.raises(ValueError, match="no lot named 'nowhere'"):
        deps.lot_files({"lot_name": "nowhere"}, d, d / "scenes")


# ---------------------------------------------------------------- the workflow on stand-ins


@pytest.mark.slow
def test_first_run_runs_everything_and_the_second_nothing(built):
    d, log = built
    assert re.search(r"started +draws", log) and re.search(r"finished draws in [\d.]+ s", log)
    assert "3 ran (3 runs)" in log
    assert "Kernel is running over TCP" not in log and "Traceback" not in log
    assert would_run(d) == {}
    counts = published(d)
    assert _files(d / "data" / "results") == {"draws.csv", "lot_a.csv", "lot_b.csv"}
    assert _files(d / "book" / "notebooks") == {"draws.ipynb", "lot_paper.ipynb", "lot_mine.ipynb"}
    assert {"figures/fig.png", "figures/workflow_dag.svg", "tables/reproduce_runs.csv"} == _files(
        d / "book" / "generated")
    assert (d / "data" / "results" / "lot_b.csv").read_text() == "v\n10\n"  # "slots = 3\n", by path
    assert counts["copied"] == counts["files"]
    assert published(d)["copied"] == 0  # unchanged files are left alone
    timings = pd.read_csv(d / "book" / "generated" / "tables" / "reproduce_runs.csv")
    assert list(timings["run"]) == ["draws", "lot_paper", "lot_mine"] and (timings["seconds"] > 0).all()
    assert "run_lot_mine" in (d / "build" / "workflow" / "workflow_dag.svg").read_text()


@pytest.mark.slow
def test_a_deleted_output_reruns_only_its_job(built):
    d, _ = built
    (d / "build" / "executed" / "lot_mine.ipynb").unlink()
    assert would_run(d) == {"run_lot_mine": 1, **BOOKKEEPING}
    pipeline(d)
    # A published file deleted from the results comes back without any job.
    published(d)
    (d / "data" / "results" / "draws.csv").unlink()
    assert would_run(d) == {}
    assert published(d)["copied"] == 1 and (d / "data" / "results" / "draws.csv").is_file()


@pytest.mark.slow
def test_a_file_lost_from_a_run_reruns_its_job_and_is_not_published_meanwhile(built):
    d, _ = built
    pipeline(d)
    lost = d / "build" / "runs" / "draws" / "book" / "generated" / "figures" / "fig.png"
    lost.unlink()
    assert would_run(d) == {"run_draws": 1, **BOOKKEEPING}
    with pytest.raises(publish.PublishError, match=r"run draws is incomplete: .*fig\.png is missing"):
        published(d)
    dry = pipeline(d, "-n").stdout  # `make experiments SNAKEMAKE_ARGS=-n`: the job and why
    assert re.search(r"would run run_draws: Missing output files: build/runs/draws/book/generated/figures/fig\.png",
                     dry), dry
    assert "would run run_lot" not in dry
    pipeline(d)
    assert lost.is_file() and would_run(d) == {}
    published(d)
    # A file changed in place is not published either (Snakemake sees no missing file; publishing does).
    (d / "build" / "runs" / "lot_mine" / "data" / "results" / "lot_b.csv").write_text("v\n0\n")
    with pytest.raises(publish.PublishError, match=r"run lot_mine is incomplete: .*lot_b\.csv changed after"):
        published(d)
    pipeline(d, "--forcerun", "run_lot_mine")
    published(d)


def test_the_summary_calls_a_due_run_that_never_started_not_run(tmp_path):
    runs = [runner.Run(tmp_path / f"{n}.ipynb", n) for n in ("done", "old", "due")]
    (tmp_path / "executed").mkdir()
    for r in runs:
        (tmp_path / "executed" / f"{r.name}.ipynb").write_text("{}")
    since = time.time() + 10  # every executed notebook is older than this invocation
    text = runner.summary(runs, tmp_path, since, due={"due"})
    assert re.search(r"old +up to date", text) and re.search(r"due +not run", text), text
    assert "2 up to date, 1 not run (3 runs)" in runner.summary(runs, tmp_path, since, due={"done"})


@pytest.mark.slow
def test_editing_a_lot_file_given_by_path_reruns_the_jobs_that_read_it(built):
    d, _ = built
    time.sleep(1)
    (d / "elsewhere" / "my_lot.toml").write_text("slots = 4  # one more\n")
    assert would_run(d) == {"run_lot_mine": 1, **BOOKKEEPING}
    (d / "scenes" / "new_lot.toml").write_text("slots = 1\n")  # a new lot no run names: nothing
    assert would_run(d) == {"run_lot_mine": 1, **BOOKKEEPING}
    pipeline(d)
    assert would_run(d) == {}


@pytest.mark.slow
def test_editing_plotting_reruns_only_the_jobs_that_draw(built):
    d, _ = built
    plotting = d / "standin" / "plotting.py"
    time.sleep(1)
    plotting.write_text("# drawing, now with a longer comment\ndef draw(path):\n\n    path.write_text('figure')\n")
    assert would_run(d) == {}  # a comment or a blank line changes no result
    plotting.write_text("def draw(path):\n    path.write_text('a better figure')\n")
    assert would_run(d) == {"run_draws": 1, **BOOKKEEPING}
    assert would_run(d, "--forceall") == {"run_draws": 1, "run_lot_paper": 1, "run_lot_mine": 1, "dag": 1,
                                          **BOOKKEEPING}
    # A job starts from an empty directory: what a cache there held (the robustness trials) is redone.
    cached = d / "build" / "runs" / "draws" / "data" / "results" / "montecarlo" / "trial_00000.json"
    cached.parent.mkdir(parents=True)
    cached.write_text("{}")
    pipeline(d)
    assert would_run(d) == {}
    assert not cached.exists() and (d / "build" / "runs" / "draws" / "data" / "results" / "draws.csv").is_file()


@pytest.mark.slow
def test_changed_parameters_rerun_that_run(built):
    d, _ = built
    (d / "runs.yaml").write_text(RUNS.replace("tag: b}", "tag: b, delay: 0.01}"))
    assert would_run(d) == {"run_lot_mine": 1, "dag": 1, **BOOKKEEPING}
    (d / "runs.yaml").write_text(RUNS)
    assert would_run(d) == {}  # back as it was: Snakemake compares the runs file's content, not only its date


@pytest.mark.slow
def test_an_interrupt_leaves_nothing_half_done_and_the_rerun_completes(built):
    d, _ = built
    (d / "book" / "notebooks").mkdir(parents=True, exist_ok=True)
    (d / "book" / "notebooks" / ".draws.x.tmp.ipynb").write_text("{}")  # what an old interrupt left
    (d / "runs.yaml").write_text(RUNS.replace("name: lot_paper", "name: lot_paper\n    parameters: {delay: 60.0}"))
    # `make reproduce FORCE=1`, and Ctrl-C (SIGINT to the whole process group) while lot_paper runs.
    proc = subprocess.Popen([sys.executable, "-m", "parking.workflow.pipeline", "--cores", "2", "--forceall",
                             *_config(d)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=_env(), start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    deadline = time.monotonic() + 120
    while not all(re.search(p, "".join(lines)) for p in ("started +lot_paper", "finished draws", "finished lot_mine")):
        assert time.monotonic() < deadline and proc.poll() is None, "".join(lines)
        time.sleep(0.2)
    time.sleep(2)
    os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=120)
    reader.join(timeout=10)
    out = "".join(lines)
    assert proc.returncode != 0
    assert "Traceback" not in out and "KeyboardInterrupt" not in out, out
    assert re.search(r"lot_paper +interrupted", out), out
    assert not (d / "build" / "runs" / "lot_paper").exists()
    assert not (d / "build" / "executed" / "lot_paper.ipynb").exists()
    (d / "runs.yaml").write_text(RUNS)  # no more waiting
    assert would_run(d) == {"run_lot_paper": 1, "dag": 1, **BOOKKEEPING}  # only what the interrupt stopped
    pipeline(d)
    assert would_run(d) == {}
    published(d)
    book = d / "book"
    assert not [p for p in book.rglob(".*")], "temporary files in book/"
    assert _files(book / "notebooks") == {"draws.ipynb", "lot_paper.ipynb", "lot_mine.ipynb"}
    for name in ("draws", "lot_paper", "lot_mine"):  # the book holds what each run's job wrote last
        assert (book / "notebooks" / f"{name}.ipynb").read_bytes() == \
            (d / "build" / "executed" / f"{name}.ipynb").read_bytes()


@pytest.mark.slow
def test_a_failure_leaves_no_result_and_the_others_go_on(tmp_path):
    d = _project(tmp_path, RUNS + "  - notebook: fails.ipynb\n")
    proc = pipeline(d, check=False)
    assert proc.returncode == 1
    out = proc.stdout
    assert 'FAILED   fails (fails.ipynb) with parameters {}' in out
    # The line that raised, not the first of its cell; the logs without IPython's colour codes.
    assert 'in cell 2, line 6: `raise ValueError(f"the answer is not {x}")`' in out
    assert "ValueError: the answer is not 41" in out
    assert not [p.name for p in (d / "build" / "logs").glob("*.log") if "\x1b[" in p.read_text()]
    assert re.search(r"fails +FAILED", out) and "3 ran, 1 FAILED (4 runs)" in out
    assert "Traceback" not in out and "Error in rule" not in out
    assert not (d / "build" / "runs" / "fails").exists()  # its partial.csv is gone with it
    assert (d / "build" / "logs" / "fails.failed.ipynb").is_file()
    assert "the answer is not 41" in (d / "build" / "logs" / "fails.log").read_text()
    assert (d / "build" / "executed" / "lot_mine.ipynb").is_file()


@pytest.mark.slow
def test_a_removed_run_leaves_the_book(built):
    d, _ = built
    published(d)
    assert "lot_b.csv" in _files(d / "data" / "results")
    (d / "runs.yaml").write_text(RUNS.split("  - notebook: lot.ipynb\n    name: lot_mine")[0])
    assert would_run(d) == {"dag": 1, **BOOKKEEPING}
    pipeline(d)
    counts = published(d)
    assert counts["removed"] == 2  # lot_mine's table and notebook
    assert _files(d / "data" / "results") == {"draws.csv", "lot_a.csv"}
    assert _files(d / "book" / "notebooks") == {"draws.ipynb", "lot_paper.ipynb"}


def test_two_runs_writing_one_file_is_an_error(tmp_path):
    for name in ("one", "two"):
        (tmp_path / "build" / "runs" / name / "data" / "results").mkdir(parents=True)
        (tmp_path / "build" / "runs" / name / "data" / "results" / "same.csv").write_text(name)
        (tmp_path / "build" / "executed").mkdir(exist_ok=True)
        (tmp_path / "build" / "executed" / f"{name}.ipynb").write_text("{}")
        runner.write_run_files(tmp_path / "build" / "runs" / name)
    publish.write_manifest(tmp_path / publish.MANIFEST, ["one", "two"])
    with pytest.raises(publish.PublishError, match="same.csv is written by both one and two"):
        published(tmp_path)


def test_interrupted_write_leaves_nothing_half_written(tmp_path):
    target = tmp_path / "table.csv"
    write_csv(pd.DataFrame({"a": [1]}), target)
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target) as tmp:
            tmp.write_text("a\n2\n3")  # half of a new table
            raise KeyboardInterrupt
    assert target.read_text() == "a\n1\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]


def test_two_executions_give_identical_results_apart_from_wall_clock(tmp_path):
    """Determinism on a small configuration: Table 1 for two slots, executed twice by the job."""
    nb = ROOT / "experiments" / "04_table1.ipynb"
    tables = []
    for i in (1, 2):
        root = tmp_path / f"out{i}"
        status = runner.execute(nb, "table1", {"slots": [1, 5]}, root, tmp_path / f"table1_{i}.ipynb",
                                tmp_path / f"table1_{i}.log")
        assert status == 0, (tmp_path / f"table1_{i}.log").read_text()
        tables.append(pd.read_csv(root / "data" / "results" / "table1.csv"))
    assert len(tables[0]) == 3  # slot 1 forward and backward, slot 5 parallel
    pd.testing.assert_frame_equal(records.strip_wall_clock(tables[0]), records.strip_wall_clock(tables[1]))


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _isolated_worker(tmp_path, address):
    """A Dask worker that cannot see this checkout: in its own mount namespace, a tmpfs lies over the
    project directory. The virtual environment (which lives inside the checkout) is bound back in,
    and the worker imports ``parking`` from an installed copy outside the checkout, not from the
    checkout's editable install. Falls back to None where the machine refuses namespaces."""
    import shutil

    if shutil.which("unshare") is None or subprocess.run(
            ["unshare", "--mount", "--propagation", "private", "true"], capture_output=True).returncode != 0:
        return None
    site = tmp_path / "site"
    shutil.copytree(paths.ROOT / "parking", site / "parking", ignore=shutil.ignore_patterns("__pycache__"))
    hold, work = tmp_path / "venv", tmp_path / "worker"
    hold.mkdir()
    work.mkdir()
    venv = Path(sys.prefix)
    root = paths.ROOT
    script = (f"set -e; mount --bind {venv} {hold}; mount -t tmpfs tmpfs {root}; "
              f"mkdir -p {venv}; mount --bind {hold} {venv}; cd {work}; "
              f"exec env PYTHONPATH={site} {venv}/bin/python -m distributed.cli.dask_worker {address} "
              f"--nthreads 1 --no-dashboard --local-directory {work / 'dask'}")
    if not str(venv).startswith(str(root)):
        script = script.replace(f"mount --bind {venv} {hold}; ", "").replace(
            f"mkdir -p {venv}; mount --bind {hold} {venv}; ", "")
    return subprocess.Popen(["unshare", "--mount", "--propagation", "private", "sh", "-c", script],
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL), work


@pytest.mark.slow
def test_trials_on_dask_need_no_shared_file_system(tmp_path):
    """Trials fan out to a worker that cannot see the project's files (a tmpfs over the checkout, in
    its own mount namespace, with the package installed apart from the checkout): it gets the lot
    itself and sends rows back, writes nothing, and the rows equal a local run's."""
    from distributed import Client

    from parking.studies import robustness as rb

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], start_new_session=True,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    isolated = _isolated_worker(tmp_path, address)
    if isolated is None:  # the strongest isolation left: another directory, and the lot file deleted
        worker_dir = tmp_path / "worker"
        worker_dir.mkdir()
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                                       "1", "--no-dashboard", "--local-directory", str(worker_dir / "dask")],
                                      cwd=worker_dir, start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    else:
        proc, worker_dir = isolated
        procs.append(proc)
    try:
        lot_file = tmp_path / "copy_lot.toml"
        lot_file.write_text((paths.SCENES / "paper_lot.toml").read_text())
        lot = parking.load_lot(lot_file)
        lot_file.unlink()
        specs = rb.make_trials(lot, 2, seed=3)
        deadline = time.monotonic() + 120
        with Client(address, timeout="60s") as client:
            while not client.scheduler_info()["workers"]:
                assert time.monotonic() < deadline, "no Dask worker came up"
                time.sleep(0.5)
            if isolated is not None:
                seen = client.run(lambda root=str(paths.ROOT): (
                    os.path.exists(os.path.join(root, "parking", "__init__.py")),
                    os.path.exists(os.path.join(root, "data", "scenes", "paper_lot.toml")),
                    __import__("parking").__file__))
                (checkout_code, checkout_data, imported), = seen.values()
                # The worker sees neither the checkout's code nor its data, and runs the installed copy.
                assert not checkout_code and not checkout_data
                assert imported.startswith(str(tmp_path / "site"))
            here = os.getcwd()
            os.chdir(tmp_path)
            try:
                assert rb.run_trials(specs, "trials", lot, client=client) == 2
            finally:
                os.chdir(here)
        table = rb.collect(tmp_path / "trials", specs)
        assert list(table.trial) == [0, 1] and table.error.eq("").all()
        assert [p.name for p in worker_dir.iterdir() if p.name != "dask"] == []
        again = tmp_path / "serial"
        rb.run_trials(specs, again, lot)
        pd.testing.assert_frame_equal(records.strip_wall_clock(rb.collect(again, specs)),
                                      records.strip_wall_clock(table))
    finally:
        for p in procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            p.wait(timeout=30)


@pytest.mark.slow
@pytest.mark.skipif(not os.environ.get("PARKING_SLURM"), reason="needs SLURM on localhost: `make check-cluster`")
def test_the_pipeline_on_slurm(tmp_path):
    """`make check-cluster`: the stand-in pipeline with every notebook job submitted to SLURM."""
    d = _project(tmp_path)
    proc = pipeline(d, "--executor", "slurm", "--jobs", "2", "--slurm-status-command", "squeue",
                    "--slurm-init-seconds-before-status-checks", "5", "--slurm-no-account",
                    "--default-resources", "runtime=10", "mem_mb=1000")
    assert "submitted with SLURM jobid" in proc.stdout and "3 ran (3 runs)" in proc.stdout
    assert would_run(d) == {}
    published(d)
    assert _files(d / "data" / "results") == {"draws.csv", "lot_a.csv", "lot_b.csv"}


def test_the_book_copies_go_through_a_transform_and_are_written_only_when_they_change(tmp_path):
    (tmp_path / "build" / "runs" / "one").mkdir(parents=True)
    (tmp_path / "build" / "executed").mkdir()
    (tmp_path / "build" / "executed" / "one.ipynb").write_text('{"cells": []}')
    runner.write_run_files(tmp_path / "build" / "runs" / "one")
    publish.write_manifest(tmp_path / publish.MANIFEST, ["one"])
    for name in ("reproduce_runs.csv", "workflow_dag.svg"):
        (tmp_path / "build" / "workflow" / name).write_text("x")

    def mark(notebooks):
        return {dst: json.dumps(dict(nb, marked=True)).encode() for dst, nb in notebooks.items()}

    page = tmp_path / "book" / "notebooks" / "one.ipynb"
    run = lambda: publish.publish(tmp_path / publish.MANIFEST, tmp_path / "data" / "results",
                                  tmp_path / "book" / "generated", tmp_path / "book" / "notebooks", mark)
    assert run()["copied"] == 3 and json.loads(page.read_text())["marked"] is True
    assert run()["copied"] == 0


def test_the_display_tables_go_through_their_transform_and_nothing_else_does(tmp_path):
    tables = tmp_path / "build" / "runs" / "one" / "book" / "generated" / "tables"
    tables.mkdir(parents=True)
    (tables / "t.csv").write_text("a_b\n1.0\n")
    results = tmp_path / "build" / "runs" / "one" / "data" / "results"
    results.mkdir(parents=True)
    (results / "t.csv").write_text("a_b\n1.0\n")
    (tmp_path / "build" / "executed").mkdir()
    (tmp_path / "build" / "executed" / "one.ipynb").write_text('{"cells": []}')
    runner.write_run_files(tmp_path / "build" / "runs" / "one")
    publish.write_manifest(tmp_path / publish.MANIFEST, ["one"])
    for name in ("reproduce_runs.csv", "workflow_dag.svg"):
        (tmp_path / "build" / "workflow" / name).write_text("x")
    seen = []

    def upper(name, data):
        seen.append(name)
        return data.upper()

    run = lambda: publish.publish(tmp_path / publish.MANIFEST, tmp_path / "data" / "results",
                                  tmp_path / "book" / "generated", tmp_path / "book" / "notebooks",
                                  table_transform=upper)
    assert run()["copied"] == 5
    assert (tmp_path / "book" / "generated" / "tables" / "t.csv").read_text() == "A_B\n1.0\n"
    assert (tmp_path / "data" / "results" / "t.csv").read_text() == "a_b\n1.0\n"   # results keep the code's names
    assert sorted(seen) == ["reproduce_runs.csv", "t.csv"]
    assert run()["copied"] == 0                      # the transformed copy is written only when it changes


@pytest.mark.slow
def test_an_exclusive_run_and_the_workflows_own_jobs(tmp_path):
    # An exclusive run's threads are a share of the cores (as the real simulation-speed run's are): the
    # workflow's own jobs, such as the DAG drawn for the book, must cope with it. The DAG's inner Snakemake
    # once ran without --cores and failed on such a run, after every notebook had run.
    d = _project(tmp_path, RUNS.replace("  - notebook: draws.ipynb\n", "  - notebook: draws.ipynb\n    exclusive: true\n"))
    log = pipeline(d).stdout
    assert "3 ran (3 runs)" in log
    assert "run_lot_mine" in (d / "build" / "workflow" / "workflow_dag.svg").read_text()
    published(d)
    timings = pd.read_csv(d / "book" / "generated" / "tables" / "reproduce_runs.csv").set_index("run")
    assert bool(timings.loc["draws", "exclusive"]) and not bool(timings.loc["lot_paper", "exclusive"])


def test_a_failure_names_the_line_that_raised_from_ipythons_traceback():
    # IPython's traceback as the kernel sends it: coloured, the cell's frame first, the package's after it.
    trace = ("\x1b[0;31m---------------------------------------------------------------------------\x1b[0m\n"
             "\x1b[0;31mAssertionError\x1b[0m                            Traceback (most recent call last)\n"
             "Cell \x1b[0;32mIn[7], line 3\x1b[0m\n\x1b[1;32m      1\x1b[0m x = 1\n"
             "\x1b[0;32m----> 3\x1b[0m \x1b[38;5;28;01massert\x1b[39;00m check(x)\n\n"
             f"File \x1b[0;32m{ROOT}/parking/geometry.py:12\x1b[0m, in \x1b[0;36mcheck\x1b[0;34m(x)\x1b[0m\n"
             "\x1b[0;31mAssertionError\x1b[0m: no\n")
    source = "x = 1\n# the check the chapter states\nassert check(x), 'the chapter says so'\n"
    assert runner.raising_line(source, trace) == (3, "assert check(x), 'the chapter says so'")
    assert runner.where_raised(trace) == "parking/geometry.py, line 12"
    assert "\x1b" not in runner.strip_ansi(trace) and "AssertionError: no" in runner.strip_ansi(trace)
    # A failure in the cell itself names no module line; a traceback without a cell frame, no cell line.
    in_cell = trace.split("\nFile ")[0]
    assert runner.where_raised(in_cell) == "" and runner.raising_line(source, "SyntaxError: bad") is None


def test_an_interrupt_that_escapes_the_job_still_leaves_its_log(tmp_path, monkeypatch):
    # Snakemake follows Ctrl-C with SIGTERM; a second signal during the job's cleanup once left no log, and
    # the summary then called the interrupted run "not run".
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "execute", interrupted)
    monkeypatch.setattr(runner.signal, "signal", lambda *args: None)  # leave this process's handlers alone
    log = tmp_path / "logs" / "one.log"
    assert runner.main(["--notebook", "x.ipynb", "--name", "one", "--root", str(tmp_path / "r"),
                        "--executed", str(tmp_path / "one.ipynb"), "--log", str(log)]) == 130
    assert log.read_text() == "interrupted one\n"
    since = log.stat().st_mtime - 1
    text = runner.summary([runner.Run(tmp_path / "x.ipynb", "one")], tmp_path, since, due={"one"})
    assert re.search(r"one +interrupted", text), text
