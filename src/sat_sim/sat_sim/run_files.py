"""The files of one DDS run, built from the resolved scenario before any process starts: the
graph (derived from the topic contract `sat_common.interface.TOPICS`), the nodes' resolved
parameter file (params.yaml), the provenance (provenance.json), the bag path and the node
commands. Starting and supervising the processes is `sat_sim.launcher`'s.

The graph from the contract:
- nodes: every publisher of a topic; the ticking node is the publisher of /clock (dynamics,
  started last, once everything else is up), the recorder starts first, the nodes publishing the
  tick chain (`Topic.lockstep`) always run, any other publisher (the stereo planner) only when
  its scenario section asks for it;
- subscriptions: `Topic.subscribers`, with the controller's narrowed to the inputs its mode
  reads (a replacement controller: the `--controller-inputs` it declares) and the wheel topics
  (`Topic.needs_wheels`) present only when the spacecraft has wheels;
- the dynamics' start-up wait (`lockstep.wait_topics`): every tick-chain topic of the run, one
  publisher and its subscribers (the recorder's included when it records the topic); with the
  wheel-tracking controller and a planner, also the latched stereo program;
- each publisher's first-message wait (`startup.expected_subscribers`): the tick-chain
  subscribers of each topic plus the recorder where it records it;
- the recorder's matching before tick 0 (`lockstep.recorder_matched`, `recorder_matched`): the
  publishers of every recorded stream topic of that wait, which the recorder reports matched;
- the recorder's topics: the scenario's list, or every topic with `Topic.recorded`;
- with a live view (`run_sim.sh --foxglove`), the bridge node (`sat_sim.foxglove_bridge_node`),
  started right after the recorder; it subscribes to the recorded DDS topics (`live_view.live_topics`),
  so both start-up waits count it once more on each of them: it never stands in for one of the
  graph's own subscribers;
- the processes: one per node (`layout` ``processes``), or (``composed``) the tick chain's own
  nodes in one process, ``tick_chain`` (`sat_sim.tick_chain`), which then is the ticking
  process; the recorder, the bridge, the planner and a replacement controller keep their own.
"""
import datetime
import importlib.metadata
import json
import os
import subprocess
import sys
from dataclasses import dataclass

from sat_common.interface import STREAM, TOPIC_BY_NAME, TOPICS, default_recorded_topics
from sat_common.parameters import dump_parameter_file

INTERPRETATIONS = {
    "A-2": "orbital frame: X0 along-track, Y0 orbit normal, Z0 zenith",
    "A-3": "attitude angles: pitch about Y0, then roll about x, then yaw about z",
    "A-4": "gravity-gradient torque from the vector form (2)",
    "A-5": "1 CGSM = 1e-3 A m^2; 1 CGSM/Oe = 10 A m^2/T",
    "A-6": "aero/solar torques in SI (N m)",
    "A-7": "paper dipole: 0.3 Oe equatorial surface field, 79.6 = Oe -> A/m",
    "A-8": "R_E = 6371 km",
    "A-9": "u(0) from the scenario (orbit.argument_of_latitude_deg)",
    "A-10": "inclination from the scenario (default 98 deg)",
    "A-21": "errors as constant biases/scale factors drawn within their bounds where they act: "
            "inertia in the plant (dynamics, environment), aero/solar spreads in the environment, "
            "sensor errors in the sensors, orbit-knowledge errors in the onboard orbit estimate",
}
PACKAGES = ("ros-jazzy-rclpy", "numpy", "scipy", "numba", "rosbags", "mcap", "sat_dynamics",
            "sat_sensors", "sat_controller", "sat_sim", "sat_common")

RECORDER = "recorder"
BRIDGE_NODE = "foxglove_bridge"
PUBLISHERS = tuple(dict.fromkeys(t.publisher for t in TOPICS if t.publisher != "every node"))
TICKING_NODE = TOPIC_BY_NAME["/clock"].publisher
CORE_NODES = tuple(n for n in PUBLISHERS if any(t.lockstep and t.publisher == n for t in TOPICS))
OPTIONAL_NODES = tuple(n for n in PUBLISHERS if n not in CORE_NODES and n != RECORDER)
# how the nodes map to processes (`write_run_files`' layout); the composed chain's process
LAYOUTS = ("processes", "composed")
COMPOSED_PROCESS = "tick_chain"
# executables (the packages' console scripts) that are not "<node>_node"
NODE_EXECUTABLES = {"stereo_planner": "planner_node"}


def node_executable(name):
    """The console script that starts node `name`.

    Parameters
    ----------
    name : str
        Node name.

    Returns
    -------
    str
        "<name>_node", or NODE_EXECUTABLES' name.
    """
    return NODE_EXECUTABLES.get(name, f"{name}_node")


def bin_path(name):
    """Path of a console script beside the running interpreter (the venv's bin).

    Parameters
    ----------
    name : str
        Script name.

    Returns
    -------
    str
        The path.
    """
    return os.path.join(os.path.dirname(sys.executable), name)


def recorded_topics(recorder_params):
    """The set of topics the recorder of these parameters records.

    Parameters
    ----------
    recorder_params : dict
        The recorder's resolved parameters (``topics``; empty: the contract's defaults).

    Returns
    -------
    set of str
        Topic names.
    """
    return set(t for t in recorder_params["topics"] if t) or set(default_recorded_topics())


def lockstep_graph(has_wheels, controller_inputs):
    """{topic: (publisher, [subscribers besides the recorder])} of the tick chain of a run: the
    lockstep topics of the contract, the wheel ones only with wheels, the controller only on
    the topics in `controller_inputs`.

    Parameters
    ----------
    has_wheels : bool
        The spacecraft has wheels.
    controller_inputs : collection of str
        The topics the controller subscribes to.

    Returns
    -------
    dict
        {topic: (publisher, [subscribers])}.
    """
    return {t.name: (t.publisher, [s for s in t.subscribers if s != "controller" or t.name in controller_inputs])
            for t in TOPICS if t.lockstep and (has_wheels or not t.needs_wheels)}


def startup_waits(graph, recorded, wait_for_program=False):
    """(lockstep.wait_topics of the dynamics {topic: [min publishers, min subscribers]},
    startup.expected_subscribers of every node {topic: n}) of a run's graph.

    Parameters
    ----------
    graph : dict
        `lockstep_graph`.
    recorded : set of str
        The recorded topics (the recorder subscribes to them).
    wait_for_program : bool, optional
        The dynamics also waits for the latched /stereo/program's subscribers.

    Returns
    -------
    wait_topics : dict
        {topic: [min publishers, min subscribers]}.
    expected : dict
        {topic: expected subscriptions}.
    """
    def rec(topic):
        return 1 if topic in recorded else 0

    wait = {t: [1, len(subs) + rec(t)] for t, (pub, subs) in graph.items()}
    if wait_for_program:
        # the tracking controller must hold the (latched) program before the first tick
        program = TOPIC_BY_NAME["/stereo/program"]
        wait[program.name] = [1, len(program.subscribers) + rec(program.name)]
    expected = {t: len(graph.get(t, (None, []))[1]) + rec(t) for t in TOPIC_BY_NAME}
    return wait, expected


def recorder_matched(wait_topics, recorded):
    """lockstep.recorder_matched of the dynamics: {topic: publishers} the recorder's readers
    must have matched before tick 0, every recorded stream topic of the start-up wait (a latched
    topic reaches a late reader anyway).

    Parameters
    ----------
    wait_topics : dict
        lockstep.wait_topics {topic: [min publishers, min subscribers]} (`startup_waits`).
    recorded : set of str
        The recorded topics.

    Returns
    -------
    dict
        {topic: min publishers}.
    """
    return {t: npub for t, (npub, _) in wait_topics.items()
            if t in recorded and TOPIC_BY_NAME[t].qos == STREAM}


def git_commit(root):
    """The HEAD commit of a checkout, "-dirty" when tracked files changed, "unknown" outside git.

    Parameters
    ----------
    root : str
        A folder of the checkout.

    Returns
    -------
    str
        The commit.
    """
    try:
        out = subprocess.run(["git", "-C", root, "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=5)
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5).stdout.strip()
        return out.stdout.strip() + ("-dirty" if dirty else "") if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def versions():
    """Installed versions of the packages a run's provenance records (PACKAGES) and Python's.

    Returns
    -------
    dict
        {package: version or None}, "python".
    """
    out = {}
    for p in PACKAGES:
        try:
            out[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            out[p] = None
    out["python"] = sys.version.split()[0]
    return out


def bridge_waits(wait, expected, recorded):
    """The start-up waits of a graph with the live view's bridge: one more subscriber on every
    topic it subscribes to (the DDS topics of the `recorded` set, `live_view.live_topics`).

    Parameters
    ----------
    wait : dict
        Topic -> [publishers, subscribers] the ticking node waits for (`startup_waits`).
    expected : dict
        Topic -> subscribers the publishing nodes expect (`startup_waits`).
    recorded : set of str
        The topics the recorder records.

    Returns
    -------
    wait : dict
        `wait` with one more subscriber on the bridged topics.
    expected : dict
        `expected` with one more subscriber on the bridged topics.
    """
    from .live_view import live_topics
    bridged = set(live_topics(recorded)[0])
    return ({t: [npub, nsub + (t in bridged)] for t, (npub, nsub) in wait.items()},
            {t: n + (t in bridged) for t, n in expected.items()})


def bridge_section(recorder_params, live_view, camera=False):
    """The bridge's parameters: the recorder's that its schema knows (the shared ones and
    viewer.*, so its derived topics are the bag's) and the live view's foxglove.* ones.

    Parameters
    ----------
    recorder_params : dict
        The recorder's resolved parameters.
    live_view : dict
        The live view's foxglove.* parameters.
    camera : bool, optional
        Whether the bridge shows the camera (a stereo planner runs).

    Returns
    -------
    dict
        The bridge's resolved parameters, with use_sim_time.
    """
    from .schemas import BRIDGE
    section = {k: v for k, v in recorder_params.items() if k in BRIDGE}
    section.update(live_view)
    section["foxglove.camera"] = bool(camera)
    return dict(BRIDGE.resolve(section), use_sim_time=True)


@dataclass
class RunFiles:
    """What `write_run_files` built: paths (bag folder, params.yaml, provenance.json, the
    dynamics' tick file), the node sections written, the start order (recorder first, the
    ticking node last), each node's command, the nodes whose exit stats the recorder waits for
    and the recorder's close timeout [s].

    Parameters
    ----------
    run_dir : str
        The run folder.
    bag : str
        The bag folder.
    params_file : str
        params.yaml.
    provenance_file : str
        provenance.json.
    progress_file : str
        The dynamics' tick file.
    sections : dict
        {node: parameters} written.
    start_order : list of str
        Processes in start order (a process is named after its node, or ``tick_chain`` for
        the composed chain).
    commands : dict
        {process: argv}.
    expect_stats : list of str
        Nodes whose exit stats the recorder waits for.
    recorder_close_timeout_s : float
        The recorder's close timeout [s].
    ticking : str, optional
        The process that ticks (holds the dynamics): started last, watched for the end.
    layout : str, optional
        ``processes`` (one per node) or ``composed`` (the chain in one process).
    composed : dict, optional
        {process: [nodes]} of the processes holding several nodes.
    """

    run_dir: str
    bag: str
    params_file: str
    provenance_file: str
    progress_file: str
    sections: dict
    start_order: list
    commands: dict
    expect_stats: list
    recorder_close_timeout_s: float
    ticking: str = TICKING_NODE
    layout: str = "processes"
    composed: dict = None


def write_run_files(resolved, run_dir, scenario, controller_cmd=None, provenance_extra=None,
                    extra_nodes=(), controller_inputs=("/sensors/magnetometer",), live_view=None,
                    layout="processes"):
    """Build the run's graph and write params.yaml and provenance.json in `run_dir` (see the
    module docstring). `resolved`: the scenario's node sections (its recorder section gets the
    bag path, provenance file and the nodes to expect stats from); `controller_cmd`: a
    replacement controller's argv subscribing to `controller_inputs`; `extra_nodes`:
    [(optional node, its parameters)].

    Parameters
    ----------
    resolved : dict
        {node: parameters} of sat_sim.scenario.resolve_scenario (the recorder's is updated).
    run_dir : str
        The run folder.
    scenario : str
        Scenario name (provenance).
    controller_cmd : list of str, optional
        A replacement controller's argv.
    provenance_extra : dict, optional
        Extra provenance entries.
    extra_nodes : sequence of (str, dict), optional
        Optional nodes (stereo_planner) with their parameters.
    controller_inputs : collection of str, optional
        The controller's input topics.
    live_view : dict, optional
        The bridge's foxglove.* parameters (port, host) to add the live view's bridge; None for
        none.
    layout : str, optional
        ``processes``: one process per node; ``composed``: the tick chain's own nodes in one
        process, ``tick_chain`` (`sat_sim.tick_chain`; a replacement controller keeps its own).

    Returns
    -------
    RunFiles
        What was built.
    """
    if layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r} (known: {', '.join(LAYOUTS)})")
    bag = os.path.join(run_dir, "bag")
    params_file = os.path.join(run_dir, "params.yaml")
    prov_file = os.path.join(run_dir, "provenance.json")
    expect = [n for n in CORE_NODES if n != "controller" or not controller_cmd]
    resolved[RECORDER].update(output_dir=bag, provenance_file=prov_file, expect_stats_from=expect)
    sections = {n: dict(v) for n, v in resolved.items()}
    # The graph's own nodes take time from the message stamps and never read their ROS clock:
    # on sim time each would take every /clock message (a DDS delivery and a Python callback per
    # node and tick, on the cores the tick chain runs on). A replacement controller's code may
    # read its clock, so it runs on sim time.
    for n in sections:
        sections[n]["use_sim_time"] = n == "controller" and bool(controller_cmd)
    from sat_dynamics.wheels import WheelSet
    has_wheels = WheelSet.from_parameters(resolved["dynamics"]).n > 0
    if not controller_cmd:   # our controller subscribes to what its mode needs
        from sat_controller.factory import controller_inputs as mode_inputs, controller_inputs_with_wheels
        controller_inputs = controller_inputs_with_wheels(
            resolved["controller"], mode_inputs(resolved["controller"]))
    graph = lockstep_graph(has_wheels, controller_inputs)
    recorded = recorded_topics(resolved[RECORDER])
    wait, expected = startup_waits(
        graph, recorded, wait_for_program=not controller_cmd and resolved["controller"]["mode"] == "wheel_track"
        and any(n == "stereo_planner" for n, _ in extra_nodes))
    if live_view is not None:
        wait, expected = bridge_waits(wait, expected, recorded)
    sections[TICKING_NODE]["lockstep.wait_topics"] = json.dumps(wait, sort_keys=True)
    sections[TICKING_NODE]["lockstep.recorder_matched"] = json.dumps(
        recorder_matched(wait, recorded), sort_keys=True)
    progress_file = os.path.join(run_dir, "logs", "dynamics.tick")
    sections[TICKING_NODE]["progress_file"] = progress_file
    for n in sections:
        if "startup.expected_subscribers" in sections[n]:
            sections[n]["startup.expected_subscribers"] = json.dumps(expected, sort_keys=True)
    for name, params in extra_nodes:
        if name not in OPTIONAL_NODES:
            raise ValueError(f"unknown optional node {name!r} (known: {', '.join(OPTIONAL_NODES)})")
        sections[name] = dict(params, use_sim_time=True)
    if live_view is not None:
        sections[BRIDGE_NODE] = bridge_section(resolved[RECORDER], live_view,
                                               camera=any(n == "stereo_planner" for n, _ in extra_nodes))
    dump_parameter_file(sections, params_file)
    provenance = {
        "scenario": scenario, "seed": resolved["dynamics"]["seed"],
        "parameters": {n: v for n, v in sections.items()},
        "interpretations": INTERPRETATIONS, "versions": versions(),
        "git_commit": git_commit(os.environ.get("SATSIM_ROOT", os.getcwd())),
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(),
        "controller": controller_cmd or "sat_controller/controller_node",
        "layout": layout,
    }
    if live_view is not None:
        provenance["live_view"] = sections[BRIDGE_NODE]["foxglove.port"]
    provenance.update(provenance_extra or {})
    with open(prov_file, "w", encoding="utf-8") as f:
        json.dump(provenance, f, indent=1, sort_keys=True)
    ros_args = ["--ros-args", "--params-file", params_file]
    order = [RECORDER] + ([BRIDGE_NODE] if live_view is not None else []) + [n for n in CORE_NODES if n != TICKING_NODE] + [n for n, _ in extra_nodes] + [TICKING_NODE]
    commands = {n: [bin_path(node_executable(n))] + ros_args for n in order}
    if controller_cmd:
        commands["controller"] = list(controller_cmd) + ros_args
    ticking, composed = TICKING_NODE, {}
    if layout == "composed":
        chain = [n for n in CORE_NODES if n in expect]       # the graph's own chain nodes
        ticking = COMPOSED_PROCESS
        composed = {ticking: chain}
        order = [n for n in order if n not in chain] + [ticking]
        commands = {n: c for n, c in commands.items() if n not in chain}
        commands[ticking] = [bin_path(ticking)] + chain + ros_args
    return RunFiles(run_dir=run_dir, bag=bag, params_file=params_file, provenance_file=prov_file,
                    progress_file=progress_file, sections=sections, start_order=order, commands=commands,
                    expect_stats=expect, recorder_close_timeout_s=resolved[RECORDER]["close_timeout_s"],
                    ticking=ticking, layout=layout, composed=composed)
