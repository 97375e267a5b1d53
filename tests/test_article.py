"""The replication article (tools/make_article.py, article/): every number it quotes comes from data/results.

The checker is tested on small pages of known content (it must flag a number typed by hand and pass
placeholders and allow-listed constants); the real article is then rendered from data/results, when
`make reproduce` has produced them, and checked: no stray number, every placeholder from a results
file, and its Table 1 (reproduced) equal, cell by cell, to data/results/table1.csv read here directly.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("make_article", ROOT / "tools" / "make_article.py")
make_article = importlib.util.module_from_spec(spec)
sys.modules["make_article"] = make_article   # its dataclass looks its module up there
spec.loader.exec_module(make_article)

RESULTS = ROOT / "data" / "results"


def _results_ready() -> bool:
    path = RESULTS / "table1.csv"
    return path.is_file() and "layout" in pd.read_csv(path, nrows=1).columns


needs_results = pytest.mark.skipif(not _results_ready(),
                                   reason="needs data/results from a current `make reproduce`")


def _span(key: str, text: str) -> str:
    return f'<span class="v" data-key="{key}">{text}</span>'


# ------------------------------------------------------------------ the checker, on pages of known content


def test_a_number_typed_by_hand_is_flagged():
    page = f"<p>Our TD ranks like the paper's (rho = {_span('rho', '0.88')}), its TT 0.91.</p>"
    stray = make_article.stray_numbers(page)
    assert len(stray) == 1 and "'0.91'" in stray[0], stray


def test_placeholders_and_allowed_constants_pass():
    page = ("<p>Table 1 of the 2021 paper, Eq. 10 and Eqs. 6-7, Section 3.3, Figures 4 and 5, "
            f"the Pioneer 3-DX, scenario 2, data/results/figure4.csv and [3]: {_span('a', '22')} parkings, "
            f"{_span('b', 'not at slot 1, 2, 14 (PGT)')}.</p><style>p {{ margin: 2mm; }}</style>")
    assert make_article.stray_numbers(page) == []


def test_numbers_in_tables_and_captions_are_checked_too():
    page = f"<table><tr><td>{_span('x', '254')}</td><td>479</td></tr></table><figcaption>after 12 s</figcaption>"
    stray = make_article.stray_numbers(page)
    assert [s.split()[0] for s in stray] == ["'479'", "'12'"], stray


def test_image_descriptions_are_checked():
    stray = make_article.stray_numbers('<p><img src="figure4.png" alt="the parking into slot 11"> Figure 4</p>')
    assert len(stray) == 1 and "'11'" in stray[0], stray


def test_the_commit_is_not_taken_for_a_number():
    assert make_article.stray_numbers('<p>commit <span class="commit">9fdbf21c41</span></p>') == []


def test_every_allowed_pattern_has_a_reason_and_compiles():
    for pattern, reason in make_article.ALLOWED:
        re.compile(pattern)
        assert len(reason) > 10, pattern


def test_a_placeholder_has_one_value():
    values = make_article.Values()
    values.put("n", 22)
    values.put("n", 22)
    with pytest.raises(ValueError, match="two values"):
        values.put("n", 21)
    with pytest.raises(KeyError, match="does not compute"):
        values["missing"]


def test_a_source_outside_data_results_is_reported(tmp_path):
    values = make_article.Values()
    values.put("a", 1, source="table1.csv")
    values.put("b", 2, source="nowhere.csv")
    values.put("c", 1, source="parking/studies/verdicts.py")
    (tmp_path / "table1.csv").write_text("slot\n1\n")
    bad = make_article.check_sources(values, tmp_path)
    assert len(bad) == 1 and bad[0].startswith("b:"), bad


# ------------------------------------------------------------------ the article itself, from data/results


@pytest.fixture(scope="module")
def article():
    return make_article.render(RESULTS)


class _Table1(HTMLParser):
    """The cells of the article's Table 1 (reproduced), row by row."""

    def __init__(self):
        super().__init__()
        self.rows, self._in, self._cell = [], False, None

    def handle_starttag(self, tag, attrs):
        if tag == "table" and "t1" in (dict(attrs).get("class") or ""):
            self._in = True
        elif self._in and tag == "tr":
            self.rows.append([])
        elif self._in and tag == "td":
            self._cell = ""

    def handle_endtag(self, tag):
        if tag == "table":
            self._in = False
        elif self._in and tag == "td":
            self.rows[-1].append(self._cell.strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


@needs_results
def test_the_article_quotes_no_number_by_hand(article):
    page, values = article
    assert make_article.stray_numbers(page) == []
    assert make_article.check_sources(values) == []


@needs_results
def test_every_placeholder_shown_is_computed(article):
    page, values = article
    _, keys = make_article.visible_text(page)
    assert len(keys) > 200
    assert set(keys) <= set(values.items)


@needs_results
def test_table1_reproduced_is_the_results_file(article):
    page, _ = article
    parser = _Table1()
    parser.feed(page)
    rows = [r for r in parser.rows if r]
    ours = pd.read_csv(RESULTS / "table1.csv")
    ours = ours[ours.layout == "u_lot"]
    assert len(rows) == len(ours) == 22
    for cells, (_, r) in zip(rows, ours.iterrows()):
        expected = [str(r.slot), r.way, str(int(r.paper_td_cm)), f"{r.f_d_path_m:.0f}", f"{r.driven_cm:.0f}",
                    f"{r.paper_tt_min:.2f}", f"{r.tt_min:.2f}", f"{r.paper_pgt_min:.2f}", f"{r.pgt_ms:.2f}"]
        assert cells == expected
    paper = pd.read_csv(ROOT / "data" / "paper" / "table1.csv")
    assert sorted(int(c[2]) for c in rows) == sorted(paper.td_cm)


@needs_results
def test_headline_counts_match_the_results(article):
    _, values = article
    ours = pd.read_csv(RESULTS / "table1.csv")
    ours = ours[ours.layout == "u_lot"]
    assert values.items["n_success"].text == str(int(ours.success.sum()))
    assert values.items["n_contacts"].text == str(int(ours.contacts.sum()))
    scenarios = pd.read_csv(RESULTS / "scenarios.csv")
    assert values.items["sc2_slot"].text == str(int(scenarios[scenarios.scenario == 2].slot.iloc[0]))


@needs_results
def test_a_number_typed_into_the_article_source_fails_the_check():
    source = (ROOT / "article" / "article.md").read_text(encoding="utf-8")
    marker = "## Discussion\n"
    assert marker in source
    typed = source.replace(marker, marker + "\nThe paper's robot parked slot 1 in 0.42 minutes.\n", 1)
    page, _ = make_article.render(RESULTS, source=typed)
    stray = make_article.stray_numbers(page)
    assert any("'0.42'" in s for s in stray) and any("'1'" in s for s in stray), stray


@needs_results
def test_an_unknown_placeholder_stops_the_build():
    source = (ROOT / "article" / "article.md").read_text(encoding="utf-8") + "\n{{ v.no_such_value }}\n"
    with pytest.raises(KeyError, match="no_such_value"):
        make_article.render(RESULTS, source=source)


@needs_results
def test_the_numbers_follow_the_results_files(tmp_path):
    """Render from a copy of data/results with every travelling time halved: the article's TTs follow."""
    import shutil

    results = tmp_path / "results"
    shutil.copytree(RESULTS, results)
    table = pd.read_csv(results / "table1.csv")
    table["tt_min"] = table.tt_min / 2
    table.to_csv(results / "table1.csv", index=False)
    readings = pd.read_csv(results / "table1_readings.csv")     # the rows driven under the other readings too
    readings.assign(tt_min=readings.tt_min / 2).to_csv(results / "table1_readings.csv", index=False)
    _, halved = make_article.render(results)
    _, values = make_article.render(RESULTS)
    ours = table[table.layout == "u_lot"]
    for _, r in ours.iterrows():
        assert halved.items[f"t1_{r.slot}_{r.way}_tt"].text == f"{r.tt_min:.2f}"
    ratio = (ours.paper_tt_min / ours.tt_min).min()
    assert halved.items["tt_ratio_min"].text == f"{ratio:.1f}" != values.items["tt_ratio_min"].text
