"""The lot study's tables against Eq. 8 by hand and the lot file's own numbers."""

import numpy as np
import pytest

from parking.studies import lot as lot_study


@pytest.fixture(scope="module")
def views(lot):
    return lot_study.views(lot, [1, 5, 10])


def test_eq8_by_hand(views):
    table = lot_study.transforms_table(views.grid, pixels=[(0, 0), (93, 93)])
    # x = col / 93 - 2.74 and y = 2.74 - row / 93 with the paper's 0.01075269 m/px.
    assert table["Eq. 8: (x, y) m"].tolist() == ["(-2.7400, 2.7400)", f"({93 * 0.01075269 - 2.74:.4f}, "
                                                 f"{2.74 - 93 * 0.01075269:.4f})"]
    assert table["to_pixel: (row, col)"].tolist() == ["(0.0000, 0.0000)", "(93.0000, 93.0000)"]
    # Eq. 9 as printed: row = 256 - 93 y.
    y = 2.74 - 93 * 0.01075269
    assert table["Eq. 9 as printed: row"].tolist() == [f"{256 - 93 * 2.74:.2f}", f"{256 - 93 * y:.2f}"]


def test_occupied_slots_and_inflation(views):
    assert views.occupied == tuple(n for n in range(1, 15) if n not in (1, 5, 10))
    assert views.radius_m == pytest.approx(0.267 + 0.03)
    assert views.cspace.occupancy.sum() > views.grid.occupancy.sum()
    assert np.all(views.cspace.occupancy[views.grid.occupancy > 0]), "inflation only adds obstacles"


def test_slots_table_has_every_slot(views, lot):
    table = lot_study.slots_table(views)
    assert table.slot.tolist() == list(range(1, 15))
    assert table.loc[0, "x range (m)"] == "-1.35 to -0.70" and table.loc[0, "kind"] == "perpendicular"


def test_bad_input_is_a_value_error(lot):
    with pytest.raises(ValueError, match=r"free_slots: slot 15 is not in lot"):
        lot_study.views(lot, [15])
    with pytest.raises(ValueError, match="resolution_px"):
        lot_study.views(lot, [1], resolution_px=1.5)
