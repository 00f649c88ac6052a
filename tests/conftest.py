"""Shared test helpers: paths, the Basilisk reference data, scenario resolution."""
import os

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = os.path.join(ROOT, "ros_ws", "scenarios")
REFERENCE_CSV = os.path.join(ROOT, "tests", "data", "basilisk_bdot_trajectory_dt0.1.csv")


@pytest.fixture(scope="session")
def reference():
    """The Basilisk B-dot reference trajectory (one row every 10 s)."""
    return np.genfromtxt(REFERENCE_CSV, delimiter=",", names=True)


def scenario_params(name, overrides=(), node=None):
    """Resolved parameters of a scenario: merged over all nodes (node=None) or for one node."""
    from sat_sim.scenario import resolve_scenario
    res = resolve_scenario(os.path.join(SCENARIOS, f"{name}.yaml"), list(overrides))
    if node:
        return res[node]
    merged = {}
    for n in ("recorder", "controller", "sensors", "environment", "dynamics"):
        merged.update(res[n])
    return merged
