"""Timing claims: when a measured time may decide a statement, and the words for what a run saw.

The rule (also in the README's "The pipeline" and in the book's "Your own experiment"):
a notebook asserts correctness, the paper's claims and whatever is deterministic. It does
not assert which of two timings is smaller, a ratio of timings or a speed-up factor,
unless the margin between the measured value and the claimed bound is at least
:data:`SPREADS` (three) times the spread measured in the same run. A run on a shared
machine (``make reproduce`` runs two notebooks at a time) moves timings by more than a
close comparison can bear, and a notebook must not fail on such a race.

So a timing claim is measured as a *sample* taken in one run: the two sides timed in
turn, round after round (or query after query), and the per-round or per-query ratio
of the two; or one side's repeated times against a fixed bound. Its median is compared
with the bound and its interquartile range is the spread. A ratio (a speed-up, a
real-time factor) is judged on a logarithmic scale (``log=True``): its noise grows with
it, so 50x against a bound of 10x is measured in factors, not in units of x, and near 1
the two scales agree. :func:`verdict` gives one of

* ``holds``: the median lies beyond the bound, on the claimed side, by at least
  three spreads;
* ``contradicted``: it lies on the other side by at least three spreads;
* ``within the spread``: neither; the run does not decide the claim;
* ``too few samples``: fewer than :data:`MIN_SAMPLES` values, so no spread was measured.

A notebook asserts ``verdict == "holds"`` only where the margin is by construction many
spreads (the paper's path generation time of minutes against our milliseconds);
otherwise it writes the :class:`Comparison` (median, quartiles, n, verdict) to its facts,
and the chapter's sentence is made from it (:func:`sentence`), worded as what was seen.
Where a deterministic count carries the same claim (nodes expanded, jump points), the
notebook asserts the count instead and states the timing as measured.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

#: How many spreads the margin must reach for a timing to decide a claim.
SPREADS = 3
#: Fewer values than this measure no spread (the interquartile range of one or two values says nothing).
MIN_SAMPLES = 3
VERDICTS = ("holds", "within the spread", "contradicted", "too few samples")
OPS = ("<", ">")


def verdict(median: float, spread: float, op: str, bound: float, n: int) -> str:
    """The verdict on "median ``op`` bound" given the spread (IQR) of a sample of ``n`` values."""
    if op not in OPS:
        raise ValueError(f"op must be one of {OPS}; got {op!r}")
    if n < MIN_SAMPLES or not (math.isfinite(median) and math.isfinite(spread)):
        return "too few samples"
    if spread < 0:
        raise ValueError(f"a spread is >= 0; got {spread!r}")
    margin = (bound - median) if op == "<" else (median - bound)
    if margin > 0 and margin >= SPREADS * spread:
        return "holds"
    if margin < 0 and -margin >= SPREADS * spread:
        return "contradicted"
    return "within the spread"


def overall(verdicts) -> str:
    """The verdict on a claim made for every member (every map, every row): it holds when each member's does,
    is contradicted when any member's is, and is otherwise undecided (within the spread, or too few samples)."""
    verdicts = list(verdicts)
    if not verdicts:
        return "too few samples"
    for v in verdicts:
        if v not in VERDICTS:
            raise ValueError(f"not a verdict: {v!r}")
    if all(v == "holds" for v in verdicts):
        return "holds"
    if "contradicted" in verdicts:
        return "contradicted"
    return "too few samples" if all(v == "too few samples" for v in verdicts) else "within the spread"


@dataclass(frozen=True)
class Comparison:
    """A timing claim "``what`` ``op`` ``bound``" measured as a sample in one run.

    ``median``, ``q1`` and ``q3`` are the sample's; ``spread`` is its interquartile
    range (for a difference of two unpaired samples, :func:`difference`, the sum of
    their two ranges); ``n`` the number of values.
    """

    what: str
    op: str
    bound: float
    median: float
    q1: float
    q3: float
    spread: float
    n: int
    log: bool = False

    def _judged(self) -> tuple[float, float, float]:
        """(median, spread, bound) on the scale the claim is judged on (logarithms when ``log``)."""
        if not self.log:
            return self.median, self.spread, self.bound
        if not all(math.isfinite(v) and v > 0 for v in (self.q1, self.median, self.q3, self.bound)):
            return math.nan, math.nan, math.log(self.bound) if self.bound > 0 else math.nan
        return math.log(self.median), math.log(self.q3) - math.log(self.q1), math.log(self.bound)

    @property
    def verdict(self) -> str:
        median, spread, bound = self._judged()
        return verdict(median, spread, self.op, bound, self.n)

    @property
    def margin_spreads(self) -> float:
        """The margin on the claimed side in spreads (negative: the other side; inf: no spread at all)."""
        median, spread, bound = self._judged()
        margin = (bound - median) if self.op == "<" else (median - bound)
        if spread > 0:
            return margin / spread
        return math.copysign(math.inf, margin) if margin else 0.0

    def record(self) -> dict:
        """The comparison as plain numbers, with its verdict (for JSON facts and tables)."""
        return {**asdict(self), "verdict": self.verdict}

    def text(self, fmt: str = "{:.2f}", unit: str = "") -> str:
        """The median with its quartiles and n, e.g. ``median 0.81, IQR 0.78-0.84, n = 5``."""
        if not math.isfinite(self.median):
            return "not measured"
        return (f"median {fmt.format(self.median)}{unit}, IQR {fmt.format(self.q1)}-{fmt.format(self.q3)}{unit}, "
                f"n = {self.n}")


def _finite(values) -> np.ndarray:
    a = np.asarray(values, dtype=float).ravel()
    return a[np.isfinite(a)]


def sample(values, op: str, bound: float, what: str = "", log: bool = False) -> Comparison:
    """The claim "median(values) ``op`` bound" on a sample (non-finite values are dropped); ``log`` judges it on
    a logarithmic scale (for ratios and rates)."""
    if op not in OPS:
        raise ValueError(f"op must be one of {OPS}; got {op!r}")
    q1, med, q3, n = quartiles(values)
    return Comparison(what, op, float(bound), med, q1, q3, q3 - q1, n, log)


def quartiles(values) -> tuple[float, float, float, int]:
    """(q1, median, q3, n) of the finite values (nan and 0 when there are none)."""
    a = _finite(values)
    if a.size == 0:
        return math.nan, math.nan, math.nan, 0
    q1, med, q3 = (float(v) for v in np.percentile(a, [25, 50, 75]))
    return q1, med, q3, int(a.size)


def from_quartiles(q1: float, median: float, q3: float, n: int, op: str, bound: float, what: str = "",
                   log: bool = False) -> Comparison:
    """The claim "median ``op`` bound" from a sample's quartiles, kept where the sample was measured."""
    return Comparison(what, op, float(bound), float(median), float(q1), float(q3), float(q3 - q1), int(n), log)


def difference(a, b, op: str, what: str = "") -> Comparison:
    """The claim "median(a) ``op`` median(b)" on two unpaired samples timed in the same run: the difference of
    the medians against 0, its spread the sum of the two interquartile ranges (either side's noise can close
    the gap). Prefer :func:`sample` of per-round or per-query ratios where the two sides were timed in pairs."""
    sa, sb = sample(a, op, 0.0), sample(b, op, 0.0)
    n = min(sa.n, sb.n)
    if n == 0:
        return Comparison(what, op, 0.0, math.nan, math.nan, math.nan, math.nan, 0)
    return Comparison(what, op, 0.0, sa.median - sb.median, sa.q1 - sb.q3, sa.q3 - sb.q1,
                      sa.spread + sb.spread, n)


#: How a chapter words each verdict of a claim (``{what}``: the claim's words, a noun phrase).
WORDS = {"holds": "{what}: seen in this run, beyond three spreads",
         "within the spread": "{what}: not decided by this run, within the spread",
         "contradicted": "{what}: not seen in this run, the other way beyond three spreads",
         "too few samples": "{what}: not judged, too few samples for a spread"}


def phrase(verdict_: str, claim_words: str) -> str:
    """The claim worded by its verdict (:data:`WORDS`)."""
    return WORDS[verdict_].format(what=claim_words)


def sentence(comparison: Comparison, claim_words: str, fmt: str = "{:.2f}", unit: str = "") -> str:
    """One clause for a chapter: the claim worded by its verdict, then the measured median, quartiles and n."""
    return f"{phrase(comparison.verdict, claim_words)} ({comparison.text(fmt, unit)})"


def tally(comparisons: dict, members: str = "maps", fmt: str = "{:.2f}", unit: str = "") -> str:
    """A claim made for every member, as the run saw it: how many members hold beyond three spreads (with the
    range of their medians), then each other member with its verdict and numbers, e.g.
    ``on 5 of 6 maps beyond three spreads (medians 0.41-0.63); within the spread on 8room (median 0.97, ...)``."""
    held = {k: c for k, c in comparisons.items() if c.verdict == "holds"}
    text = f"on {len(held)} of {len(comparisons)} {members} beyond three spreads"
    if held:
        lo, hi = min(c.median for c in held.values()), max(c.median for c in held.values())
        text += f" (median {fmt.format(lo)}{unit})" if len(held) == 1 else \
            f" (medians {fmt.format(lo)}{unit} to {fmt.format(hi)}{unit})"
    for name, c in comparisons.items():
        if c.verdict != "holds":
            text += f"; {c.verdict} on {name} ({c.text(fmt, unit)})"
    return text


def frame(claims: dict):
    """One row per (claim, member): ``claims`` is {claim words: {member: Comparison}}; the table a chapter shows."""
    import pandas as pd

    rows = [{"claim": claim, "member": member, "median": c.median, "q1": c.q1, "q3": c.q3, "n": c.n,
             "bound": f"{c.op} {c.bound:g}", "scale": "log" if c.log else "linear",
             "margin (spreads)": c.margin_spreads, "verdict": c.verdict}
            for claim, members in claims.items() for member, c in members.items()]
    return pd.DataFrame(rows, columns=["claim", "member", "median", "q1", "q3", "n", "bound", "scale",
                                       "margin (spreads)", "verdict"])


__all__ = ["Comparison", "MIN_SAMPLES", "OPS", "SPREADS", "VERDICTS", "WORDS", "difference", "frame", "from_quartiles",
           "overall", "phrase", "quartiles", "sample", "sentence", "tally", "verdict"]
