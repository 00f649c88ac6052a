"""The stereo planner node on the nodes' common base (SimNode): its parameters come from its
schema, its two latched topics are the contract's and counted in its exit statistics, a bad
parameter at start is a one-line ParameterError, a parameter change is validated (a bad one is
rejected with the reason and changes nothing) and a good one replans and republishes."""
import json
import os

import pytest
from rclpy.parameter import Parameter

from sat_common.interface import TOPIC_BY_NAME
from sat_common.node_support import SimNode
from sat_common.parameters import ParameterError


def test_planner_node_on_the_common_base(ros_context):
    from stereo_planner.planner_node import PlannerNode
    node = PlannerNode(parameter_overrides=[Parameter("strip_length_km", value=500)])
    try:
        assert isinstance(node, SimNode)
        assert node.params["strip_length_km"] == 500.0 and node.params["method"] == "exact"
        # published once each at start, counted like every node's publications
        assert node.published == {"/stereo/program": 1, "/stereo/timeline": 1}
        stats = node.stats()
        assert stats["node"] == "stereo_planner" and stats["published"]["/stereo/program"] == 1
        for topic in ("/stereo/program", "/stereo/timeline"):
            assert TOPIC_BY_NAME[topic].publisher == "stereo_planner"
            assert node._pubs[topic].qos_profile.depth == 1   # the contract's LATCHED QoS
        # a bad change (not one of the choices; a negative length) is rejected and changes nothing
        r = node.set_parameters([Parameter("method", value="magic")])[0]
        assert not r.successful and "method" in r.reason
        r = node.set_parameters([Parameter("strip_length_km", value=-1.0)])[0]
        assert not r.successful and "length" in r.reason
        assert node.published["/stereo/program"] == 1 and node.params["strip_length_km"] == 500.0
        # a good one replans and republishes
        r = node.set_parameters([Parameter("strip_length_km", value=400.0)])[0]
        assert r.successful
        assert node.published == {"/stereo/program": 2, "/stereo/timeline": 2}
        assert node.params["strip_length_km"] == 400.0
    finally:
        node.destroy_node()


@pytest.mark.parametrize("param,word", [
    (Parameter("method", value="magic"), "method"),                  # schema: choices
    (Parameter("altitude_km", value="high"), "altitude_km"),         # schema: type
    (Parameter("program_step_s", value=0.0), "program_step_s"),      # core: range
])
def test_bad_start_parameter_is_a_one_line_parameter_error(ros_context, param, word):
    from stereo_planner.planner_node import PlannerNode
    with pytest.raises(ParameterError, match=word) as e:
        PlannerNode(parameter_overrides=[param])
    assert "\n" not in str(e.value)


def test_planner_section_uses_the_schema(tmp_path):
    from sat_sim.scenario import planner_section
    from satsim_testing import SCENARIOS
    from stereo_planner.parameters import PARAMETERS
    path = os.path.join(SCENARIOS, "stereo.yaml")
    p = planner_section(path, [("stereo_planner:strip_length_km", 500)])
    assert set(p) == set(PARAMETERS) and p["strip_length_km"] == 500.0
    for bad, word in (("method", "'magic' is not one of exact, printed"), ("bogus", "unknown parameter 'bogus'")):
        with pytest.raises(ParameterError, match=word):
            planner_section(path, [(f"stereo_planner:{bad}", "magic")])
    assert json.dumps(p)   # plain values, as the parameter file and the provenance hold them


def test_real_target_node_plans_the_scenario_orbit_or_exits_with_one_line(ros_context):
    """target_mode real (issue 17): the node plans the stereo_real strip on the shared orbit and
    publishes the programme (from rest: run-up) and the real timeline; a window without a pass is
    a one-line ParameterError at start (the node's exit 2)."""
    from sat_sim.scenario import planner_section
    from satsim_testing import SCENARIOS
    from stereo_planner.planner_node import PlannerNode
    p = planner_section(os.path.join(SCENARIOS, "stereo_real.yaml"))
    over = [Parameter(k, value=v) for k, v in p.items()]
    node = PlannerNode(parameter_overrides=over)
    try:
        assert node.published == {"/stereo/program": 1, "/stereo/timeline": 1}
        assert node._plan[0].feasibility.feasible and node._plan[2] == 0.0
        assert node._plan[0].strip.name == "Pico"
    finally:
        node.destroy_node()
    bad = over + [Parameter("window_start_s", value=1000.0), Parameter("window_end_s", value=2000.0)]
    with pytest.raises(ParameterError, match="no pass of the target") as e:
        PlannerNode(parameter_overrides=bad)
    assert "\n" not in str(e.value)
