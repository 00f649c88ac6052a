"""Environment node: at each tick of /truth/odom, publishes the true geomagnetic field and the
disturbance torques of paper A (1)-(6) in body axes, plus their held sum (a lockstep input of
the dynamics) and total. Thin: the models are sat_dynamics.environment. It reads and writes the
messages as CDR bytes (sat_common.cdr: no Python message objects in the tick chain)."""
import numpy as np

from sat_common import cdr
from sat_common.codecs import valid_truth_odometry
from sat_common.node_support import SimNode, run_node
from sat_common.shared_parameters import SHARED

from .environment import EnvironmentModel
from .parameters import ENVIRONMENT, cross_check
from .plant import build_plant

TORQUE_TOPICS = {"gravity_gradient": "/environment/torque/gravity_gradient",
                 "body_magnetism": "/environment/torque/body_magnetism",
                 "aerodynamic": "/environment/torque/aerodynamic",
                 "solar_pressure": "/environment/torque/solar_pressure",
                 "held": "/environment/torque/held",
                 "total": "/environment/torque/total"}

NO_FORCE = (0.0, 0.0, 0.0)     # the torque messages carry no force

# the disturbance models a scenario can switch off (EnvironmentModel's flag of each): a model that
# is off publishes nothing on its topic; the topic keeps its publisher, so the graph is the same
SWITCHABLE = {"body_magnetism": "body_magnetism", "aerodynamic": "aero", "solar_pressure": "solar"}


def published_torques(model):
    """The torque topics the environment publishes at every tick: all of TORQUE_TOPICS but those
    of the disturbance models that are off (their torque is zero by definition, and a zero
    WrenchStamped per tick would only cost the graph and the bag; the analysis reads a factor
    with no messages as absent, and /satsim/node_parameters says which models ran).

    Parameters
    ----------
    model : sat_dynamics.environment.EnvironmentModel
        The node's environment model.

    Returns
    -------
    list of (str, str)
        (Environment record field, topic), in TORQUE_TOPICS order.
    """
    return [(key, topic) for key, topic in TORQUE_TOPICS.items()
            if key not in SWITCHABLE or getattr(model, SWITCHABLE[key])]


class EnvironmentNode(SimNode):
    """ROS 2 node ``environment``: the true field and the disturbance torques of every tick.

    Thin over sat_dynamics.environment.EnvironmentModel (the in-process driver's model, N = 1):
    on each valid, in-order /truth/odom it publishes /environment/magnetic_field (body),
    /environment/magnetic_field_eci and the torques by source /environment/torque/* [N m]
    (paper A eqs. (2), (4)-(6)); a disturbance model that is off publishes nothing
    (`published_torques`); an invalid or out-of-order message is counted and dropped.
    Parameters: the shared schema and sat_dynamics.parameters.ENVIRONMENT.
    """
    def __init__(self):
        super().__init__("environment", SHARED.merged(ENVIRONMENT), cross_check)
        p = self.params
        self.plant = build_plant(p, [p["seed"]])
        self.model = EnvironmentModel.from_parameters(p, self.plant, [p["seed"]])
        self.last_ns = -1
        self.torque_topics = published_torques(self.model)
        for t in ("/environment/magnetic_field", "/environment/magnetic_field_eci", *TORQUE_TOPICS.values()):
            self.make_publisher(t)
        self.make_subscription("/truth/odom", self.on_odom, raw=True)

    def on_odom(self, data):
        """Evaluate the environment at a /truth/odom message and publish it.

        Parameters
        ----------
        data : bytes
            The tick's truth, CDR (sat_common.codecs.truth_odometry_cdr).
        """
        truth = valid_truth_odometry(data)
        if truth is None:
            self.count_fault("truth_odom:rejected_invalid")
            return
        t_ns, r, q, _w, _vb = truth
        r, q = np.array([r]), np.array([q])
        if t_ns <= self.last_ns:
            self.count_fault("truth_odom:rejected_out_of_order")
            return
        self.last_ns = t_ns
        env = self.model.evaluate(t_ns / 1e9, r, q)
        self.publish("/environment/magnetic_field", cdr.magnetic_field(t_ns, "body", env.field_body[0]))
        self.publish("/environment/magnetic_field_eci", cdr.vector3_stamped(t_ns, "eci", env.field_eci[0]))
        for key, topic in self.torque_topics:
            self.publish(topic, cdr.wrench_stamped(t_ns, "body", NO_FORCE, getattr(env, key)[0]))


def main(args=None):
    """Console entry point of the environment node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(EnvironmentNode, args))
