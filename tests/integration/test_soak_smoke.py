"""CI smoke version of the soak benchmark (scripts/bench/soak.py runs 10 orbits)."""
import os

from satsim_testing import SCENARIOS
from sat_sim.soak import rss_growth, soak


def test_soak_smoke(dds_env):
    s = soak(os.path.join(SCENARIOS, "default.yaml"), str(dds_env / "run"), 0.5, sample_every_ticks=100)
    assert s["messages_lost"] == {} and s["lockstep_timeouts"] == 0
    assert set(s["rss_samples"]) >= {"dynamics", "environment", "sensors", "controller", "recorder"}
    for node, smp in s["rss_samples"].items():
        assert len(smp) >= 5 and all(20 < r < 2000 for _, r in smp), node
        assert rss_growth(smp, 0.1, 0.4) is not None
