"""The book's findings: each claim of the paper (Sections 3.3 and 4, the Abstract and the Conclusion) with
its verdict here, and the headline comparisons with the paper's Table 1.

The notebooks write what their chapters quote as JSON facts
(``parking.io.write_facts``: ``book/generated/facts/NAME.json``), each claim as a row
``{claim, verdict, numbers, where}`` (and, for Table 1's claims, ``phrase`` and ``readings``), the verdict a
word of the one rule, :data:`parking.studies.verdicts.WORDS`, given by its function. This module gathers them for the book's first page; ``book/_ext/findings.py`` turns them into MyST
substitutions when the book is built: every fact as ``{{ NAME_key }}``, the claims as
``{{ findings_claims }}`` and the headline comparisons as ``{{ findings_headline }}`` (Markdown tables),
so that no number on the page is typed by hand.
"""

from __future__ import annotations

import json
from pathlib import Path

from parking.errors import FactsError

from parking.studies import verdicts

#: The chapters whose facts hold claims, in the order of the findings table.
CLAIM_SOURCES = ("planning", "scenarios", "table1", "figures45")
VERDICTS = verdicts.WORDS

#: Claims the paper makes that nothing here can test, and why.
UNTESTABLE = (
    dict(claim="Parking on a known map with A* takes less time and energy than finding a free slot by a "
               "vision-based method (Conclusion)", verdict=verdicts.judge(None).word, where="notes.md",
         numbers="no vision-based method is reproduced here to compare with"),
)


def load(facts_dir) -> dict[str, dict]:
    """Every chapter's facts: ``{name: facts}`` from ``facts_dir/*.json``."""
    facts_dir = Path(facts_dir)
    found = {p.stem: json.loads(p.read_text(encoding="utf-8")) for p in sorted(facts_dir.glob("*.json"))}
    missing = [name for name in (*CLAIM_SOURCES, "robustness") if name not in found]
    if missing:
        raise FactsError(f"no facts for {', '.join(missing)} in {facts_dir}: run their notebooks (make experiments)")
    return found


def claims(facts: dict[str, dict]) -> list[dict]:
    """The rows of the findings table: the claims of every chapter in :data:`CLAIM_SOURCES`, then :data:`UNTESTABLE`."""
    rows = [row for name in CLAIM_SOURCES for row in facts[name].get("claims", [])] + list(UNTESTABLE)
    for row in rows:
        if row.get("verdict") not in VERDICTS:
            raise FactsError(f"claim {row.get('claim')!r}: verdict {row.get('verdict')!r} is not one of {VERDICTS}")
        for key in ("claim", "numbers", "where"):
            if not row.get(key):
                raise FactsError(f"claim {row.get('claim')!r} has no {key}")
    return rows


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown pipe table."""
    lines = ["| " + " | ".join(map(_cell, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(_cell, row)) + " |" for row in rows]
    return "\n".join(lines)


def _link(where: str, label: str) -> str:
    return f"[{label}]({where})"


#: The chapters' titles, for the links of the findings tables.
CHAPTERS = {"planning": "Path planning", "table1": "Reproducing Table 1", "figures": "Figures 4 and 5",
            "robustness": "Robustness", "beyond": "Beyond the paper", "notes": "Reproduction notes"}


def _chapter(where: str) -> str:
    page = where.split(".md")[0]
    return CHAPTERS.get(page, page)


def claims_markdown(facts: dict[str, dict]) -> str:
    rows = [[r["claim"], f"**{r.get('phrase', r['verdict'])}**", r.get("readings", verdicts.NONE), r["numbers"],
             _link(r["where"], _chapter(r["where"]))] for r in claims(facts)]
    return markdown_table(["The paper's claim (where it makes it)", "Here", "The same verdict under the other "
                           "readings", "The numbers", "Shown in"], rows)


def headline(facts: dict[str, dict]) -> list[list[str]]:
    """The headline comparisons: PGT and TT beside the paper's, success and contacts, each with where it is shown."""
    t, r, f = facts["table1"], facts["robustness"], facts["figures45"]
    return [
        ["Path generation time (PGT), median over the 22 parkings",
         f"{t['pgt_median_ms']} ms", f"{t['paper_pgt_median_min']} min",
         f"{t['pgt_ratio_median']} (from {t['pgt_ratio_min']} to {t['pgt_ratio_max']})",
         _link("table1.md#path-generation-time", CHAPTERS["table1"])],
        ["Travel time (TT), median over the 22 parkings", f"{t['tt_median_min']} min (simulated)",
         f"{t['paper_tt_median_min']} min", t["tt_ratio_median"], _link("table1.md#travelling-time", CHAPTERS["table1"])],
        ["TT of Figure 4's and Figure 5's parkings (slots 1 and 11, forward)",
         f"{f['figure4_tt_min']} and {f['figure5_tt_min']} min", f"{f['figure4_paper_tt_min']} and "
         f"{f['figure5_paper_tt_min']} min", f"{f['figure4_tt_ratio']} and {f['figure5_tt_ratio']}",
         _link("figures.md#beside-the-paper", CHAPTERS["figures"])],
        ["Success rate",
         f"{t['succeeded']} of {t['parkings']} Table 1 parkings; {r['default_parked']} of {r['default_with_free']} "
         f"random trials at the default noise ({r['default_rate']} %, 95 % interval {r['default_interval']} %)",
         "every parking (stated)", "", _link("robustness.md#at-the-default-noise", CHAPTERS["robustness"])],
        ["Contacts with walls or cars",
         f"{t['contacts']} in the {t['parkings']} Table 1 parkings ({t['line_crossing_parkings']} of its "
         f"{t['parallel_parkings']} parallel parkings drive over a painted line, an obstacle to the paper); "
         f"{r['contacts_all']} in all {r['trials_all']} trials of the robustness study", "none (stated)", "",
         _link("table1.md#the-papers-claims", CHAPTERS["table1"])],
    ]


def headline_markdown(facts: dict[str, dict]) -> str:
    return markdown_table(["Comparison", "Ours", "The paper's", "The paper's over ours", "Shown in"], headline(facts))


def substitutions(facts_dir) -> dict[str, str]:
    """The book's MyST substitutions: ``NAME_key`` for every scalar fact, and the two findings tables."""
    facts = load(facts_dir)
    subs = {f"{name}_{key}": str(value) for name, values in facts.items() for key, value in values.items()
            if not isinstance(value, (list, dict))}
    subs["findings_claims"] = claims_markdown(facts)
    subs["verdict_rule"] = verdicts.RULE
    subs["findings_headline"] = headline_markdown(facts)
    return subs
