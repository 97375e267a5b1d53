"""The robustness study: trials deterministic per trial, resumable after a kill, nothing lost or counted twice;
Wilson's interval; a lying ray caught by the sonar; the sets of trials the chapter describes."""

import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import parking
from parking.studies import records
from parking.studies import robustness as rb

ROOT = Path(__file__).resolve().parent.parent


# --- Wilson's interval -----------------------------------------------------------------------------------------

def test_wilson_interval_matches_a_hand_computation_and_scipy():
    # k = n: the lower bound is n / (n + z^2), z = 1.959964 (the 97.5 % normal quantile).
    z2 = 1.959963984540054 ** 2
    low, high = rb.wilson_interval(1000, 1000)
    assert low == pytest.approx(1000 / (1000 + z2), rel=1e-12) and round(low, 5) == 0.99617 and high == 1.0
    # 8 of 10 by the textbook formula (p + z^2/2n +- z sqrt(p q / n + z^2 / 4n^2)) / (1 + z^2 / n).
    p, n = 0.8, 10
    centre, half = p + z2 / (2 * n), math.sqrt(z2) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    assert rb.wilson_interval(8, 10) == pytest.approx(((centre - half) / (1 + z2 / n), (centre + half) / (1 + z2 / n)),
                                                      rel=1e-12)
    assert rb.wilson_interval(0, 30)[0] == 0.0
    from scipy.stats import binomtest

    for k, n in ((0, 1), (25, 30), (44, 56), (60, 60), (3, 1000)):
        ci = binomtest(k, n).proportion_ci(method="wilson")
        assert rb.wilson_interval(k, n) == (ci.low, ci.high)


@pytest.mark.parametrize("k, n", [(-1, 10), (11, 10), (0, 0), (1.5, 3)])
def test_wilson_interval_refuses_impossible_counts(k, n):
    with pytest.raises(ValueError, match="successes"):
        rb.wilson_interval(k, n)


# --- The trials ------------------------------------------------------------------------------------------------

def test_trials_are_drawn_per_trial_and_stand_clear_of_the_walls(lot):
    a = rb.make_trials(lot, 30, seed=3)
    b = rb.make_trials(lot, 10, seed=3, first=20)
    assert a[20:] == b                                  # a trial does not depend on the others
    assert rb.make_trials(lot, 30, seed=3) == a         # nor on when it is drawn
    assert rb.make_trials(lot, 30, seed=4) != a
    s = lot.start_pose
    for spec in a:
        assert 0.05 <= spec.start_x_m - s.x_m <= 0.25 and abs(spec.start_y_m - s.y_m) <= 0.2
        assert abs(spec.start_heading_deg) <= 15
        assert set(spec.occupied) <= {x.number for x in lot.slots}
        pose = (spec.start_x_m, spec.start_y_m, math.radians(spec.start_heading_deg))
        assert rb.clear_of_walls(lot, pose)
    assert any(len(s.occupied) for s in a) and len({s.occupied for s in a}) > 20


def test_the_noise_is_the_default_noise_times_the_scale(lot):
    noise = rb.TrialNoise()
    assert (noise.gps_sigma_m, noise.gyro_sigma_deg, noise.wheel_speed_sigma) == (0.005, 0.3, 0.02)
    for f in dataclasses.fields(noise):
        assert f.metadata["unit"] and f.metadata["source"]
    for scale in (0, 1, 8):
        spec = rb.make_trials(lot, 1, seed=0, noise_scale=scale)[0]
        assert (spec.gps_sigma_m, spec.gyro_sigma_deg, spec.wheel_speed_sigma) == \
            pytest.approx((0.005 * scale, 0.3 * scale, 0.02 * scale), abs=1e-15)
        assert spec.noise_scale == scale
    # Only the noise differs between scales: the same occupancy and start pose.
    quiet, loud = rb.make_trials(lot, 5, seed=1, noise_scale=0), rb.make_trials(lot, 5, seed=1, noise_scale=4)
    assert [(q.occupied, q.start_x_m, q.start_heading_deg) for q in quiet] == \
        [(q.occupied, q.start_x_m, q.start_heading_deg) for q in loud]
    with pytest.raises(ValueError, match=r"^TrialNoise\.gps_sigma_m must be >= 0, got -0.1$"):
        rb.TrialNoise(gps_sigma_m=-0.1)
    with pytest.raises(ValueError, match=r"^TrialNoise\.wheel_speed_sigma must be finite, got nan$"):
        rb.TrialNoise(wheel_speed_sigma=math.nan)
    with pytest.raises(ValueError, match="noise_scale"):
        rb.make_trials(lot, 1, noise_scale=-1)


def test_occupancy_follows_p_occupied(lot):
    specs = rb.make_trials(lot, 400, seed=0, p_occupied=0.25)
    taken = np.mean([len(s.occupied) for s in specs]) / len(lot.slots)
    assert taken == pytest.approx(0.25, abs=4 * math.sqrt(0.25 * 0.75 / (400 * len(lot.slots))))
    assert all(len(s.lying) == 1 and s.lying[0] in s.occupied for s in rb.make_trials(lot, 20, lying_rate=1.0)
               if s.occupied)


def test_a_trial_row_is_deterministic_and_records_errors(lot):
    spec = rb.make_trials(lot, 1, seed=1, lying_rate=1.0)[0]
    one, two = rb.run_trial(spec, lot), rb.run_trial(spec, lot)
    for row in (one, two):
        row.pop("wall_time_s")
        row.pop("pgt_ms")
    assert one == two and one["error"] == ""
    assert one["contacts"] == 0
    broken = rb.TrialSpec(0, 0, (99,), -2.4, 1.2, 0.0, 0.0, 0.0, 0.0, (), 1.0)
    row = rb.run_trial(broken, lot)
    assert not row["success"] and "99" in row["error"]


def test_a_lying_ray_sends_the_robot_into_a_car_and_the_sonar_catches_it(lot):
    # Slot 1 taken but its ray lies; slot 2 free: the mission tries 1, the sonar stops it, it parks in 2.
    s = lot.start_pose
    occupied = tuple(n for n in range(1, 15) if n != 2)
    spec = rb.TrialSpec(0, 0, occupied, s.x_m + 0.1, s.y_m, math.degrees(s.heading_rad), 0.0, 0.0, 0.0, (1,), 0.0)
    row = rb.run_trial(spec, lot)
    assert row["error"] == "" and row["found_occupied"] == [1]
    assert row["attempts"] == 2 and row["emergency_stops"] == 1 and row["contacts"] == 0
    assert row["success"] and row["slot"] == 2
    # The same trial with an honest ray goes to slot 2 at once.
    honest = rb.run_trial(dataclasses.replace(spec, lying=()), lot)
    assert honest["attempts"] == 1 and honest["found_occupied"] == [] and honest["slot"] == 2
    assert row["driven_cm"] > honest["driven_cm"]                # the stopped attempt's distance counts too


# --- The sets and the tables -----------------------------------------------------------------------------------

def test_trial_sets_are_disjoint_paired_and_send_the_slots_set_to_each_slot(lot):
    sets = rb.trial_sets(lot, n_trials=6, noise_scales=(0, 2), trials_per_noise_level=4, single_source_trials=2,
                         n_lying=3, n_lying_first=2, per_slot_trials=1, slot_noise_scale=2)
    assert list(sets) == ["default", "noise_x0", "noise_x2", "gps_only_x2", "gyro_only_x2", "wheel_only_x2",
                          "lying", "lying_first", "slots_x2"]
    numbered = [{s.trial for s in sets[k]} for k in ("default", "noise_x0", "lying", "lying_first", "slots_x2")]
    assert sum(map(len, numbered)) == len(set().union(*numbered))
    assert [s.trial for s in sets["noise_x0"]] == [s.trial for s in sets["noise_x2"]]
    gyro = sets["gyro_only_x2"]
    assert all(g.gps_sigma_m == g.wheel_speed_sigma == 0 and g.gyro_sigma_deg == 0.6 for g in gyro)
    numbers = [s.number for s in lot.slots]
    assert [rb.lowest_free(s.occupied, numbers) for s in sets["slots_x2"]] == numbers
    for spec in sets["lying_first"]:
        first_free = rb.lowest_free(spec.occupied, numbers)
        assert spec.lying and spec.lying == tuple(n for n in spec.occupied if n < first_free)
    with pytest.raises(ValueError, match="single_source_trials"):
        rb.trial_sets(lot, n_trials=1, trials_per_noise_level=2, single_source_trials=3)


def _frame(**columns):
    n = len(next(iter(columns.values())))
    base = dict(lot_full=[False] * n, success=[True] * n, contacts=[0] * n, emergency_stops=[0] * n,
                found_occupied=[[]] * n, occupied=[[]] * n, error=[""] * n, line_crossings=[0] * n,
                final_position_error_m=[0.01] * n, final_heading_error_deg=[0.5] * n, tt_min=[0.3] * n,
                failure=[""] * n)
    base.update(columns)
    return pd.DataFrame(base)


def test_summarise_counts_over_the_trials_with_a_free_slot():
    df = _frame(lot_full=[False, False, False, True], success=[True, True, False, False],
                final_position_error_m=[0.01, 0.02, 0.03, math.nan],
                found_occupied=[[3], [], [], []], occupied=[[1], [], [], list(range(1, 15))])
    row = rb.summarise(df, "x")
    assert (row["trials"], row["lot full"], row["parked"], row["failed"]) == (4, 1, 2, 1)
    assert row["success rate (%)"] == round(100 * 2 / 3, 2)
    low, high = rb.wilson_interval(2, 3)
    assert row["95 % interval (%)"] == f"{100 * low:.1f}–{100 * high:.1f}"
    assert row["free slots the sonar called taken"] == 1      # slot 3 was free
    assert row["max position error (cm)"] == 3.0


def test_failure_reasons_count_each_reason_and_single_position_failures():
    df = _frame(success=[False, False, True], failure=["position error 0.06 m > 0.05 m",
                                                        "position error 0.07 m > 0.05 m; heading error 6 deg", ""])
    row = rb.reasons(df)
    assert row["failed"] == 2 and row["position error over tolerance"] == 2 and row["heading error over tolerance"] == 1
    assert row["only the position tolerance"] == 1


def test_the_slot_table_ranks_the_failing_slot_first(lot):
    numbers = [s.number for s in lot.slots]
    # One trial per slot, each sent to its slot; slot 7 fails, slot 3 has the largest error among the rest.
    occupied = [list(range(1, n)) for n in numbers]
    errors = [0.03 if n == 3 else 0.01 for n in numbers]
    slot_set = _frame(trial=numbers, occupied=occupied, success=[n != 7 for n in numbers],
                      final_position_error_m=errors, slot=[float(n) for n in numbers])
    default = _frame(trial=[0, 1, 2], occupied=[[], [], [1]], slot=[1.0, 1.0, 2.0])
    table, chosen, hard = rb.slot_table(lot, default, slot_set, 8)
    assert list(table.slot[:2]) == [7, 3]
    assert list(chosen.trials) == [2, 1] and list(table.set_index("slot")["default trials"][[1, 2, 14]]) == [2, 1, 0]
    assert dict(zip(table.slot, table.way))[5] == "parallel" and dict(zip(table.slot, table.way))[1] == "forward"


def test_acted_lies_are_the_lying_slots_below_the_first_free_one():
    numbers = list(range(1, 15))
    df = pd.DataFrame({"lying": [[1], [4], [2, 3]], "occupied": [[1, 2], [1, 4], [1, 2, 3]]})
    assert rb.acted_lies(df, numbers) == [[1], [], [2, 3]]


def test_sonar_table_stop_distance():
    table = rb.sonar_table().set_index("parameter").value
    # v^2 / (2 a) + margin at 0.4 m/s, 0.8 m/s^2 and 0.06 m: 0.1 + 0.06.
    assert table["stop distance at the cruise speed, 0.4 m/s (m)"] == pytest.approx(0.16)


# --- Saving, resuming, the command line ------------------------------------------------------------------------

def test_collect_gives_lists_and_the_csv_gives_comma_separated_slots(tmp_path, lot):
    specs = rb.make_trials(lot, 2, seed=7, lying_rate=1.0)
    assert rb.run_trials(specs, tmp_path) == 2 and rb.pending(specs, tmp_path) == []
    table = rb.collect(tmp_path, specs)
    assert table.occupied.tolist() == [list(s.occupied) for s in specs]
    assert list(table.columns) == sorted(table.columns)   # the CSV's column order: the sorted JSON keys
    path = records.write_frame(table, tmp_path / "t.csv")
    text = pd.read_csv(path, dtype=str, keep_default_na=False)
    assert text.occupied.tolist() == [",".join(map(str, s.occupied)) for s in specs]


def test_a_set_is_rerun_when_its_inputs_change(tmp_path, lot):
    specs = rb.make_trials(lot, 2, seed=0)
    table, timing = rb.run_set("s", specs, tmp_path, source="a")
    assert timing["run now"] == 2 and len(table) == 2
    assert rb.run_set("s", specs, tmp_path, source="a")[1]["run now"] == 0     # resumed: nothing to do
    assert rb.run_set("s", specs, tmp_path, source="b")[1]["run now"] == 2     # another package: afresh


def test_killing_a_run_midway_loses_nothing_and_counts_nothing_twice(tmp_path):
    out = tmp_path / "trials"
    n = 40
    cmd = [sys.executable, "-m", "parking.studies.robustness", "--trials", str(n), "--seed", "5", "--out", str(out)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + 120
    while len(list(out.glob("trial_*.json"))) < 8:
        assert proc.poll() is None, "the run finished before it could be killed; raise n"
        assert time.monotonic() < deadline, "no trials were written within 120 s"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = {p.name for p in out.glob("trial_*.json")}
    assert 8 <= len(done_before) < n
    for p in out.glob("trial_*.json"):
        json.loads(p.read_text())                        # no half-written result
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert f"({n - len(done_before)} run now)" in r.stdout  # only the missing ones ran
    table = rb.collect(out)
    assert sorted(table.trial) == list(range(n))         # every trial once
    # The resumed results equal an uninterrupted run of the same trials.
    lot = parking.load_lot()
    specs = rb.make_trials(lot, n, seed=5)
    for spec in (specs[0], specs[n - 1]):
        fresh = rb.run_trial(spec, lot)
        saved = table[table.trial == spec.trial].iloc[0]
        for key in ("slot", "success", "contacts", "final_position_error_m", "driven_cm", "tt_min"):
            assert saved[key] == pytest.approx(fresh[key]) if isinstance(fresh[key], float) else saved[key] == fresh[key]


def test_the_command_line_refuses_a_bad_rate(tmp_path):
    r = subprocess.run([sys.executable, "-m", "parking.studies.robustness", "--trials", "1", "--lying-rate", "2",
                        "--out", str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "lying_rate" in r.stderr and "Traceback" not in r.stderr


def test_trials_run_on_a_dask_client(tmp_path, lot):
    from distributed import Client, LocalCluster

    specs = rb.make_trials(lot, 4, seed=2)
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        assert rb.run_trials(specs, tmp_path, client=client) == 4
    assert rb.run_trials(specs, tmp_path) == 0   # all there: nothing reruns
    assert list(rb.collect(tmp_path, specs).trial) == [0, 1, 2, 3]


def test_contacts_sentence_says_what_the_trials_did():
    none = pd.DataFrame(columns=["variant", "noise_scale", "contacts"])
    assert rb.contacts_sentence(none) == "no trial in any set or at any noise scale touched a wall or a car"
    hit = pd.DataFrame(dict(variant=["noise", "noise"], noise_scale=[8.0, 4.0], contacts=[2, 1]))
    assert rb.contacts_sentence(hit) == "2 trials touched a wall or a car (3 contacts; set noise; noise scale x4, x8)"
