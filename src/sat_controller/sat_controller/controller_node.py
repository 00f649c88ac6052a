"""Controller node: B-dot detumbling from the magnetometer, publishing the dipole command of
each tick on /actuators/dipole_cmd (stamped with the tick it answers, frame body, A m^2).
Thin: the law is sat_controller.bdot. Only sensor topics as inputs."""
import numpy as np

from sat_common.node_support import SimNode, finite, msg_class, run_node, set_stamp, stamp_ns

from sat_dynamics.parameters import SHARED

from .bdot import BdotController
from .parameters import CONTROLLER


Vector3Stamped = msg_class("geometry_msgs/msg/Vector3Stamped")


class ControllerNode(SimNode):
    def __init__(self):
        super().__init__("controller", SHARED.merged(CONTROLLER))
        self.law = BdotController.from_parameters(self.params, 1)
        self.last_ns = -1
        self.make_publisher("/actuators/dipole_cmd")
        self.make_subscription("/sensors/magnetometer", self.on_magnetometer)

    def on_magnetometer(self, msg):
        f = msg.magnetic_field
        t_ns = stamp_ns(msg)
        if msg.header.frame_id != "body" or not finite(f.x, f.y, f.z):
            self.count_fault("magnetometer:rejected_invalid")
            return
        if t_ns <= self.last_ns:
            self.count_fault("magnetometer:rejected_out_of_order")
            return
        self.last_ns = t_ns
        m = self.law.step(np.array([[f.x, f.y, f.z]]))[0]
        cmd = Vector3Stamped()
        set_stamp(cmd.header, t_ns, "body")
        cmd.vector.x, cmd.vector.y, cmd.vector.z = float(m[0]), float(m[1]), float(m[2])
        self.publish("/actuators/dipole_cmd", cmd)


def main(args=None):
    raise SystemExit(run_node(ControllerNode, args))
