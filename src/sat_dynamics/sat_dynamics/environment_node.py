"""Environment node: at each tick of /truth/odom, publishes the true geomagnetic field and the
disturbance torques of paper A (1)-(6) in body axes, plus their held sum (a lockstep input of
the dynamics) and total. Thin: the models are sat_dynamics.environment."""
import numpy as np

from sat_common.node_support import SimNode, finite, msg_class, run_node, set_stamp, stamp_ns

from .environment import EnvironmentModel
from .parameters import ENVIRONMENT, SHARED, cross_check
from .plant import build_plant

MagneticField = msg_class("sensor_msgs/msg/MagneticField")
Vector3Stamped = msg_class("geometry_msgs/msg/Vector3Stamped")
WrenchStamped = msg_class("geometry_msgs/msg/WrenchStamped")

TORQUE_TOPICS = {"gravity_gradient": "/environment/torque/gravity_gradient",
                 "body_magnetism": "/environment/torque/body_magnetism",
                 "aerodynamic": "/environment/torque/aerodynamic",
                 "solar_pressure": "/environment/torque/solar_pressure",
                 "held": "/environment/torque/held",
                 "total": "/environment/torque/total"}


def odometry_arrays(msg):
    """(t_ns, r_eci, q_body_to_eci, omega_body, v_body) of a /truth/odom message, as (1, n)."""
    pp, o, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    return (stamp_ns(msg), np.array([[pp.x, pp.y, pp.z]]), np.array([[o.x, o.y, o.z, o.w]]),
            np.array([[tw.angular.x, tw.angular.y, tw.angular.z]]),
            np.array([[tw.linear.x, tw.linear.y, tw.linear.z]]))


MIN_RADIUS_M = 6.0e6      # below the Earth's surface: not a physical orbit


def odometry_is_valid(msg):
    """Frame eci, finite values, a unit quaternion and a radius above the Earth's surface."""
    pp, o, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    if msg.header.frame_id != "eci" or not finite(pp.x, pp.y, pp.z, o.x, o.y, o.z, o.w, tw.angular.x,
                                                  tw.angular.y, tw.angular.z, tw.linear.x, tw.linear.y,
                                                  tw.linear.z):
        return False
    if max(abs(pp.x), abs(pp.y), abs(pp.z), abs(tw.linear.x), abs(tw.linear.y), abs(tw.linear.z)) > 1e12:
        return False
    qn = o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w
    return abs(qn - 1.0) < 1e-6 and pp.x * pp.x + pp.y * pp.y + pp.z * pp.z > MIN_RADIUS_M ** 2


class EnvironmentNode(SimNode):
    def __init__(self):
        super().__init__("environment", SHARED.merged(ENVIRONMENT), cross_check)
        p = self.params
        self.plant = build_plant(p, [p["seed"]])
        self.model = EnvironmentModel.from_parameters(p, self.plant, [p["seed"]])
        self.last_ns = -1
        for t in ("/environment/magnetic_field", "/environment/magnetic_field_eci", *TORQUE_TOPICS.values()):
            self.make_publisher(t)
        self.make_subscription("/truth/odom", self.on_odom)

    def on_odom(self, msg):
        if not odometry_is_valid(msg):
            self.count_fault("truth_odom:rejected_invalid")
            return
        t_ns, r, q, _w, _vb = odometry_arrays(msg)
        if t_ns <= self.last_ns:
            self.count_fault("truth_odom:rejected_out_of_order")
            return
        self.last_ns = t_ns
        out = self.model.evaluate(t_ns / 1e9, r, q)
        field = MagneticField()
        set_stamp(field.header, t_ns, "body")
        f = field.magnetic_field
        f.x, f.y, f.z = (float(x) for x in out["field_body"][0])
        self.publish("/environment/magnetic_field", field)
        fe = Vector3Stamped()
        set_stamp(fe.header, t_ns, "eci")
        fe.vector.x, fe.vector.y, fe.vector.z = (float(x) for x in out["field_eci"][0])
        self.publish("/environment/magnetic_field_eci", fe)
        for key, topic in TORQUE_TOPICS.items():
            w = WrenchStamped()
            set_stamp(w.header, t_ns, "body")
            w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = (float(x) for x in out[key][0])
            self.publish(topic, w)


def main(args=None):
    raise SystemExit(run_node(EnvironmentNode, args))
