"""Sensors node: magnetometer, gyro, attitude determination and orbit knowledge with the Table 2
errors of paper A, and the wheel tachometers when wheels exist (/truth/wheels -> /sensors/wheels).
Publishes tick k once it holds /truth/odom, the true field (and the true wheel speeds) of tick k.
Thin: the error models are sat_sensors.models."""
import numpy as np

from sat_common.codecs import (eci_odometry_msg, gyro_msg, joint_state_msg, magnetic_field_array,
                               magnetic_field_msg, odometry_arrays, odometry_is_valid,
                               quaternion_stamped_msg)
from sat_common.node_support import SimNode, finite, run_node, stamp_ns
from sat_common.shared_parameters import SHARED
from sat_common.simtime import ns_to_seconds
from sat_dynamics.attitude import quat_rotate
from sat_dynamics.parameters import cross_check

from .models import SensorSuite
from .parameters import SENSORS


def _cross_check(p):
    """The plant's cross checks and the sgp4 orbit knowledge's (one line, exit 2)."""
    from sat_common.parameters import ParameterError
    from .models import check_orbit_knowledge_parameters
    cross_check(p)
    msg = check_orbit_knowledge_parameters(p)
    if msg:
        raise ParameterError(msg)


class SensorsNode(SimNode):
    """ROS 2 node ``sensors``: the sensor samples of every tick.

    Thin over sat_sensors.models.SensorSuite (the in-process driver's models, N = 1): once it
    holds a tick's /truth/odom, /environment/magnetic_field and (with wheels) /truth/wheels it
    publishes /sensors/magnetometer, /sensors/gyro, /sensors/attitude, /sensors/orbit (and
    /sensors/orbit_error with the sgp4 orbit knowledge, /sensors/wheels with wheels).

    Parameters
    ----------
    **node_kwargs
        Keyword arguments of rclpy.node.Node (parameter_overrides, ...).
    """
    def __init__(self, **node_kwargs):
        super().__init__("sensors", SHARED.merged(SENSORS), _cross_check, **node_kwargs)
        self.suite = SensorSuite.from_parameters(self.params, [self.params["seed"]])
        self.covariances = self.suite.noise_covariances     # the noise model's, in every message
        from sat_dynamics.wheels import WheelSet
        self.wheels = WheelSet.from_parameters(self.params)
        self.odom = {}
        self.field = {}
        self.wheel_speed = {}
        self.last_ns = -1
        for t in ("/sensors/magnetometer", "/sensors/gyro", "/sensors/attitude", "/sensors/orbit"):
            self.make_publisher(t)
        self.publish_error = self.suite.onboard_orbit is not None
        if self.publish_error:
            self.make_publisher("/sensors/orbit_error")
        if self.wheels.n:
            self.make_publisher("/sensors/wheels")
            self.make_subscription("/truth/wheels", self.on_wheels)
        self.make_subscription("/truth/odom", self.on_odom)
        self.make_subscription("/environment/magnetic_field", self.on_field)

    def on_wheels(self, msg):
        """Hold a tick's true wheel speeds (/truth/wheels); invalid ones are counted and dropped.

        Parameters
        ----------
        msg : sensor_msgs/JointState
            velocity [rad/s] per wheel, relative to the body.
        """
        v = list(msg.velocity)
        if len(v) != self.wheels.n or not finite(*v):
            self.count_fault("truth_wheels:rejected_invalid")
            return
        self.wheel_speed[stamp_ns(msg)] = np.array([v], dtype=float)
        self.try_publish(stamp_ns(msg))

    def on_odom(self, msg):
        """Hold a tick's truth (/truth/odom); an invalid message is counted and dropped.

        Parameters
        ----------
        msg : nav_msgs/Odometry
            The tick's truth.
        """
        if not odometry_is_valid(msg):
            self.count_fault("truth_odom:rejected_invalid")
            return
        self.odom[stamp_ns(msg)] = msg
        self.try_publish(stamp_ns(msg))

    def on_field(self, msg):
        """Hold a tick's true field in body axes (/environment/magnetic_field).

        Parameters
        ----------
        msg : sensor_msgs/MagneticField
            Field [T], frame body (another frame or a non-finite value is counted and dropped).
        """
        B = magnetic_field_array(msg)
        if msg.header.frame_id != "body" or not finite(*B[0]):
            self.count_fault("magnetic_field:rejected_invalid")
            return
        self.field[stamp_ns(msg)] = B
        self.try_publish(stamp_ns(msg))

    def try_publish(self, t_ns):
        """Measure and publish tick t_ns once every input of it is held (older ticks are dropped).

        Parameters
        ----------
        t_ns : int
            The tick's stamp [ns].
        """
        if t_ns not in self.odom or t_ns not in self.field or (
                self.wheels.n and t_ns not in self.wheel_speed):
            return
        if t_ns <= self.last_ns:
            self.count_fault("rejected_out_of_order")
            self.odom.pop(t_ns)
            self.field.pop(t_ns)
            self.wheel_speed.pop(t_ns, None)
            return
        self.last_ns = t_ns
        _, r, q, w, vb = odometry_arrays(self.odom.pop(t_ns))
        B = self.field.pop(t_ns)
        speed = self.wheel_speed.pop(t_ns, None)
        for d in (self.odom, self.field, self.wheel_speed):
            for old in [k for k in d if k < t_ns]:
                del d[old]
        m = self.suite.measure(B, q, w, r, quat_rotate(q, vb).reshape(-1, 3), t_s=ns_to_seconds(t_ns))
        cov = self.covariances
        self.publish("/sensors/magnetometer", magnetic_field_msg(t_ns, "body", m.magnetometer[0], cov["magnetometer"]))
        self.publish("/sensors/gyro", gyro_msg(t_ns, m.gyro[0], cov["gyro"]))
        self.publish("/sensors/attitude", quaternion_stamped_msg(t_ns, "orbital", m.attitude[0]))
        self.publish("/sensors/orbit", eci_odometry_msg(t_ns, m.orbit_position[0], m.orbit_velocity[0]))
        if self.publish_error:
            self.publish("/sensors/orbit_error", eci_odometry_msg(t_ns, m.orbit_position_error[0],
                                                                  m.orbit_velocity_error[0]))
        if self.wheels.n:
            self.publish("/sensors/wheels", joint_state_msg(t_ns, self.wheels.names,
                                                            velocity=self.suite.tachometer(speed)[0]))


def main(args=None):
    """Console entry point of the sensors node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(SensorsNode, args))
