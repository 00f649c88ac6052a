"""Sensors node: magnetometer, gyro, attitude determination and orbit knowledge with the Table 2
errors of paper A, and the wheel tachometers when wheels exist (/truth/wheels -> /sensors/wheels).
Publishes tick k once it holds /truth/odom, the true field (and the true wheel speeds) of tick k.
Thin: the error models are sat_sensors.models. It reads and writes the messages as CDR bytes
(sat_common.cdr: no Python message objects in the tick chain)."""
import numpy as np

from sat_common import cdr
from sat_common.codecs import eci_odometry_cdr, gyro_cdr, valid_truth_odometry
from sat_common.node_support import SimNode, finite, run_node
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
            self.make_subscription("/truth/wheels", self.on_wheels, raw=True)
        self.make_subscription("/truth/odom", self.on_odom, raw=True)
        self.make_subscription("/environment/magnetic_field", self.on_field, raw=True)

    def on_wheels(self, data):
        """Hold a tick's true wheel speeds (/truth/wheels); invalid ones are counted and dropped.

        Parameters
        ----------
        data : bytes
            sensor_msgs/JointState, CDR: velocity [rad/s] per wheel, relative to the body.
        """
        try:
            t_ns, _, _, _, v, _ = cdr.decode_joint_state(data)
        except cdr.CdrError:
            v = None
        if v is None or len(v) != self.wheels.n or not finite(*v):
            self.count_fault("truth_wheels:rejected_invalid")
            return
        self.wheel_speed[t_ns] = np.array([v], dtype=float)
        self.try_publish(t_ns)

    def on_odom(self, data):
        """Hold a tick's truth (/truth/odom); an invalid message is counted and dropped.

        Parameters
        ----------
        data : bytes
            The tick's truth, CDR (sat_common.codecs.truth_odometry_cdr).
        """
        truth = valid_truth_odometry(data)
        if truth is None:
            self.count_fault("truth_odom:rejected_invalid")
            return
        self.odom[truth[0]] = truth[1:]
        self.try_publish(truth[0])

    def on_field(self, data):
        """Hold a tick's true field in body axes (/environment/magnetic_field).

        Parameters
        ----------
        data : bytes
            sensor_msgs/MagneticField, CDR: field [T], frame body (another frame, a non-finite
            value or an unreadable message is counted and dropped).
        """
        try:
            t_ns, frame, B = cdr.decode_vector3_stamped(data)
        except cdr.CdrError:
            frame = None
        if frame != "body" or not finite(*B):
            self.count_fault("magnetic_field:rejected_invalid")
            return
        self.field[t_ns] = np.array([B])
        self.try_publish(t_ns)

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
        r, q, w, vb = (np.array([a]) for a in self.odom.pop(t_ns))
        B = self.field.pop(t_ns)
        speed = self.wheel_speed.pop(t_ns, None)
        for d in (self.odom, self.field, self.wheel_speed):
            for old in [k for k in d if k < t_ns]:
                del d[old]
        m = self.suite.measure(B, q, w, r, quat_rotate(q, vb).reshape(-1, 3), t_s=ns_to_seconds(t_ns))
        cov = self.covariances
        self.publish("/sensors/magnetometer", cdr.magnetic_field(t_ns, "body", m.magnetometer[0], cov["magnetometer"]))
        self.publish("/sensors/gyro", gyro_cdr(t_ns, m.gyro[0], cov["gyro"]))
        self.publish("/sensors/attitude", cdr.quaternion_stamped(t_ns, "orbital", m.attitude[0]))
        self.publish("/sensors/orbit", eci_odometry_cdr(t_ns, m.orbit_position[0], m.orbit_velocity[0]))
        if self.publish_error:
            self.publish("/sensors/orbit_error", eci_odometry_cdr(t_ns, m.orbit_position_error[0],
                                                                  m.orbit_velocity_error[0]))
        if self.wheels.n:
            self.publish("/sensors/wheels", cdr.joint_state(t_ns, "body", self.wheels.names,
                                                            velocity=self.suite.tachometer(speed)[0]))


def main(args=None):
    """Console entry point of the sensors node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(SensorsNode, args))
