import pytest

import parking


@pytest.fixture(scope="session")
def lot():
    return parking.load_lot("paper")
