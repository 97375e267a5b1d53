"""The experiment runner: parameter checks, Dask execution (local and by address), skipping, failures."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pandas as pd
import pytest

from parking.studies import records
from parking.workflow import runner
from parking.workflow.results import atomic_path, write_csv

ROOT = Path(__file__).resolve().parent.parent


def _notebook(path: Path, body: str, parameters: str = 'n = 1\nlabel = "a"\nvalues = [1, 2]\nratio = 0.5\nout = ""'):
    nb = nbformat.v4.new_notebook()
    params = nbformat.v4.new_code_cell(parameters)
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params, nbformat.v4.new_code_cell(body)]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


WRITE_BODY = ("from pathlib import Path\n"
              "Path(out).write_text(f'{label}:{n * ratio}:{sum(values)}')")


@pytest.fixture
def tiny(tmp_path):
    _notebook(tmp_path / "writes.ipynb", WRITE_BODY)
    _notebook(tmp_path / "fails.ipynb", "raise ValueError('the answer is not 42')")
    return tmp_path


def _runs(tmp_path, text):
    path = tmp_path / "runs.yaml"
    path.write_text(text)
    return path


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


@pytest.mark.parametrize("params, message", [
    ({"m": 3}, r"unknown parameter\(s\) \['m'\]"),
    ({"n": "three"}, r"parameter 'n' must be int like its default 1, got str 'three'"),
    ({"ratio": "x"}, r"parameter 'ratio' must be float"),
    ({"values": 3}, r"parameter 'values' must be list"),
    ({"n": True}, r"parameter 'n' must be int"),
])
def test_bad_parameters_are_rejected_before_running(tiny, params, message):
    run = runner.Run(tiny / "writes.ipynb", "w", params)
    with pytest.raises(runner.RunError, match=message):
        runner.check_parameters(run)


def test_good_parameters_pass_and_override_the_defaults(tiny):
    given = {"n": 2, "ratio": 1, "values": [3], "label": "b"}
    effective = runner.check_parameters(runner.Run(tiny / "writes.ipynb", "w", given))
    assert {k: effective[k] for k in given} == given
    # Parameters the run does not set keep the notebook's declared defaults.
    assert runner.check_parameters(runner.Run(tiny / "writes.ipynb", "w", {"n": 5}))["ratio"] == 0.5


def test_local_cluster_runs_notebooks_records_failures_and_skips_unchanged(tiny):
    out_a, out_b = tiny / "a.txt", tiny / "b.txt"
    runs = [runner.Run(tiny / "writes.ipynb", "first", {"n": 3, "out": str(out_a)}),
            runner.Run(tiny / "fails.ipynb", "broken", {}),
            runner.Run(tiny / "writes.ipynb", "second", {"label": "z", "ratio": 2.0, "out": str(out_b)},
                       exclusive=True)]
    executed = tiny / "executed"
    outcomes = runner.run_all(runs, executed_dir=executed, progress=False)
    by_name = {o["name"]: o for o in outcomes}
    assert [o["name"] for o in outcomes] == ["first", "broken", "second"]
    assert by_name["first"]["ok"] and by_name["second"]["ok"]
    assert out_a.read_text() == "a:1.5:3" and out_b.read_text() == "z:2.0:3"
    assert not by_name["broken"]["ok"]
    assert "ValueError" in by_name["broken"]["error"] and "not 42" in by_name["broken"]["error"]
    assert (executed / "first.ipynb").is_file() and (executed / "broken.failed.ipynb").is_file()
    assert not (executed / "broken.ipynb").exists()
    text = runner.summary(outcomes)
    assert "FAILED broken (fails.ipynb)" in text and "not 42" in text
    # No temporary files are left beside the results.
    assert not [p for p in executed.iterdir() if p.name.startswith(".")]

    out_a.unlink()
    again = runner.run_all(runs[:1], executed_dir=executed, progress=False)
    assert again[0]["skipped"] and not out_a.exists()
    changed = [runner.Run(tiny / "writes.ipynb", "first", {"n": 4, "out": str(out_a)})]
    assert not runner.run_all(changed, executed_dir=executed, progress=False)[0]["skipped"]
    assert out_a.read_text() == "a:2.0:3"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_runs_on_a_scheduler_given_by_address(tiny):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], env=env, start_new_session=True,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                                       "--no-dashboard", "--name", "test-worker"], env=env, start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(address, timeout="5s") as client:
                    if client.scheduler_info()["workers"]:
                        workers = [w["name"] for w in client.scheduler_info()["workers"].values()]
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail("the test scheduler and worker did not come up within 60 s")
            time.sleep(0.5)
        assert workers == ["test-worker"]
        out = tiny / "remote.txt"
        outcomes = runner.run_all([runner.Run(tiny / "writes.ipynb", "remote", {"out": str(out), "n": 6})],
                                  scheduler=address, executed_dir=tiny / "executed", progress=False)
        assert outcomes[0]["ok"], outcomes[0]["error"]
        assert out.read_text() == "a:3.0:3"
    finally:
        for p in procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            p.wait(timeout=30)


def test_main_exit_status_and_messages(tiny, capsys):
    bad = _runs(tiny, "runs:\n  - notebook: writes.ipynb\n    parameters: {nn: 1}\n")
    assert runner.main(["--runs", str(bad), "--executed-dir", str(tiny / "x"), "--no-progress"]) == 2
    assert "unknown parameter(s) ['nn']" in capsys.readouterr().err
    failing = _runs(tiny, "runs:\n  - notebook: fails.ipynb\n")
    assert runner.main(["--runs", str(failing), "--executed-dir", str(tiny / "x"), "--no-progress"]) == 1
    out = capsys.readouterr().out
    assert "FAILED fails" in out and "0 of 1 runs ok" in out


def test_interrupted_write_leaves_nothing_half_written(tmp_path):
    target = tmp_path / "table.csv"
    write_csv(pd.DataFrame({"a": [1]}), target)
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target) as tmp:
            tmp.write_text("a\n2\n3")  # half of a new table
            raise KeyboardInterrupt
    assert target.read_text() == "a\n1\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]


def test_the_project_runs_file_is_valid():
    runs = runner.load_runs(runner.RUNS_FILE)
    assert {r.notebook.name for r in runs} == {p.name for p in (ROOT / "experiments").glob("[0-9]*.ipynb")}
    for run in runs:
        runner.check_parameters(run)


def test_two_runs_give_identical_results_apart_from_wall_clock(tmp_path):
    """Determinism on a small configuration: Table 1 for two slots, run twice through the runner."""
    nb = ROOT / "experiments" / "05_table1.ipynb"
    tables = []
    for i in (1, 2):
        root = tmp_path / f"out{i}"
        run = runner.Run(nb, "table1", {"slots": [1, 5], "output_root": str(root)})
        outcome = runner.run_all([run], executed_dir=tmp_path / f"executed{i}", progress=False)[0]
        assert outcome["ok"], outcome["error"]
        tables.append(pd.read_csv(root / "data" / "results" / "table1.csv"))
    assert len(tables[0]) == 3  # slot 1 forward and backward, slot 5 parallel
    pd.testing.assert_frame_equal(records.strip_wall_clock(tables[0]), records.strip_wall_clock(tables[1]))
