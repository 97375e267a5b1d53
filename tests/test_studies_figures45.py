"""parking.studies.figures45 against hand-made trajectories and the paper's Table 1."""

from types import SimpleNamespace

import pandas as pd
import pytest

from parking.studies import figures45


def _run(v, error, dt=0.5):
    t = [dt * k for k in range(len(v))]
    return SimpleNamespace(trajectory=pd.DataFrame(dict(t_s=t, v_m_s=v, error_to_goal_m=error)))


def test_longest_pause_by_hand():
    # Moving, standing 1.5 s (rows 2-5) far from the slot, moving, then standing in the slot (not counted).
    run = _run(v=[0.3, 0.3, 0.0, 0.0, 0.0, 0.0, 0.3, 0.3, 0.0, 0.0], error=[2, 1.8, 1, 1, 1, 1, 0.5, 0.2, 0.01, 0.0])
    assert figures45.longest_pause_s(run) == pytest.approx(1.5 + 0.5)   # from row 2 to row 6, where it moves again
    assert figures45.longest_pause_s(_run(v=[0.3] * 4, error=[1, 0.8, 0.6, 0.4])) == 0.0


@pytest.mark.parametrize("forward_path, paused", [("into_slot", False), ("to_mouth", True)])
def test_figure4_stops_at_the_mouth_only_when_the_path_ends_there(lot, forward_path, paused):
    import parking
    config = parking.MissionConfig(manoeuvre=parking.ManoeuvreConfig(forward_path=forward_path))
    runs = figures45.figure_records(lot, {"figure4": [1, 5, 10]}, config)
    row = figures45.summary(runs).iloc[0]
    assert row.slot == 1 and row.success and row.paper_tt_min == 0.38       # Table 1, slot 1 forward
    assert (row.longest_pause_s > 1.0) == paused                            # the turn on the spot takes > 1 s
    assert (row.path_end_s == row.in_slot_s) == (forward_path == "into_slot")


def _segmented(ends):
    """A run whose route parts end at ``ends`` (s): segment k runs up to ends[k]."""
    t, seg = [], []
    for k, end in enumerate(ends):
        start = ends[k - 1] if k else 0.0
        t += [start + 0.05, end]
        seg += [k, k]
    traj = pd.DataFrame(dict(t_s=t, segment=seg))
    manoeuvre = SimpleNamespace(segments=[SimpleNamespace(name=n) for n in ("turn on the spot", "drive in")])
    return SimpleNamespace(trajectory=traj, manoeuvre=manoeuvre)


def test_phase_labels_name_the_part_that_ends_and_merge_close_lines():
    assert figures45.phase_labels(_segmented([5.0, 7.0, 10.0])) == [(5.0, "path ends"), (7.0, "turn on the spot ends")]
    # 5.0 and 5.2 lie within 4 % of the run's 10 s: one label for both.
    assert figures45.phase_labels(_segmented([5.0, 5.2, 10.0])) == [(5.0, "path ends, then turn on the spot")]


def test_facts_set_our_tt_beside_the_papers():
    summary = pd.DataFrame([dict(figure="figure4", slot=1, tt_min=0.125, paper_tt_min=0.38, final_error_m=0.0071)])
    f = figures45.facts(summary)
    assert (f["figure4_tt_min"], f["figure4_paper_tt_min"], f["figure4_tt_ratio"], f["figure4_final_error_cm"]) == \
        ("0.12", "0.38", "3.0", "0.7")
    assert f["claims"][0]["verdict"] == "not testable from the paper" and "TT 0.12 min, paper 0.38 min" in f["claims"][0]["numbers"]
