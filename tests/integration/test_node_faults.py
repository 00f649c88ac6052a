"""Issue 6 item 3: a node killed mid-run; the dynamics goes on per its policy after the lockstep
timeout, diagnoses the gap (recorded), and the restarted node rejoins the lockstep."""
import numpy as np
import pytest

from integration.conftest import run_dds, zombie_shared_memory
from sat_sim import bag as B
from sat_sim.launcher import summarize

RUN = [("run.duration_s", 3000.0), ("lockstep.timeout_s", 1.0), ("lockstep.degraded_wait_s", 0.02)]
KILL, RESTART = 500, 800
N = 3000


@pytest.mark.parametrize("victim", ["controller", "sensors"])
def test_killed_node_leaves_a_gap_and_rejoins(dds_env, victim):
    _, result = run_dds(dds_env / "run", "reference_bdot", RUN,
                        faults=[(KILL, "kill", victim), (RESTART, "restart", victim)])
    assert result["exit_codes"]["dynamics"] == 0
    s = summarize(result, "reference_bdot")
    assert [f["action"] for f in s["injected_faults"]] == ["kill", "restart"]
    gaps = [g for g in s["input_gaps"] if g["topic"] == "/actuators/dipole_cmd"]
    assert len(gaps) == 1 and gaps[0]["to_tick"] is not None, s["input_gaps"]
    k0, k1 = gaps[0]["from_tick"], gaps[0]["to_tick"]
    assert KILL <= k0 < RESTART < k1 < N
    assert s["lockstep_timeouts"] >= 1
    # the bag marks the gap: no command in (k0, k1), diagnostics at both ends, and the run went on
    t_cmd, _ = B.vector_arrays(result["bag"], "/actuators/dipole_cmd")
    ticks = set(np.rint(t_cmd).astype(int))
    assert not ticks & set(range(k0 + 1, RESTART))     # nothing while the node was down
    assert set(range(k1, N + 1)) <= ticks                  # lockstep resumed to the end
    diags = [m.status[0].message for _, m in B.read_messages(result["bag"], ["/diagnostics"])["/diagnostics"]]
    assert any("input lost" in d for d in diags) and any("lockstep resumed" in d for d in diags)
    assert len(B.truth_arrays(result["bag"])["t_s"]) == N + 1
    assert zombie_shared_memory() == {"ports": 0, "segments": 0}   # the launcher cleaned up
