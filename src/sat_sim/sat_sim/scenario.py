"""Scenarios: ros__parameters YAML files under ros_ws/scenarios, resolved per node with the
launcher's overrides and validated against the node schemas before anything starts."""
import math
import os

from sat_common.parameters import ParameterError, load_parameter_file, parse_set_option

from sat_dynamics.geometry import PARAMETER_KEYS as FACET_KEYS
from sat_dynamics.timescales import Epoch

from .schemas import NODE_SCHEMAS, cross_check

SIM_NODES = ("dynamics", "environment", "sensors", "controller")


def scenario_path(name_or_path, scenario_dir):
    """The file of a scenario given by name (``<scenario_dir>/<name>.yaml``) or by path.

    Parameters
    ----------
    name_or_path : str
        A scenario name or a YAML path.
    scenario_dir : str
        The directory of the named scenarios.

    Returns
    -------
    str
        The path (ParameterError naming the known scenarios when there is none).
    """
    if os.path.sep in name_or_path or name_or_path.endswith((".yaml", ".yml")):
        path = name_or_path
    else:
        path = os.path.join(scenario_dir, f"{name_or_path}.yaml")
    if not os.path.isfile(path):
        known = sorted(f[:-5] for f in os.listdir(scenario_dir) if f.endswith(".yaml")) \
            if os.path.isdir(scenario_dir) else []
        raise ParameterError(f"unknown scenario '{name_or_path}' (known: {', '.join(known)})")
    return path


ANGLE = "earth.rotation_angle_at_epoch_deg"


def rotation_angle_from_epoch(p):
    """The Earth rotation angle at the epoch of a scenario that does not type it [deg]: the GMST
    of `epoch_utc` (erfa.gmst06, UT1 = UTC + earth.dut1_s) with Earth rotation, 0 without (the
    Earth-fixed frame aligned with the inertial frame). An unparsable epoch keeps the default
    (the cross-check then names the epoch).

    Parameters
    ----------
    p : dict
        Resolved parameters (earth.rotation, epoch_utc, earth.dut1_s).

    Returns
    -------
    float
        The angle [deg].
    """
    if not p["earth.rotation"]:
        return 0.0
    try:
        ep = Epoch.from_iso(p["epoch_utc"])
    except ValueError:
        return p[ANGLE]
    return math.degrees(float(ep.gmst_rad(0.0, p["earth.dut1_s"])))


def resolve_scenario(path, overrides=(), nodes=SIM_NODES + ("recorder",)):
    """{node: resolved params} for `nodes`, from the scenario file and (name, value) overrides.

    Names in the '/**' section and un-prefixed overrides apply to every node whose schema has
    them (and must exist in at least one); 'node:name' targets one node.

    Parameters
    ----------
    path : str
        Scenario YAML (ros__parameters per node).
    overrides : sequence of (str, object), optional
        (name or 'node:name', value) pairs (--set).
    nodes : tuple of str, optional
        The nodes to resolve.

    Returns
    -------
    dict
        {node: {name: value}} validated and cross-checked (ParameterError: one line).
    """
    sections = load_parameter_file(path)
    per_node = {n: {} for n in nodes}
    known_nodes = set(NODE_SCHEMAS)

    def apply(target, name, value, origin):
        if target is None:
            hit = [n for n in nodes if name in NODE_SCHEMAS[n]]
            if not hit:
                raise ParameterError(f"unknown parameter '{name}' ({origin})")
            for n in hit:
                per_node[n][name] = value
        else:
            if target not in known_nodes:
                raise ParameterError(f"unknown node '{target}' ({origin})")
            if name not in NODE_SCHEMAS[target]:
                raise ParameterError(f"unknown parameter '{name}' for node '{target}' ({origin})")
            if target in per_node:
                per_node[target][name] = value

    for section, params in sections.items():
        target = None if section == "/**" else section.lstrip("/")
        if target == "stereo_planner":
            continue   # checked by planner_section
        for name, value in params.items():
            apply(target, name, value, f"scenario {os.path.basename(path)}")
    for name, value in overrides:
        target, _, pname = name.rpartition(":")
        if target == "stereo_planner":
            continue   # checked by planner_section
        apply(target or None, pname, value, "--set")
    resolved = {n: NODE_SCHEMAS[n].resolve(per_node[n]) for n in nodes}
    for n in nodes:
        if ANGLE in resolved[n] and ANGLE not in per_node[n]:
            resolved[n][ANGLE] = rotation_angle_from_epoch(resolved[n])
    for n in nodes:
        if "time.control_period_s" in resolved[n]:
            cross_check(resolved[n])
    if "controller" in resolved:
        from sat_controller.wheel_control import check_wheel_track
        msg = check_wheel_track(resolved["controller"])
        if msg:
            raise ParameterError(msg)
        from sat_controller.onboard import check_onboard_parameters
        msg = check_onboard_parameters(resolved["controller"])
        if msg:
            raise ParameterError(msg)
    if "sensors" in resolved:
        from sat_sensors.models import check_orbit_knowledge_parameters
        msg = check_orbit_knowledge_parameters(resolved["sensors"])
        if msg:
            raise ParameterError(msg)
    shared = [k for k in NODE_SCHEMAS["dynamics"].names() if k in NODE_SCHEMAS["environment"]]
    for n in nodes:  # shared parameters must agree between nodes
        for k in shared:
            if k in resolved[n] and resolved[n][k] != resolved["dynamics"][k]:
                raise ParameterError(f"parameter '{k}' differs between nodes dynamics and {n}")
    if "controller" in resolved and "environment" in resolved:
        for k in FACET_KEYS:   # the on-board aerodynamic model flies the truth's plates
            if resolved["controller"][k] != resolved["environment"][k]:
                raise ParameterError(f"parameter '{k}' differs between nodes environment and "
                                     "controller (set the spacecraft's plates in '/**')")
    return resolved


def merged_node_parameters(resolved):
    """One flat parameter dict of a resolved scenario (the in-process and batch drivers' view):
    the sections of the simulation nodes merged, dynamics last (its values win, as in the graph
    every node reads the shared `/**` group).

    Parameters
    ----------
    resolved : dict
        {node: params} of `resolve_scenario`.

    Returns
    -------
    dict
        {name: value}.
    """
    merged = {}
    for n in ("recorder", "controller", "sensors", "environment", "dynamics"):
        merged.update(resolved[n])
    return merged


def planner_section(path, overrides=()):
    """Parameters of the optional stereo_planner node of a scenario (None if the scenario has no
    'stereo_planner' section), checked against the planner node's schema
    (stereo_planner.parameters.STEREO_PLANNER: names, types, option choices); the shared
    orbit, epoch, run, inertia and wheel-limit parameters it reads (`PLANNER_SHARED_PARAMETERS`) come from '/**' and the
    un-prefixed overrides, as for every node.

    Parameters
    ----------
    path : str
        Scenario YAML.
    overrides : sequence of (str, object), optional
        Overrides; the 'stereo_planner:name' ones and the un-prefixed shared ones apply.

    Returns
    -------
    dict or None
        The resolved planner parameters.
    """
    from stereo_planner.parameters import PLANNER_SHARED_PARAMETERS, STEREO_PLANNER
    sections = load_parameter_file(path)
    if "stereo_planner" not in sections:
        return None
    # the shared orbit/epoch/run parameters the planner reads ('/**' and un-prefixed --set),
    # so the planner's orbit is the truth's (target_mode real)
    items = [(n, v) for n, v in sections.get("/**", {}).items() if n in PLANNER_SHARED_PARAMETERS]
    items += list(sections["stereo_planner"].items())
    for n, v in overrides:
        target, _, name = n.rpartition(":")
        if target == "stereo_planner" or (not target and name in PLANNER_SHARED_PARAMETERS):
            items.append((name, v))
    return STEREO_PLANNER.resolve(dict(items))


def parse_overrides(set_options):
    """The (name, value) pairs of --set options.

    Parameters
    ----------
    set_options : sequence of str
        'name=value' texts (value in YAML syntax).

    Returns
    -------
    list of (str, object)
        Overrides for `resolve_scenario`.
    """
    return [parse_set_option(s) for s in set_options]
