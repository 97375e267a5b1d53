"""parking.studies.findings: the book's first-page findings, from facts files made here."""

import json

import pytest

from parking.studies import findings
from parking.io import facts_path, write_facts

ROBUSTNESS = dict(default_parked="999", default_with_free="1,000", default_rate="99.9", default_interval="99.4 to 100",
                  contacts_all="0", trials_all="1,316")
TABLE1 = dict(pgt_ratio_median="26,734", pgt_ratio_min="7,847", pgt_ratio_max="818,011", parkings="22",
              succeeded="22", contacts="0", line_crossing_parkings="6", parallel_parkings="6", tt_ratio_median="4.2", pgt_median_ms="4.40", paper_pgt_median_min="1.96",
              tt_median_min="0.30", paper_tt_median_min="1.36",
              claims=[dict(claim="Forward quicker (Section 4)", verdict="holds", phrase="holds (8 of 8)",
                           numbers="8 of 8", where="table1.md#the-papers-claims", readings="7 of 7")])
FIGURES = dict(figure4_tt_min="0.12", figure5_tt_min="0.35", figure4_paper_tt_min="0.38", figure5_paper_tt_min="1.01",
               figure4_tt_ratio="3.1", figure5_tt_ratio="2.9",
               claims=[dict(claim="Figures 4 and 5 (Section 4)", verdict="not testable from the paper", numbers="no curves",
                            where="figures.md#beside-the-paper")])
PLANNING = dict(claims=[dict(claim="Smoothing eases turns (Section 3.1)", verdict="holds", numbers="45° → 9°",
                             where="planning.md#smoothing-eq-6-7")])
SCENARIOS = dict(claims=[dict(claim="Scenario 1 | slot 1", verdict="fails", numbers="slot 5",
                              where="table1.md#scenarios-1-and-2")])


@pytest.fixture
def facts_dir(tmp_path):
    tables = tmp_path / "tables"
    for name, facts in (("robustness", ROBUSTNESS), ("table1", TABLE1), ("figures45", FIGURES),
                        ("scenarios", SCENARIOS), ("planning", PLANNING)):
        write_facts(facts, tables, name)
    return facts_path(tables, "x").parent


def test_every_fact_is_a_substitution_and_the_claims_a_table(facts_dir):
    subs = findings.substitutions(facts_dir)
    assert subs["table1_pgt_ratio_median"] == "26,734" and subs["robustness_default_rate"] == "99.9"
    assert "table1_claims" not in subs                                   # lists go to the table, not the text
    lines = subs["findings_claims"].splitlines()
    assert lines[0] == ("| The paper's claim (where it makes it) | Here | The same verdict under the other readings "
                        "| The numbers | Shown in |")
    # In the order of CLAIM_SOURCES, then the untestable ones; a "|" in a cell is escaped.
    assert lines[2] == "| Smoothing eases turns (Section 3.1) | **holds** | — | 45° → 9° | [Path planning](planning.md#smoothing-eq-6-7) |"
    lines = lines[:2] + lines[3:]
    assert lines[2] == "| Scenario 1 \\| slot 1 | **fails** | — | slot 5 | [Reproducing Table 1](table1.md#scenarios-1-and-2) |"
    # Table 1's claims print the verdict's phrase (k of n) and how many readings it survives.
    assert lines[3].startswith("| Forward quicker (Section 4) | **holds (8 of 8)** | 7 of 7 | 8 of 8 | [Reproducing Table 1]")
    assert lines[4].startswith("| Figures 4 and 5 (Section 4) | **not testable from the paper** |")
    assert len(lines) == 2 + 3 + len(findings.UNTESTABLE)
    headline = subs["findings_headline"]
    assert "| 4.40 ms | 1.96 min | 26,734 (from 7,847 to 818,011) |" in headline
    assert "999 of 1,000 random trials at the default noise (99.9 %, 95 % interval 99.4 to 100 %)" in headline
    assert "| 0.12 and 0.35 min | 0.38 and 1.01 min | 3.1 and 2.9 |" in headline
    assert "0 in the 22 Table 1 parkings (6 of its 6 parallel parkings drive over a painted line" in headline
    assert subs["verdict_rule"].startswith("A claim covers units")


def test_missing_facts_or_a_bad_verdict_are_named(facts_dir):
    (facts_dir / "figures45.json").unlink()
    with pytest.raises(findings.FactsError, match="no facts for figures45"):
        findings.substitutions(facts_dir)
    bad = dict(FIGURES, claims=[dict(FIGURES["claims"][0], verdict="maybe")])
    (facts_dir / "figures45.json").write_text(json.dumps(bad))
    with pytest.raises(findings.FactsError, match="verdict 'maybe'"):
        findings.substitutions(facts_dir)
