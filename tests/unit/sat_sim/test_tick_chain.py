"""sat_sim.tick_chain: the composed chain's command line. Its names are the chain's nodes
(the ticking one required, none twice, built in the chain's order with the ticking node last);
anything else is one line on stderr and exit status 2, before ROS starts."""
import os
import subprocess
import sys

import pytest

from sat_sim import tick_chain as tc

TICK_CHAIN = os.path.join(os.path.dirname(sys.executable), "tick_chain")   # the console script


def test_factories_in_chain_order_ticking_last():
    classes = tc.chain_factories(["dynamics", "controller", "environment"])
    assert [c.__name__ for c in classes] == ["EnvironmentNode", "ControllerNode", "DynamicsNode"]
    assert list(tc.CHAIN_NODES)[-1] == tc.TICKING == "dynamics"


@pytest.mark.parametrize("names,text", [
    (["environment"], "the chain needs 'dynamics'"),
    (["dynamics", "recorder"], "unknown node 'recorder'"),
    (["dynamics", "dynamics"], "a node is named twice"),
])
def test_bad_names(names, text):
    with pytest.raises(ValueError, match=text):
        tc.chain_factories(names)


def test_bad_command_line_is_one_line_and_status_2():
    p = subprocess.run([TICK_CHAIN, "dynamics", "planner", "--ros-args"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.splitlines()[0] == ("tick_chain: error: unknown node 'planner' (known: environment, "
                                        "sensors, controller, dynamics)"), p.stderr
    assert "Traceback" not in p.stderr


def test_a_bad_parameter_names_the_node_in_one_line(tmp_path):
    """The process is not named after its nodes: a node's bad parameter names the node."""
    import yaml
    from sat_sim.domain import reserve_domain_id
    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump({"sensors": {"ros__parameters": {"magnetometer.noise_std_T": -1.0}}}))
    reservation = reserve_domain_id()
    try:
        env = dict(os.environ, ROS_DOMAIN_ID=str(reservation.domain_id), ROS_LOG_DIR=str(tmp_path / "log"),
                   ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        p = subprocess.run([TICK_CHAIN, "dynamics", "sensors", "--ros-args", "--params-file",
                            str(params)],
                           capture_output=True, text=True, timeout=120, env=env)
    finally:
        reservation.release()
    assert p.returncode == 2, p.stderr
    lines = [x for x in p.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith(
        "tick_chain: error: node sensors: parameter 'magnetometer.noise_std_T'"), p.stderr
