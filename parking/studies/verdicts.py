"""The verdict rule, written once, and the paper's claims about Table 1 judged by it (Sections 3.3 and 4, the
Abstract and the Conclusion).

* :data:`RULE` is the rule in words; the book's notes chapter, its first page and the article quote this
  text (the MyST substitution ``{{ verdict_rule }}``, the article's ``rule`` value), so it is written here only.
* :func:`judge` applies it to a claim's units (the perpendicular slots, the parkings, ...): **holds** at
  every unit, **holds in part** at k of n (named), **fails** at none, **not testable from the paper** when
  there is no number to judge. :func:`compare` makes the units' truth values from two columns: strictly
  (the paper gives no tolerance for any claim of Table 1), and, for the sensitivity, within 1 % and 5 %.
* :data:`CLAIMS` are the claims, each a function of a table (one layout's 22 rows, :func:`parking.studies.table1.table1`)
  and a :class:`~parking.studies.multiverse.Reading` that says which column is TD; :func:`claims_table`
  judges every claim on ours and on the paper's numbers, and :func:`facts` words the rows of the book's
  findings table with :meth:`Verdict.phrase`, so that no verdict word is typed anywhere else.

F_t (Eq. 11) is a sum over the path's positions of distance over average speed, that is of times in seconds;
it is not an energy, so the energy claims are judged on the simulated mechanical energy (``energy_j``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import pandas as pd

from parking.config import FACING_PAIRINGS
from parking.studies.layouts import KINDS

#: The verdict rule, as the notes chapter, the first page and the article quote it.
RULE = ("A claim covers units: the perpendicular slots, the parkings, or the pairs it compares. It **holds** "
        "when it is true at every unit it covers, **holds in part** when it is true at k of its n units (the "
        "units named), and **fails** when it is true at none; it is **not testable from the paper** when the "
        "paper prints no number for it. A comparison allows a tolerance only where the paper gives one; the "
        "paper gives none for any claim about Table 1, so each is judged strictly, and its verdict at a "
        "tolerance of 1 % and of 5 % is shown beside it (a sensitivity), so that no tolerance of ours decides it.")
#: The verdict words, in the rule's order.
WORDS = ("holds", "holds in part", "fails", "not testable from the paper")
#: The tolerances (relative) of the sensitivity: the verdict itself is the first.
TOLERANCES = (0.0, 0.01, 0.05)
#: What a cell of "fails at" (or "holds at") says when there is no such unit.
NONE = "—"
#: The relations a comparison claim states between its two columns.
RELATIONS = ("<", ">", "≅")


@dataclass(frozen=True)
class Verdict:
    """A claim's verdict: the units where it is true and where it is not (empty both: not testable)."""

    holds_at: tuple[str, ...] = ()
    fails_at: tuple[str, ...] = ()

    @property
    def testable(self) -> bool:
        return bool(self.holds_at or self.fails_at)

    @property
    def k(self) -> int:
        return len(self.holds_at)

    @property
    def n(self) -> int:
        return len(self.holds_at) + len(self.fails_at)

    @property
    def word(self) -> str:
        if not self.testable:
            return WORDS[3]
        if not self.fails_at:
            return WORDS[0]
        return WORDS[2] if not self.holds_at else WORDS[1]

    def phrase(self) -> str:
        """The verdict as the book prints it: "holds in part (7 of 8)"."""
        return self.word if not self.testable else f"{self.word} ({self.k} of {self.n})"

    @staticmethod
    def where(units) -> str:
        return ", ".join(units) if units else NONE


def judge(ok) -> Verdict:
    """The rule: ``ok`` maps each unit the claim covers to whether the claim is true there; None: no numbers."""
    if ok is None:
        return Verdict()
    items = list(ok.items())
    if not items:
        raise ValueError("a claim must cover at least one unit")
    return Verdict(tuple(str(u) for u, v in items if bool(v)), tuple(str(u) for u, v in items if not bool(v)))


def compare(a: pd.Series, b: pd.Series, relation: str, tolerance: float = 0.0) -> pd.Series:
    """Unit by unit: ``a < b``, ``a > b`` or ``a ≅ b``. Two values within ``tolerance`` of ``a`` (relative)
    are equal: neither is less, and they are about the same; with no tolerance only equal values are."""
    if relation not in RELATIONS:
        raise ValueError(f"unknown relation {relation!r}; choose from {', '.join(RELATIONS)}")
    if not (tolerance >= 0 and math.isfinite(tolerance)):
        raise ValueError(f"tolerance must be a relative tolerance >= 0; got {tolerance!r}")
    a, b = a.astype(float), b.astype(float)
    close = (a - b).abs() <= tolerance * a.abs()
    if relation == "≅":
        return close
    return ((a < b) if relation == "<" else (a > b)) & ~close


# --------------------------------------------------------------------------------------- the claims' columns


def _way(table: pd.DataFrame, way: str, column: str) -> pd.Series:
    return table[table.way == way].set_index("slot")[column]


def perpendicular(table: pd.DataFrame, column: str, first: str, second: str) -> tuple[pd.Series, pd.Series]:
    """``column`` of the ``first`` and ``second`` way of parking at each perpendicular slot that has both,
    indexed by the slot's number as text (the claim's units)."""
    a, b = _way(table, first, column), _way(table, second, column)
    common = [n for n in sorted(a.index) if n in b.index]
    label = [str(int(n)) for n in common]
    return pd.Series(a.loc[common].to_numpy(), label), pd.Series(b.loc[common].to_numpy(), label)


def parallel_pairs(table: pd.DataFrame, column: str, pairing: str = "table1") -> tuple[pd.Series, pd.Series]:
    """``column`` of each parallel parking and of the forward parking of the slot facing it in ``pairing``
    (:data:`parking.config.FACING_PAIRINGS`), the units labelled "5 vs 2"."""
    par, fwd = _way(table, "parallel", column), _way(table, "forward", column)
    pairs = [(p, f) for p, f in FACING_PAIRINGS[pairing] if p in par.index and f in fwd.index]
    label = [f"{p} vs {f}" for p, f in pairs]
    return (pd.Series([par[p] for p, _ in pairs], label, dtype=float),
            pd.Series([fwd[f] for _, f in pairs], label, dtype=float))


def parkings(table: pd.DataFrame, ok: pd.Series) -> pd.Series:
    """``ok`` (one value per row) labelled by parking, "1 backward"."""
    return pd.Series(ok.to_numpy(), [f"{int(s)} {w}" for s, w in zip(table.slot, table.way)])


#: Which column each reading of TD takes (:class:`parking.studies.multiverse.Reading`'s ``td``): on the planned
#: path (the TD column, the "distance on a path") and on the whole drive (the "traveled distance ... the same").
#: "eq10_driven" is the other reading of TD (Eq. 10 on the driven trajectory for both).
TD_ON_PATH = {"eq10_euclidean": "f_d_path_m", "eq10_manhattan": "f_d_path_manhattan_m", "length_driven": "driven_cm",
              "eq10_driven": "f_d_driven_m"}
TD_IN_ALL = {"eq10_euclidean": "f_d_driven_m", "eq10_manhattan": "f_d_driven_manhattan_m", "length_driven": "driven_cm",
             "eq10_driven": "f_d_driven_m"}


@dataclass(frozen=True)
class Claim:
    """One claim: its text and where the paper makes it, and how to read its units off a table.

    ``ours(table, reading)`` and ``paper(table)`` return either the two columns the claim compares by
    ``relation`` or, with ``relation`` None, each unit's truth value; ``paper`` None: the paper prints no
    number for it. ``construction(reading)`` names why the claim holds by the reading's construction, if it does.
    """

    key: str
    text: str
    units: str
    relation: str | None
    ours: Callable
    paper: Callable | None = None
    measure: str = ""
    stated: bool = True
    construction: Callable = field(default=lambda reading: "")
    where: str = "table1.md#the-papers-claims"

    def units_ok(self, table, reading=None, tolerance: float = 0.0, side: str = "ours"):
        """Each unit's truth value, on ours or on the paper's numbers (None: not testable from the paper)."""
        if side == "paper":
            if self.paper is None:
                return None
            got = self.paper(table)
        else:
            got = self.ours(table, reading)
        return compare(*got, self.relation, tolerance) if self.relation else got

    def verdict(self, table, reading=None, tolerance: float = 0.0, side: str = "ours") -> Verdict:
        return judge(self.units_ok(table, reading, tolerance, side))

    def covers(self, table, reading=None) -> bool:
        """Whether ``table`` holds any unit of the claim (a table of a few slots may hold none, a table without
        the claim's columns none)."""
        try:
            return len(self.units_ok(table, reading)) > 0
        except (KeyError, AttributeError):
            return False


def covered(table, reading=None) -> tuple[Claim, ...]:
    """The claims of :data:`CLAIMS` that ``table`` holds units of, in their order."""
    return tuple(c for c in CLAIMS if c.covers(table, reading))


def _td(reading) -> str:
    return getattr(reading, "td", "eq10_euclidean")


def _path_construction(reading) -> str:
    if _td(reading) in ("eq10_euclidean", "eq10_manhattan") and getattr(reading, "forward_path", "into_slot") == "into_slot":
        return ("by construction: the backward path ends at the slot's mouth and the forward one runs on into the "
                "slot, so Eq. 10 on the backward path sums fewer positions")
    return ""


def _rise_units(table: pd.DataFrame, column: str) -> pd.Series:
    """Each step from one slot to the next within a run of one kind (1-4, 5-10, 11-14) and a way: whether
    ``column`` rises."""
    out = {}
    for way, rows in table.groupby("way", sort=False):
        values = rows.set_index("slot")[column].sort_index()
        slots = list(values.index)
        for a, b in zip(slots, slots[1:]):
            if b == a + 1 and KINDS.get(a) == KINDS.get(b):
                out[f"{way} {a} → {b}"] = bool(values[b] > values[a])
    return pd.Series(out, dtype=bool)


CLAIMS: tuple[Claim, ...] = (
    Claim("forward_quicker", "Forward parking takes less time than backward (Section 4, Table 1)",
          "perpendicular slots", "<", lambda t, r: perpendicular(t, "tt_min", "forward", "backward"),
          lambda t: perpendicular(t, "paper_tt_min", "forward", "backward"), "TT"),
    Claim("backward_shorter", "Backward parking travels a shorter distance on its path, TD (Section 4, Table 1)",
          "perpendicular slots", "<", lambda t, r: perpendicular(t, TD_ON_PATH[_td(r)], "backward", "forward"),
          lambda t: perpendicular(t, "paper_td_cm", "backward", "forward"), "TD",
          construction=_path_construction),
    Claim("backward_generated_faster", "Backward paths take less time to generate (Section 4)",
          "perpendicular slots", "<", lambda t, r: perpendicular(t, "expanded", "backward", "forward"),
          lambda t: perpendicular(t, "paper_pgt_min", "backward", "forward"),
          "PGT (ours: nodes A* expands, which unlike a time do not vary from run to run)"),
    Claim("same_distance", "Forward and backward parking travel about the same distance in all, "
                           "F_D,forward ≅ F_D,backward (Sections 3.3 and 4)",
          "perpendicular slots", "≅", lambda t, r: perpendicular(t, TD_IN_ALL[_td(r)], "forward", "backward"),
          None, "Eq. 10 (or the length) on the whole drive, manoeuvre included"),
    Claim("no_collision", "No collision in any parking, of all three ways (Abstract, Conclusion): walls and cars",
          "parkings", None, lambda t, r: parkings(t, t.contacts.fillna(0) == 0), None, "contacts"),
    Claim("no_collision_lines", "No collision, the painted lines counted as the obstacles Section 3.1 makes them "
                                "(Abstract, Conclusion)",
          "parkings", None,
          lambda t, r: parkings(t, (t.contacts.fillna(0) == 0) & (t.line_crossings.fillna(0) == 0)), None,
          "contacts and line crossings"),
    Claim("backward_more_energy", "Backward parking costs more energy than forward (Section 4, Conclusion)",
          "perpendicular slots", ">", lambda t, r: perpendicular(t, "energy_j", "backward", "forward"), None,
          "the simulated mechanical energy (the paper's F_t, Eq. 11, is a sum of times, not an energy)",
          where="beyond.md#ways-of-parking-and-energy"),
    Claim("parallel_slower", "Parallel parking takes more time than forward (Conclusion)",
          "parallel slots, each against the forward parking of the slot facing it in Table 1's pairing", ">",
          lambda t, r: parallel_pairs(t, "tt_min"), lambda t: parallel_pairs(t, "paper_tt_min"), "TT"),
    Claim("parallel_more_energy", "Parallel parking costs more energy than forward (Conclusion)",
          "parallel slots, each against the forward parking of the slot facing it in Table 1's pairing", ">",
          lambda t, r: parallel_pairs(t, "energy_j"), None, "the simulated mechanical energy",
          where="beyond.md#ways-of-parking-and-energy"),
    Claim("td_rises", "TD rises with the slot number within each run of slots of one kind (1-4, 5-10, 11-14); "
                      "not a claim of the paper, which does not state it",
          "steps from a slot to the next", None, lambda t, r: _rise_units(t, TD_ON_PATH[_td(r)]),
          lambda t: _rise_units(t, "paper_td_cm"), "TD", stated=False,
          construction=lambda r: ("by construction: our lots number each row in the order the robot meets it"
                                  if _td(r) != "length_driven" else "")),
)
CLAIM = {c.key: c for c in CLAIMS}


def _at(holds_at, fails_at) -> str:
    """The "holds at" cell: "all n" when nothing fails, else the units."""
    return f"all {len(holds_at)}" if holds_at and not fails_at else Verdict.where(holds_at)


def claims_table(table: pd.DataFrame, reading=None) -> pd.DataFrame:
    """Every claim judged by :func:`judge`, on ours (strictly, and at each tolerance of :data:`TOLERANCES`
    for a comparison) and on the paper's numbers: the book's claims table."""
    rows = []
    for c in covered(table, reading):
        ours = c.verdict(table, reading)
        paper = c.verdict(table, reading, side="paper")
        row = dict(claim=c.text, verdict_ours=ours.phrase(), holds_at=_at(ours.holds_at, ours.fails_at),
                   fails_at=Verdict.where(ours.fails_at))
        for tol in TOLERANCES[1:]:
            row[f"at_{round(100 * tol)}_pct"] = c.verdict(table, reading, tol).phrase() if c.relation else NONE
        row.update(paper_verdict=paper.phrase(),
                   paper_holds_at=_at(paper.holds_at, paper.fails_at) if paper.testable else NONE,
                   paper_fails_at=Verdict.where(paper.fails_at) if paper.testable else NONE,
                   construction=c.construction(reading) or NONE)
        rows.append(row)
    return pd.DataFrame(rows)


def phrases(table: pd.DataFrame, reading=None) -> dict[str, str]:
    """Every claim's verdict phrase for the chapter's text: ``v_CLAIM`` (ours), ``vp_CLAIM`` (the paper's
    numbers) and, for a comparison, ``v_CLAIM_1`` and ``v_CLAIM_5`` (within 1 % and 5 %)."""
    out = {}
    for c in covered(table, reading):
        out[f"v_{c.key}"] = c.verdict(table, reading).phrase()
        out[f"vp_{c.key}"] = c.verdict(table, reading, side="paper").phrase()
        if c.relation:
            for tol in TOLERANCES[1:]:
                out[f"v_{c.key}_{round(100 * tol)}"] = c.verdict(table, reading, tol).phrase()
    return out


def facts(table: pd.DataFrame, reading=None, survival: dict | None = None) -> list[dict]:
    """The rows of the first page's findings table, one per stated claim: the claim, our verdict (a word of
    :data:`WORDS`), its phrase, the numbers behind it and where it is shown; ``survival`` (claim key -> text,
    :func:`parking.studies.multiverse.survival`) adds how many readings the verdict survives."""
    rows = []
    for c in covered(table, reading):
        if not c.stated:
            continue
        ours, paper = c.verdict(table, reading), c.verdict(table, reading, side="paper")
        held = _at(ours.holds_at, ours.fails_at)
        if ours.fails_at and ours.k > len(ours.fails_at):
            held = f"the other {ours.k}"
        numbers = f"{c.measure}, over the {ours.n} {c.units}: holds at {held}; fails at {Verdict.where(ours.fails_at)}"
        if c.relation:
            numbers += "; within " + ", ".join(f"{round(100 * tol)} %: {c.verdict(table, reading, tol).phrase()}"
                                               for tol in TOLERANCES[1:])
        numbers += f". Paper: {paper.phrase()}" + (f", fails at {Verdict.where(paper.fails_at)}"
                                                   if paper.fails_at else "")
        construction = c.construction(reading)
        rows.append(dict(claim=c.text, verdict=ours.word, phrase=ours.phrase()
                         + (f", {construction.split(':')[0]}" if construction else ""),
                         numbers=numbers, where=c.where, readings=(survival or {}).get(c.key, NONE)))
    return rows
