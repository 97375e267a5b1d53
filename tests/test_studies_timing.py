"""The timing rule (parking.studies.timing) on hand-computed cases."""

import math

import pytest

from parking.studies import timing


def test_clearly_faster_holds():
    # median 0.5, IQR 0.45..0.55 = 0.1; margin to 1 is 0.5 = 5 spreads
    c = timing.sample([0.4, 0.45, 0.5, 0.55, 0.6], "<", 1.0)
    assert (c.median, round(c.q1, 9), round(c.q3, 9), round(c.spread, 9), c.n) == (0.5, 0.45, 0.55, 0.1, 5)
    assert c.verdict == "holds"
    assert c.margin_spreads == pytest.approx(5.0)


def test_clearly_slower_is_contradicted():
    c = timing.sample([1.4, 1.45, 1.5, 1.55, 1.6], "<", 1.0)
    assert c.verdict == "contradicted"
    assert c.margin_spreads == pytest.approx(-5.0)
    # the same sample claimed the other way holds
    assert timing.sample([1.4, 1.45, 1.5, 1.55, 1.6], ">", 1.0).verdict == "holds"


def test_overlapping_is_within_the_spread():
    # median 0.9, IQR 0.1: a margin of one spread decides nothing, either way
    assert timing.sample([0.8, 0.85, 0.9, 0.95, 1.0], "<", 1.0).verdict == "within the spread"
    assert timing.sample([1.0, 1.05, 1.1, 1.15, 1.2], "<", 1.0).verdict == "within the spread"


def test_exactly_three_spreads_is_enough():
    assert timing.verdict(0.7, 0.1, "<", 1.0, 5) == "holds"          # margin 0.3 = 3 x 0.1
    assert timing.verdict(0.71, 0.1, "<", 1.0, 5) == "within the spread"
    assert timing.verdict(1.3, 0.1, "<", 1.0, 5) == "contradicted"


def test_no_spread_needs_a_margin_and_samples():
    assert timing.verdict(0.5, 0.0, "<", 1.0, 5) == "holds"
    assert timing.verdict(1.0, 0.0, "<", 1.0, 5) == "within the spread"   # on the bound: nothing decided
    assert timing.sample([0.5, 0.5], "<", 1.0).verdict == "too few samples"
    assert timing.sample([], "<", 1.0).verdict == "too few samples"
    assert timing.sample([math.nan, 0.5, math.inf, 0.5, 0.5], "<", 1.0).n == 3


def test_difference_adds_the_two_spreads():
    a = [1.0, 1.1, 1.2, 1.3, 1.4]        # median 1.2, IQR 0.2
    b = [2.0, 2.1, 2.2, 2.3, 2.4]        # median 2.2, IQR 0.2
    c = timing.difference(a, b, "<")
    assert c.median == pytest.approx(-1.0) and c.spread == pytest.approx(0.4)
    assert c.verdict == "within the spread"                # a margin of 1.0 is 2.5 spreads of 0.4
    assert timing.difference(a, [x + 1.5 for x in b], "<").verdict == "holds"     # 2.5 >= 3 x 0.4
    assert timing.difference([x + 1.5 for x in b], a, "<").verdict == "contradicted"


def test_overall_every_member():
    assert timing.overall(["holds", "holds"]) == "holds"
    assert timing.overall(["holds", "within the spread"]) == "within the spread"
    assert timing.overall(["holds", "within the spread", "contradicted"]) == "contradicted"
    assert timing.overall(["too few samples"] * 2) == "too few samples"
    assert timing.overall([]) == "too few samples"
    with pytest.raises(ValueError):
        timing.overall(["faster"])


def test_bad_input():
    with pytest.raises(ValueError):
        timing.verdict(1.0, 0.1, "<=", 1.0, 5)
    with pytest.raises(ValueError):
        timing.verdict(1.0, -0.1, "<", 1.0, 5)


def test_record_and_sentence():
    c = timing.sample([0.4, 0.45, 0.5, 0.55, 0.6], "<", 1.0, what="JPS+ / JPS")
    r = c.record()
    assert r["verdict"] == "holds" and r["n"] == 5 and r["what"] == "JPS+ / JPS"
    assert c.text("{:.2f}", "x") == "median 0.50x, IQR 0.45-0.55x, n = 5"
    assert timing.sentence(c, "JPS+ faster than JPS") == \
        "JPS+ faster than JPS: seen in this run, beyond three spreads (median 0.50, IQR 0.45-0.55, n = 5)"
    slow = timing.sample([0.8, 0.85, 0.9, 0.95, 1.0], "<", 1.0)
    assert timing.sentence(slow, "JPS+ faster than JPS").startswith(
        "JPS+ faster than JPS: not decided by this run, within the spread")
    table = timing.frame({"JPS+ faster": {"8room": c, "maze": slow}})
    assert table.verdict.tolist() == ["holds", "within the spread"] and table.n.tolist() == [5, 5]
    assert table["margin (spreads)"].round(6).tolist() == [5.0, 1.0]


def test_tally_names_every_member_that_does_not_hold():
    fast = timing.sample([0.4, 0.45, 0.5, 0.55, 0.6], "<", 1.0)
    faster = timing.sample([0.2, 0.25, 0.3, 0.35, 0.4], "<", 1.0)
    close = timing.sample([0.8, 0.85, 0.9, 0.95, 1.0], "<", 1.0)
    assert timing.tally({"a": fast, "b": faster, "c": close}) == \
        "on 2 of 3 maps beyond three spreads (medians 0.30 to 0.50); " \
        "within the spread on c (median 0.90, IQR 0.85-0.95, n = 5)"
    assert timing.tally({"c": close}, members="radii") == \
        "on 0 of 1 radii beyond three spreads; within the spread on c (median 0.90, IQR 0.85-0.95, n = 5)"


def test_from_quartiles_is_sample():
    values = [3.0, 1.0, 2.0, 5.0, 4.0]
    q1, med, q3, n = timing.quartiles(values)
    assert timing.from_quartiles(q1, med, q3, n, ">", 1.0) == timing.sample(values, ">", 1.0)


def test_a_ratio_is_judged_in_factors():
    # speed-ups 40x-60x (median 50x) against a bound of 10x: in units of x the margin of 40 is under three spreads
    # of 20, in factors it is log(5) = 1.61 against three spreads of log(1.5) = 0.41
    speedups = [35.0, 40.0, 50.0, 60.0, 70.0]
    assert timing.sample(speedups, ">", 10.0).verdict == "within the spread"
    c = timing.sample(speedups, ">", 10.0, log=True)
    assert c.verdict == "holds" and c.margin_spreads == pytest.approx(math.log(5) / math.log(1.5))
    # near 1 the scales agree: 0.98 with IQR 0.97-0.99 decides nothing either way
    near = [0.96, 0.97, 0.98, 0.99, 1.0]
    assert timing.sample(near, "<", 1.0).verdict == timing.sample(near, "<", 1.0, log=True).verdict == "within the spread"
    assert timing.sample([0.0, 0.0, 0.0, 1.0], "<", 5.0, log=True).verdict == "too few samples"   # no logarithm of 0
    assert timing.frame({"x": {"a": c}}).scale.tolist() == ["log"]
