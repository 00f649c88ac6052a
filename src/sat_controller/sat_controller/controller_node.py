"""Controller node: publishes the dipole command of each tick on /actuators/dipole_cmd (stamped
with the tick it answers, frame body, A m^2) and the mode on /controller/mode.

Thin: the law comes from sat_controller.factory (the same factory the in-process driver uses),
a sat_controller.protocol.Controller. Only sensor topics as inputs. Per tick it waits until it holds every
input its law needs (`mode: bdot` needs the magnetometer only; the three-axis modes need
magnetometer, gyro, attitude and orbit; with wheels also the gyro and /sensors/wheels), then
computes and publishes. `mode: wheel_track` also subscribes to /stereo/program and
/stereo/timeline (latched, TRANSIENT_LOCAL: a late joiner gets them) and tracks the program. With wheels it publishes /actuators/wheel_torque_cmd (JointState,
effort per wheel) every tick, zeros if the law drives no wheel (the dynamics waits for it).
The tick's inputs and outputs are read and written as CDR bytes (sat_common.cdr: no Python
message objects in the tick chain)."""
import json

import numpy as np

from sat_common import cdr
from sat_common.node_support import SimNode, finite, run_node
from sat_common.parameters import ParameterError
from sat_common.shared_parameters import SHARED
from sat_dynamics.wheels import WheelSet

from .factory import controller_inputs, controller_inputs_with_wheels, make_controller
from .magnetic_laws import WHEEL_INPUT
from .onboard import check_onboard_parameters
from .parameters import CONTROLLER

def _orbit(data):
    """(stamp, frame, (r [m], v [m/s]) in ECI) of a /sensors/orbit Odometry."""
    t_ns, frame, _, r, _, v, _ = cdr.decode_odometry(data)
    return t_ns, frame, r + v


def _imu_rate(data):
    """(stamp, frame, angular_velocity [rad/s]) of a /sensors/gyro Imu."""
    t_ns, frame, _, w, _ = cdr.decode_imu(data)
    return t_ns, frame, w


def _joint_velocity(data):
    """(stamp, frame, velocity [rad/s]) of a /sensors/wheels JointState."""
    t_ns, frame, _, _, v, _ = cdr.decode_joint_state(data)
    return t_ns, frame, v


# each input's CDR decoder (t_ns, frame, values) and the frame its header must name
DECODE = {"/sensors/magnetometer": (cdr.decode_vector3_stamped, "body"),
          "/sensors/gyro": (_imu_rate, "body"), "/sensors/attitude": (cdr.decode_quaternion_stamped, "orbital"),
          "/sensors/orbit": (_orbit, "eci"), WHEEL_INPUT: (_joint_velocity, "body")}


def _cross_check(p):
    """The on-board models' checks (an unusable on-board TLE or field epoch: one line, exit 2)."""
    msg = check_onboard_parameters(p)
    if msg:
        raise ParameterError(msg)


class ControllerNode(SimNode):
    """ROS 2 node ``controller`` (see the module docstring): builds the law with
    sat_controller.factory.make_controller (N = 1), collects each tick's inputs and publishes the
    dipole, the wheel torques (with wheels) and the mode.

    Parameters
    ----------
    **node_kwargs
        Keyword arguments of rclpy.node.Node (parameter_overrides, ...).
    """
    def __init__(self, **node_kwargs):
        super().__init__("controller", SHARED.merged(CONTROLLER), _cross_check, **node_kwargs)
        self.law = make_controller(self.params, 1)
        self.wheels = WheelSet.from_parameters(self.params)
        self.inputs = controller_inputs_with_wheels(self.params, controller_inputs(self.params))
        self.pending = {}
        self.last_ns = -1
        self.make_publisher("/actuators/dipole_cmd")
        if self.wheels.n:
            self.make_publisher("/actuators/wheel_torque_cmd")
        self.make_publisher("/controller/mode")
        # the magnetometer last: the sensors node waits for its subscription before its first
        # message, so the other readers are announced (and matched) before it
        for topic in sorted(self.inputs, key=lambda t: t == "/sensors/magnetometer"):
            self.make_subscription(topic, lambda data, t=topic: self.on_input(t, data), raw=True)
        if self.law.follows_program:   # wheel_track: the stereo program (latched)
            self.make_subscription("/stereo/program", self.on_program)
            self.make_subscription("/stereo/timeline", self.on_timeline)

    def on_program(self, msg):
        """Hand a /stereo/program message to the law (`Controller.set_program_msg`); a message it
        cannot use is counted (program:rejected_invalid) and logged.

        Parameters
        ----------
        msg : trajectory_msgs/MultiDOFJointTrajectory
            The stereo planner's programme.
        """
        try:
            self.law.set_program_msg(msg)
        except (ValueError, AttributeError, IndexError, TypeError) as exc:
            self.count_fault("program:rejected_invalid")
            self.get_logger().warning(f"stereo program rejected: {exc}")
            return
        self.get_logger().info(f"tracking the stereo program: {len(msg.points)} points")

    def on_timeline(self, msg):
        """Hand the image windows of a /stereo/timeline message to the law (`set_imaging`); malformed
        JSON or windows are counted (timeline:rejected_invalid).

        Parameters
        ----------
        msg : std_msgs/String
            JSON with t_n1, t_k1, t_n2, t_k2 [s].
        """
        try:
            tl = json.loads(msg.data)
            windows = [(float(tl["t_n1"]), float(tl["t_k1"])), (float(tl["t_n2"]), float(tl["t_k2"]))]
        except (ValueError, KeyError, TypeError):
            self.count_fault("timeline:rejected_invalid")
            return
        self.law.set_imaging(windows)
        self.get_logger().info("stereo image windows: " + ", ".join(f"{a:.2f}-{b:.2f} s" for a, b in windows))

    def on_input(self, topic, data):
        """Decode and hold one input of a tick (an unreadable message, an invalid frame or values,
        or an old tick, are counted); compute once every input of the tick is held.

        Parameters
        ----------
        topic : str
            The input topic (a DECODE key).
        data : bytes
            Its message, CDR.
        """
        decode, frame = DECODE[topic]
        name = topic.rsplit("/", 1)[-1]
        try:
            t_ns, got_frame, values = decode(data)
        except cdr.CdrError:
            got_frame = None
        if got_frame != frame or not finite(*values) or (
                topic == WHEEL_INPUT and len(values) != self.wheels.n):
            self.count_fault(f"{name}:rejected_invalid")
            return
        if t_ns <= self.last_ns:
            self.count_fault(f"{name}:rejected_out_of_order")
            return
        self.pending.setdefault(t_ns, {})[topic] = np.array([values], dtype=float)
        if len(self.pending[t_ns]) == len(self.inputs):
            self.compute(t_ns, self.pending.pop(t_ns))
            for old in [k for k in self.pending if k < t_ns]:
                self.count_fault("inputs:incomplete_tick_dropped")
                del self.pending[old]

    def compute(self, t_ns, got):
        """Step the law with a tick's inputs and publish /controller/mode, /actuators/dipole_cmd
        and (with wheels) /actuators/wheel_torque_cmd.

        Parameters
        ----------
        t_ns : int
            The tick's stamp [ns].
        got : dict
            {topic: ndarray, shape (1, k)} the tick's decoded inputs.
        """
        self.last_ns = t_ns
        meas = {"magnetometer": got["/sensors/magnetometer"], "t_s": t_ns / 1e9}
        if "/sensors/gyro" in got:
            meas["gyro"] = got["/sensors/gyro"]
        if "/sensors/attitude" in got:
            meas["attitude"] = got["/sensors/attitude"]
        if "/sensors/orbit" in got:
            meas["orbit_position"] = got["/sensors/orbit"][:, :3]
            meas["orbit_velocity"] = got["/sensors/orbit"][:, 3:]
        if self.wheels.n:
            meas["wheel_speed"] = got[WHEEL_INPUT]
            meas["wheel_momentum"] = self.wheels.momentum(meas["wheel_speed"], meas["gyro"])
        m = self.law.step_measurements(meas)[0]
        # the mode first: it has no header, so the bag stamps it with the last /clock the
        # recorder took; sent after the commands it would race the dynamics' next /clock
        self.publish("/controller/mode", cdr.string_msg(self.law.mode_names[int(self.law.mode[0])]))
        self.publish("/actuators/dipole_cmd", cdr.vector3_stamped(t_ns, "body", m[:3]))
        if self.wheels.n:
            u = self.law.wheel_torque
            self.publish("/actuators/wheel_torque_cmd", cdr.joint_state(
                t_ns, "body", self.wheels.names,
                effort=np.zeros(self.wheels.n) if u is None else np.asarray(u, dtype=float).reshape(-1)))


def main(args=None):
    """Console entry point of the controller node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(ControllerNode, args))
