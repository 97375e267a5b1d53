"""The resumable store of trials: one small JSON file per finished trial, written atomically; a rerun skips those already there."""

from __future__ import annotations


import json
from pathlib import Path

import pandas as pd

from parking.lot.model import Lot, load_lot
from parking.io import write_text
from parking.studies.robustness.trials import TrialSpec, run_trial



# ----------- cache

def _path(out_dir: Path, spec: TrialSpec) -> Path:
    return out_dir / f"{spec.variant or 'trial'}_{spec.trial:05d}.json"


def _run_and_save(spec: TrialSpec, out_dir: str, lot_name) -> int:
    row = run_trial(spec, lot_name)
    write_text(json.dumps(row, sort_keys=True, allow_nan=True), _path(Path(out_dir), spec))
    return spec.trial


def pending(specs, out_dir) -> list[TrialSpec]:
    """The trials that have no result file yet."""
    out_dir = Path(out_dir)
    return [s for s in specs if not _path(out_dir, s).is_file()]


def _trial_row(spec: TrialSpec, lot: Lot) -> tuple[TrialSpec, dict]:
    """One trial on a Dask worker: the spec and its row, sent back; the worker reads and writes no file."""
    return spec, run_trial(spec, lot)


def run_trials(specs, out_dir, lot_name="paper", client=None, progress=None) -> int:
    """Run every pending trial (on a Dask ``client`` if given) and save each as it finishes; returns how many ran.

    On Dask the workers get the lot itself (loaded here, from a name or a path) and send each trial's row
    back; only this process writes ``out_dir``. The workers need the package, not this machine's files.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    todo = pending(specs, out_dir)
    if client is None:
        for spec in todo:
            _run_and_save(spec, str(out_dir), lot_name)
            if progress:
                progress(1)
        return len(todo)
    from distributed import as_completed

    lot = lot_name if isinstance(lot_name, Lot) else load_lot(lot_name)
    futures = client.map(_trial_row, todo, lot=lot, pure=False)
    for future in as_completed(futures):
        spec, row = future.result()
        write_text(json.dumps(row, sort_keys=True, allow_nan=True), _path(out_dir, spec))
        if progress:
            progress(1)
    return len(todo)


def collect(out_dir, specs=None) -> pd.DataFrame:
    """Every saved trial (or only those of ``specs``), one row each, in trial order; slot lists as lists."""
    out_dir = Path(out_dir)
    files = ([_path(out_dir, s) for s in specs] if specs is not None
             else sorted(p for p in out_dir.glob("*.json") if not p.name.startswith(".")))
    rows = [json.loads(p.read_text(encoding="utf-8")) for p in files if p.is_file()]
    table = pd.DataFrame(rows)
    if len(table):
        table = table.sort_values(["variant", "trial"], kind="stable").reset_index(drop=True)
    return table
