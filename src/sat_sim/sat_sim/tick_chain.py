"""The tick chain composed into one process (issue 13): `tick_chain NODE ... --ros-args ...`.

The graph's tick-chain nodes (environment, sensors, the controller, dynamics) are separate rclpy
nodes with their own names, parameters (their sections of the one parameter file), topics and
QoS. `run_sim --layout composed` starts them in this one process, like a ROS 2 component
container, instead of one process each (`--layout processes`, the default): one EventsExecutor
serves them all and the dynamics, the last node named, steps it (`node_support.run_nodes`).

Why: over DDS, a tick is four nodes in sequence (dynamics -> environment -> sensors ->
controller -> dynamics), and between processes each hop costs a shared-memory delivery, a
wake-up of the next process and its executor's dispatch, on two cores shared with the
recorder. In one process a chain node's message to another chain node is handed over within the
process (node_support.LocalDelivery, as rclcpp's intra-process communication does in a component
container: no DDS reader, no executor event) and no process waits on another's wake-up; the
recorder (and a replacement controller, or any other subscriber) still receives every message
over DDS in its own process, so the bag is the same (seen from outside, the chain's subscriptions
to its own topics are no DDS readers, and a publisher outside on such a topic is not heard)
(tests/integration/test_composed_layout.py checks both layouts and the in-process driver bit for
bit). What the process layout has and this one has not: a node of the chain cannot be killed or
restarted alone (the fault tests use the process layout), and the chain's nodes share one core.
"""
import importlib
import sys

# node name -> "module:class", in the order they are built (the ticking node last)
CHAIN_NODES = {
    "environment": "sat_dynamics.environment_node:EnvironmentNode",
    "sensors": "sat_sensors.sensors_node:SensorsNode",
    "controller": "sat_controller.controller_node:ControllerNode",
    "dynamics": "sat_dynamics.dynamics_node:DynamicsNode",
}
TICKING = "dynamics"
USAGE = ("usage: tick_chain NODE [NODE ...] --ros-args ...; NODE: "
         + ", ".join(CHAIN_NODES) + f" (with {TICKING}, which ticks)")


def chain_factories(names):
    """The node classes of `names`, built in CHAIN_NODES' order (the ticking node last).

    Parameters
    ----------
    names : sequence of str
        Node names of CHAIN_NODES; must include TICKING, each at most once.

    Returns
    -------
    list of type
        The SimNode classes.

    Raises
    ------
    ValueError
        On an unknown or repeated name, or without the ticking node (one line).
    """
    unknown = [n for n in names if n not in CHAIN_NODES]
    if unknown:
        raise ValueError(f"unknown node {unknown[0]!r} (known: {', '.join(CHAIN_NODES)})")
    if len(set(names)) != len(names):
        raise ValueError("a node is named twice")
    if TICKING not in names:
        raise ValueError(f"the chain needs {TICKING!r}, which ticks")
    out = []
    for n in CHAIN_NODES:
        if n in names:
            module, cls = CHAIN_NODES[n].split(":")
            out.append(getattr(importlib.import_module(module), cls))
    return out


def main(argv=None):
    """Console entry point `tick_chain`: the named nodes in one process (`run_nodes`).

    Parameters
    ----------
    argv : list of str, optional
        Node names, then the ROS arguments (default: sys.argv[1:]).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    cut = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
    names, ros_args = argv[:cut], argv[cut:]
    try:
        factories = chain_factories(names)
    except ValueError as e:
        print(f"tick_chain: error: {e}\n{USAGE}", file=sys.stderr, flush=True)
        raise SystemExit(2) from None
    from sat_common.node_support import run_nodes
    raise SystemExit(run_nodes(factories, [sys.argv[0]] + ros_args,
                               names=[n for n in CHAIN_NODES if n in names]))
