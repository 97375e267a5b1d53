"""The verdict rule (parking.studies.verdicts) and the readings (parking.studies.multiverse), against hand
computations, and every verdict recomputed from the tables by an independent few-line implementation of the rule.

The paper's side is recomputed from data/paper/table1.csv (always there); ours from data/results/table1.csv
and table1_readings.csv when `make reproduce` has made them, and the book's facts (the first page's verdict
words) and the article's are checked to be the same words.
"""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import parking
from parking.studies import multiverse, table1, verdicts

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "data" / "results"
FACTS = ROOT / "book" / "generated" / "facts" / "table1.json"
# Table 1's pairing of each parallel slot with the perpendicular slot facing it, written out here.
FACING = {5: 2, 6: 3, 7: 4, 8: 12, 9: 13, 10: 14}
PERPENDICULAR = (1, 2, 3, 4, 11, 12, 13, 14)


def rule(ok):
    """The rule in a few lines of its own: ``ok`` a list of truth values, or None when there are no numbers."""
    if ok is None:
        return "not testable from the paper"
    return "holds" if all(ok) else "fails" if not any(ok) else "holds in part"


def by(table, way, column):
    return dict(zip(table[table.way == way].slot, table[table.way == way][column]))


#: The columns each side's claims read: ours, and the paper's (which prints no distance in all, energy or contact).
OURS = dict(tt="tt_min", td="f_d_path_m", plan="expanded")
PAPERS = dict(tt="paper_tt_min", td="paper_td_cm", plan="paper_pgt_min")


def units(table, key, columns=OURS):
    """Each claim's truth values, unit by unit, straight from the table's columns (strict comparisons);
    None for a claim the columns cannot judge."""
    f = lambda c: by(table, "forward", c)   # noqa: E731
    b = lambda c: by(table, "backward", c)  # noqa: E731
    p = lambda c: by(table, "parallel", c)  # noqa: E731
    tt, td, plan = columns["tt"], columns["td"], columns["plan"]
    simple = {"forward_quicker": lambda: [f(tt)[n] < b(tt)[n] for n in PERPENDICULAR],
              "backward_shorter": lambda: [b(td)[n] < f(td)[n] for n in PERPENDICULAR],
              "backward_generated_faster": lambda: [b(plan)[n] < f(plan)[n] for n in PERPENDICULAR],
              "parallel_slower": lambda: [p(tt)[s] > f(tt)[t] for s, t in FACING.items()]}
    if key in simple:
        return simple[key]()
    if columns is PAPERS:
        return None      # the paper prints no number for the other claims
    if key == "same_distance":
        return [b("f_d_driven_m")[n] == f("f_d_driven_m")[n] for n in PERPENDICULAR]
    if key == "no_collision":
        return list(table.contacts == 0)
    if key == "no_collision_lines":
        return list((table.contacts == 0) & (table.line_crossings == 0))
    if key == "backward_more_energy":
        return [b("energy_j")[n] > f("energy_j")[n] for n in PERPENDICULAR]
    if key == "parallel_more_energy":
        return [p("energy_j")[s] > f("energy_j")[t] for s, t in FACING.items()]
    raise KeyError(key)


# ------------------------------------------------------------------ the rule, by hand


def test_the_rule_on_units_by_hand():
    assert verdicts.judge({"1": True, "2": True}).phrase() == "holds (2 of 2)"
    part = verdicts.judge({"1": True, "2": False, "11": True})
    assert (part.word, part.holds_at, part.fails_at, part.phrase()) == \
        ("holds in part", ("1", "11"), ("2",), "holds in part (2 of 3)")
    assert verdicts.judge({"1": False}).word == "fails"
    assert verdicts.judge(None).phrase() == "not testable from the paper"
    with pytest.raises(ValueError, match="at least one unit"):
        verdicts.judge({})
    assert verdicts.WORDS == ("holds", "holds in part", "fails", "not testable from the paper")


def test_compare_is_strict_without_a_tolerance_and_ties_within_one():
    a, b = pd.Series([1.0, 1.0, 2.0]), pd.Series([1.005, 1.0, 1.0])
    assert list(verdicts.compare(a, b, "<")) == [True, False, False]
    assert list(verdicts.compare(a, b, "<", 0.01)) == [False, False, False]    # 0.5 % apart: equal at 1 %
    assert list(verdicts.compare(a, b, "≅")) == [False, True, False]
    assert list(verdicts.compare(a, b, "≅", 0.01)) == [True, True, False]
    assert list(verdicts.compare(a, b, ">")) == [False, False, True]
    with pytest.raises(ValueError, match="relation"):
        verdicts.compare(a, b, "<=")
    with pytest.raises(ValueError, match="tolerance"):
        verdicts.compare(a, b, "<", -0.1)


def _hand_table():
    """Slots 1, 2 and the parallel slots 5, 6 (paired with 2 and 3 in Table 1; here only 5 with 2 is present)."""
    rows = [
        # slot, way, tt_min, f_d_path_m, f_d_driven_m, expanded, energy_j, contacts, line_crossings, paper tt, td, pgt
        (1, "backward", 0.30, 90.0, 101.0, 100, 1.0, 0, 0, 1.0, 200, 1.0),
        (2, "backward", 0.20, 80.0, 99.5, 130, 3.0, 0, 0, 1.2, 300, 3.0),
        (1, "forward", 0.25, 100.0, 100.0, 120, 2.0, 0, 0, 0.5, 400, 2.0),
        (2, "forward", 0.20, 90.0, 99.0, 120, 2.0, 0, 0, 0.6, 500, 2.5),
        (5, "parallel", 0.40, 50.0, 60.0, 80, 1.0, 0, 1, 1.5, 100, 0.5),
    ]
    return pd.DataFrame(rows, columns=["slot", "way", "tt_min", "f_d_path_m", "f_d_driven_m", "expanded", "energy_j",
                                       "contacts", "line_crossings", "paper_tt_min", "paper_td_cm", "paper_pgt_min"])


def test_claims_on_a_hand_made_table():
    t = _hand_table()
    c = verdicts.CLAIM
    quick = c["forward_quicker"].verdict(t)
    assert (quick.word, quick.fails_at) == ("holds in part", ("2",))           # 0.20 == 0.20 is not quicker
    assert c["forward_quicker"].verdict(t, side="paper").word == "holds"
    assert c["backward_shorter"].verdict(t).word == "holds"
    assert c["backward_generated_faster"].verdict(t).holds_at == ("1",)
    assert c["backward_generated_faster"].verdict(t, side="paper").fails_at == ("2",)
    same = c["same_distance"]
    assert same.verdict(t).word == "fails" and same.verdict(t, tolerance=0.01).word == "holds"   # 1 % apart
    assert same.verdict(t, side="paper").word == "not testable from the paper"
    assert c["no_collision"].verdict(t).phrase() == "holds (5 of 5)"
    assert c["no_collision_lines"].verdict(t).fails_at == ("5 parallel",)
    assert c["backward_more_energy"].verdict(t).holds_at == ("2",)
    assert c["parallel_slower"].verdict(t).holds_at == ("5 vs 2",)
    rows = verdicts.claims_table(t).set_index("claim")
    row = rows.loc[c["forward_quicker"].text]
    assert (row.verdict_ours, row.holds_at, row.fails_at) == ("holds in part (1 of 2)", "1", "2")
    assert rows.loc[c["no_collision"].text].fails_at == verdicts.NONE == "—"
    assert rows.loc[c["no_collision"].text].holds_at == "all 5"
    assert rows.loc[c["same_distance"].text].at_1_pct == "holds (2 of 2)"
    assert rows.loc[c["backward_shorter"].text].construction.startswith("by construction")
    facts = {r["claim"]: r for r in verdicts.facts(t)}
    assert c["td_rises"].text not in facts                        # not a claim of the paper
    assert facts[c["forward_quicker"].text]["verdict"] == "holds in part"
    assert facts[c["backward_shorter"].text]["phrase"] == "holds (2 of 2), by construction"


def test_the_construction_label_follows_the_reading():
    c = verdicts.CLAIM["backward_shorter"]
    assert c.construction(multiverse.BASELINE)
    assert not c.construction(multiverse.READING["forward path to the slot's mouth"])
    assert not c.construction(multiverse.READING["TD: the length driven"])


# ------------------------------------------------------------------ the readings and the baselines


def test_eq10_with_euclidean_and_manhattan_d_k_by_hand():
    # (0,0) -> (1,0) -> (1,1), positions 0.5 apart: (0.5,0), (1,0), (1,0.5), (1,1).
    xy = [(0, 0), (1, 0), (1, 1)]
    assert multiverse.eq10(xy, 0.5, "manhattan") == pytest.approx(0.5 + 1 + 1.5 + 2)
    assert multiverse.eq10(xy, 0.5) == pytest.approx(0.5 + 1 + math.sqrt(1.25) + math.sqrt(2))
    rng = np.random.default_rng(3)
    path = np.cumsum(rng.normal(size=(30, 2)), axis=0)
    assert multiverse.eq10(path, 0.01) == pytest.approx(parking.mission.metrics.eq10_path(path, 0.01), rel=1e-9)
    with pytest.raises(ValueError, match="metric"):
        multiverse.eq10(xy, 0.5, "chebyshev")


def test_permutation_p_value_is_seeded_and_small_only_for_agreement():
    x = np.arange(8.0)
    p = multiverse.permutation_p(x, x, 2000, seed=1)
    assert p == multiverse.permutation_p(x, x, 2000, seed=1) and p < 0.005       # 1 / 8! is far below
    assert multiverse.permutation_p(x, x[::-1], 2000, seed=1) > 0.99


def test_start_manhattan_by_hand():
    lot = parking.load_lot("paper")
    d = multiverse.start_manhattan_m(lot)
    (x0, y0), (x1, y1) = lot.slot(1).polygon_m.min(axis=0), lot.slot(1).polygon_m.max(axis=0)
    assert d[1] == pytest.approx(abs((x0 + x1) / 2 + 2.45) + abs((y0 + y1) / 2 - 1.235))


def test_the_held_out_rows_repeat_the_fitted_ones_in_the_papers_table():
    again = multiverse.redundancy(table1.load_paper_table1())
    assert again["forward_backward_rho"] == 1.0
    assert again["exact"] == {7: 4, 8: 12, 9: 13, 10: 14} and again["near"] == {5: 2, 6: 3}


def test_multiverse_of_one_table_repeats_the_books_verdicts():
    t = _hand_table().assign(f_d_path_manhattan_m=1.0, f_d_driven_manhattan_m=1.0, driven_cm=1.0)
    readings = (multiverse.BASELINE, multiverse.READING["the fitted layout"])
    tables = {r.name: t for r in readings}
    m = multiverse.multiverse(tables, readings)
    assert list(m["as in the book"]) == list(m["the fitted layout"])
    s = multiverse.survival(tables, readings)
    assert s["forward_quicker"] == "1 of 1 (0 of them change its numbers)"
    assert s["backward_shorter"].endswith("holds only where the reading makes it hold by construction")


def test_a_reading_changes_only_its_own_choices():
    r = multiverse.READING["manoeuvre speed +25 %"]
    cfg = r.config()
    assert cfg.control.manoeuvre_speed_m_s == pytest.approx(1.25 * parking.MissionConfig().control.manoeuvre_speed_m_s)
    assert cfg.control.cruise_speed_m_s == parking.MissionConfig().control.cruise_speed_m_s
    assert r.ways_driven_again() == ("backward", "forward", "parallel")
    assert multiverse.READING["parallel path to the facing slot"].ways_driven_again() == ("parallel",)
    assert multiverse.READING["TD: the length driven"].ways_driven_again() == ()


# ------------------------------------------------------------------ every verdict, recomputed from the tables


@pytest.mark.parametrize("key", ["forward_quicker", "backward_shorter", "backward_generated_faster", "parallel_slower",
                                 "same_distance", "no_collision", "backward_more_energy"])
def test_the_papers_verdicts_recomputed_from_its_table(key):
    paper = table1.load_paper_table1()
    assert verdicts.CLAIM[key].verdict(paper, side="paper").word == rule(units(paper, key, PAPERS))


def _results():
    path = RESULTS / "table1.csv"
    if not path.is_file() or "f_d_path_manhattan_m" not in pd.read_csv(path, nrows=1).columns:
        pytest.skip("needs data/results from a current `make reproduce`")
    return pd.read_csv(path)


KEYS = [c.key for c in verdicts.CLAIMS if c.key != "td_rises"]


@pytest.mark.parametrize("key", KEYS)
def test_our_verdicts_recomputed_from_table1_csv(key):
    table = _results()
    for layout, rows in table.groupby("layout"):
        rows = rows.reset_index(drop=True)
        assert verdicts.CLAIM[key].verdict(rows).word == rule(units(rows, key)), (layout, key)


def test_the_books_and_the_articles_words_are_the_rules():
    table = _results()
    u = table[table.layout == "u_lot"].reset_index(drop=True)
    if FACTS.is_file():
        book = {r["claim"]: r["verdict"] for r in json.loads(FACTS.read_text(encoding="utf-8"))["claims"]}
        for c in verdicts.CLAIMS:
            if c.stated:
                assert book[c.text] == rule(units(u, c.key)), c.key
    import importlib.util
    import sys
    spec = importlib.util.spec_from_file_location("make_article", ROOT / "tools" / "make_article.py")
    article = importlib.util.module_from_spec(spec)
    sys.modules["make_article"] = article
    spec.loader.exec_module(article)
    _, ctx = article.compute(RESULTS)
    for c, row in zip(verdicts.CLAIMS, ctx["claims"]):
        if c.stated:
            assert row["ours_word"] == rule(units(u, c.key)), c.key


def test_every_readings_verdict_recomputed_from_the_results():
    table = _results()
    path = RESULTS / "table1_readings.csv"
    if not path.is_file():
        pytest.skip("needs data/results/table1_readings.csv from `make reproduce`")
    variants = pd.read_csv(path)
    for reading in multiverse.READINGS:
        rows = table[table.layout == reading.layout].set_index(["slot", "way"])
        mine = variants[variants.reading == reading.name].set_index(["slot", "way"])
        rows = pd.concat([rows.drop(index=mine.index, errors="ignore"), mine]).reset_index()
        # The reading's TD columns, by hand.
        if reading.td == "eq10_manhattan":
            rows = rows.assign(f_d_path_m=rows.f_d_path_manhattan_m, f_d_driven_m=rows.f_d_driven_manhattan_m)
        elif reading.td == "length_driven":
            rows = rows.assign(f_d_path_m=rows.driven_cm, f_d_driven_m=rows.driven_cm)
        for key in KEYS:
            assert verdicts.CLAIM[key].verdict(
                multiverse.assemble(table, variants, [reading])[reading.name], reading).word == rule(units(rows, key)), \
                (reading.name, key)


def test_the_chapters_sentences_on_baselines_and_readings():
    paper = table1.load_paper_table1()
    t = paper.assign(f_d_path_m=paper.paper_td_cm, tt_min=paper.paper_tt_min)     # ours = the paper's: rho 1
    lot = parking.load_lot("paper")
    base = multiverse.correlation_baselines({"u_lot": (t, lot)}, 200, seed=0)
    assert np.allclose(base.spearman_rho, 1.0) and base.p_permutation.max() < 0.05
    slot_rho = pd.Series(t.slot).rank().corr(t.paper_td_cm.rank())
    assert multiverse.rho_sentence(base, "u_lot", "TD, all 22").startswith(
        f"rho = 1.00 (permutation p = 0.0050), against {slot_rho:.2f} for slot-number order")
    ranks = pd.DataFrame(dict(ours=["f_d_path_m", "driven_cm"], spearman_rho=[0.9, 0.8]))
    readings, variants, tables = multiverse.judge_readings(lot, t.assign(layout="u_lot"), drive=False)
    assert readings == [multiverse.BASELINE] and variants.empty
    facts = multiverse.chapter_facts(base, paper, ranks, t, multiverse.BASELINE, tables, readings)
    assert facts["td_rho_range"] == "0.80 to 0.90" and facts["readings_other"] == "0"
    assert facts["redundancy"].startswith("the paper's forward TDs rank exactly as its backward TDs")
    assert "rho_u_td_all" in facts and "rho_fitted_td_all" not in facts
    assert facts["v_forward_quicker"] == "holds (8 of 8)"        # the paper's own TTs, read as ours
    assert "v_no_collision" not in facts                          # no contacts column: the claim covers nothing here
