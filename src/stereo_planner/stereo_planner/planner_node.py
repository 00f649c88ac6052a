"""ROS 2 node ``stereo_planner``: publishes the stereo-imaging programme of paper B.

Thin, on the nodes' common base (`sat_common.node_support.SimNode`: schema-declared
parameters, the contract's QoS, counted publications, exit statistics on /satsim/node_stats,
`run_node`'s main): holds the parameters (`stereo_planner.parameters.STEREO_PLANNER`), calls the
core (`parameters.build_inputs`, `parameters.plan_with_inputs`: paper B's `planner.plan_stereo_pair`
or, with ``target_mode: real``, a WGS-84 strip on the simulation's own orbit,
`real_target.plan_real_target`) and publishes the plan's messages
(`stereo_planner.messages`) on the latched /stereo/program and /stereo/timeline.

A parameter change is validated (rejected with the reason if invalid), then the node replans and
republishes. Bad parameters at start (in target_mode real also no pass in the window or a strip
longer than any pair): one line `planner_node: error: ...`, exit 2. An infeasible plan is logged
(paper mode publishes its programme when it has a timeline; real mode publishes an empty one).
"""
from rcl_interfaces.msg import SetParametersResult

from sat_common.node_support import SimNode, run_node
from sat_common.parameters import ParameterError

from .errors import StereoInputError
from .messages import published_program_msg, timeline_to_msg
from .parameters import STEREO_PLANNER, build_inputs, plan_with_inputs

NODE_NAME = "stereo_planner"
PROGRAM_TOPIC = "/stereo/program"
TIMELINE_TOPIC = "/stereo/timeline"


class PlannerNode(SimNode):
    """ROS 2 node ``stereo_planner`` (see the module docstring): plans at start and after every
    valid parameter change, and publishes the plan on the latched /stereo/program and
    /stereo/timeline.

    Parameters
    ----------
    **node_kwargs
        Keyword arguments of rclpy.node.Node (parameter_overrides, ...).
    """
    def __init__(self, **node_kwargs):
        super().__init__(NODE_NAME, STEREO_PLANNER, **node_kwargs)
        self.make_publisher(PROGRAM_TOPIC)
        self.make_publisher(TIMELINE_TOPIC)
        try:
            self._plan = plan_with_inputs(self.params, build_inputs(self.params))
        except StereoInputError as exc:
            raise ParameterError(str(exc)) from None
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._changed)
        self.replan(self._plan)

    def _params(self, changes=()):
        """The schema-checked parameters with `changes` (rclpy Parameters) applied."""
        p = {n: self.get_parameter(n).value for n in STEREO_PLANNER.names()}
        p.update({prm.name: prm.value for prm in changes if prm.name in STEREO_PLANNER})
        return STEREO_PLANNER.resolve(p)

    def _validate(self, params):
        try:
            p = self._params(params)
            self._plan = plan_with_inputs(p, build_inputs(p))
        except (ParameterError, StereoInputError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _changed(self, params):  # noqa: ARG002
        self.params = self._params()
        self.replan(self._plan)

    def replan(self, planned=None):
        """Publish the programme and the timeline of a plan (default: plan the current
        parameters, `parameters.plan_with_inputs`); logs the timeline, or the reason when
        infeasible.

        Parameters
        ----------
        planned : tuple, optional
            (plan, programme step [s], t0 [s]) already planned for the current parameters.
        """
        plan, step, t0 = planned or plan_with_inputs(self.params, build_inputs(self.params))
        real = self.params["target_mode"] == "real"
        self.publish(PROGRAM_TOPIC, published_program_msg(plan, step, t0, self.params["program_ramp_s"]))
        self.publish(TIMELINE_TOPIC, timeline_to_msg(plan, t0))
        tl = plan.timeline
        if plan.feasibility.feasible:
            what = (f"real target {plan.strip.name} on {plan.ephemeris.source.kind} orbit"
                    if real else plan.options.method)
            self.get_logger().info(
                f"stereo plan ({what}): t_n1={t0 + tl.t_n1_s:.2f} s, "
                f"t_k2={t0 + tl.t_k2_s:.2f} s, slew {tl.slew_duration_s:.2f} s")
        else:
            self.get_logger().warning(f"stereo plan infeasible: {plan.feasibility.reason}")


def main(args=None):
    """Console entry point of the stereo_planner node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(PlannerNode, args))


if __name__ == "__main__":
    main()
