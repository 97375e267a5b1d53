import os

import pytest
from hypothesis import settings

import parking

# Results are deterministic, the tests' too: hypothesis draws the same examples on every run
# (derived from each test's source), so a red run can be rerun and a green one means the same
# inputs passed. HYPOTHESIS_PROFILE=explore draws fresh ones, to look for new failures.
settings.register_profile("deterministic", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))


@pytest.fixture(scope="session")
def lot():
    return parking.load_lot("paper")
