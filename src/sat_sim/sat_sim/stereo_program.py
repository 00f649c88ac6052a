"""The stereo program for the in-process driver: what the stereo_planner node publishes on
/stereo/program and /stereo/timeline, handed to a tracking controller directly (the same
messages, so the in-process run and the DDS graph stay bit-identical)."""
import json


def attach_stereo_program(controller, planner_params):
    """Plan with the stereo_planner node's parameters (a `planner_section` dict) and give the
    program and the image windows to `controller` (one with `set_program_msg`, i.e.
    `wheel_track`).

    Parameters
    ----------
    controller : sat_controller.protocol.Controller
        The law (one with `follows_program`, i.e. wheel_track).
    planner_params : dict
        The stereo_planner node's parameters (sat_sim.scenario.planner_section).

    Returns
    -------
    stereo_planner.planner.StereoPlan or stereo_planner.real_planner.RealStereoPlan
        The plan (a real target's with ``target_mode: real``).
    """
    from stereo_planner.messages import published_program_msg, timeline_to_json
    from stereo_planner.parameters import PARAMETERS, plan_from_parameters
    plan, step, t0 = plan_from_parameters(planner_params)
    tl = json.loads(timeline_to_json(plan, t0))
    if tl["t_n1"] is not None:
        controller.set_imaging([(tl["t_n1"], tl["t_k1"]), (tl["t_n2"], tl["t_k2"])])
    controller.set_program_msg(published_program_msg(plan, step, t0,
                                                     planner_params.get("program_ramp_s", PARAMETERS["program_ramp_s"])))
    return plan
