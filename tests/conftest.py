"""Shared fixtures; helper functions live in satsim_testing.py."""
import numpy as np
import pytest

from satsim_testing import REFERENCE_CSV


@pytest.fixture(scope="session")
def reference():
    """The Basilisk B-dot reference trajectory (one row every 10 s)."""
    return np.genfromtxt(REFERENCE_CSV, delimiter=",", names=True)
