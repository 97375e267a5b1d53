"""parking.studies.layouts against the paper's text, hand computations and scipy."""

import numpy as np
import pandas as pd
import pytest
import scipy.stats

import parking
from parking.studies import layouts


def test_u_lot_is_the_paper_lots_geometry():
    u, paper = parking.load_lot("u_lot"), parking.load_lot("paper")
    assert u.name == "u_lot" and u.camera == paper.camera and u.start_pose == paper.start_pose
    assert all((a.polygon_m == b.polygon_m).all() and a.kind == b.kind for a, b in zip(u.slots, paper.slots))


def test_every_member_satisfies_what_the_text_fixes():
    members = layouts.family()
    assert {(m.island, m.south_travel) for m in members} == {(i, s) for i in layouts.ISLANDS for s in layouts.SOUTH_TRAVEL}
    for m in members:
        assert [s.number for s in m.lot.slots] == list(range(1, 15))
        assert [s.kind for s in m.lot.slots] == ["perpendicular"] * 4 + ["parallel"] * 6 + ["perpendicular"] * 4
        assert m.lot.camera.resolution_px == 512 and m.lot.camera.m_per_px == pytest.approx(0.01075269)
        assert 5.2 < 512 * m.lot.camera.m_per_px < 5.6                     # "about 5.5 m" seen by the camera


def test_free_island_leaves_a_passage_at_the_entrance_end():
    joined, free = layouts.layout(1.05, 0.7, "joined"), layouts.layout(1.05, 0.7, "free")
    inner = free.interior_m[0]
    (jx0, *_), (fx0, *_) = (np.min(lot.walls[-1], axis=0) for lot in (joined, free))
    assert jx0 == pytest.approx(inner, abs=1e-6) and fx0 == pytest.approx(inner + 1.05, abs=1e-6)


def test_south_numbered_east_runs_west_to_east():
    lot = layouts.layout(1.05, 0.7, "free", "east")
    xs = [lot.slot(n).poses["backward"].x_m for n in (11, 12, 13, 14)]
    assert xs == sorted(xs) and all(lot.slot(n).travel == "east" for n in range(8, 15))
    with pytest.raises(ValueError, match="south_travel"):
        layouts.layout(south_travel="north")


def test_backward_rho_of_the_u_by_hand():
    # Our planned backward TDs rise 1, 2, 3, 4, 11, 12, 13, 14; the paper's (254, 524, 917, 1333, 771, 1241,
    # 1779, 2143) rank 1, 2, 4, 6, 3, 5, 7, 8: sum d^2 = 10, rho = 1 - 6 * 10 / (8 * 63).
    b = layouts.planned_tds(parking.load_lot("paper"), ways=("backward",))
    assert list(b.slot) == [1, 2, 3, 4, 11, 12, 13, 14] and b.f_d_path_m.is_monotonic_increasing
    assert layouts.spearman(b.f_d_path_m, b.paper_td_cm) == pytest.approx(1 - 60 / 504)


def test_bootstrap_spearman_matches_scipy_and_brackets_it():
    rng = np.random.default_rng(1)
    a = rng.normal(size=15)
    b = a + rng.normal(0, 0.7, size=15)
    rho, lo, hi = layouts.bootstrap_spearman(a, b, n=500, seed=2)
    assert rho == pytest.approx(scipy.stats.spearmanr(a, b).statistic, abs=1e-12)
    assert lo <= rho <= hi
    assert layouts.bootstrap_spearman(np.arange(6), np.arange(6) ** 2, n=50) == pytest.approx((1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="at least 3"):
        layouts.bootstrap_spearman([1, 2], [1, 2])


def test_held_out_uses_only_the_rows_not_fitted_on():
    t = pd.DataFrame(dict(slot=[1, 2, 3, 1, 2, 3, 5, 6, 7], way=["backward"] * 3 + ["forward"] * 3 + ["parallel"] * 3,
                          f_d_path_m=[3, 2, 1, 1, 2, 3, 1, 2, 3], paper_td_cm=[1, 2, 3] * 3,
                          tt_min=np.arange(9.0), paper_tt_min=np.arange(9.0)))
    h = layouts.held_out(t, "hand", n=50).set_index("rows")
    assert h.loc["TD, forward and parallel (held out)", "spearman_rho"] == pytest.approx(
        scipy.stats.spearmanr([1, 2, 3] * 2, [1, 2, 3] * 2).statistic)
    assert h.loc["TD, backward (fitted on)", "spearman_rho"] == pytest.approx(-1.0)
    assert h.loc["TT, all 22 (held out)", "n"] == 9
