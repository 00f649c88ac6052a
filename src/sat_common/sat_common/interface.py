"""The public interface of the node graph: topics, message types, frames, units and QoS.

This table is the contract a replacement node (a user's controller, a replay tool) is written
against; docs/architecture.md documents it. QoS is described here without rclpy (node_support turns it into
rclpy QoSProfiles).
"""
from dataclasses import dataclass


@dataclass(frozen=True)
class Qos:
    """QoS of a topic, without rclpy (node_support.qos_profile makes the rclpy profile).

    Parameters
    ----------
    reliable : bool, optional
        RELIABLE (True) or BEST_EFFORT.
    transient_local : bool, optional
        TRANSIENT_LOCAL (latched: a late joiner gets the last `depth` messages) or VOLATILE.
    depth : int, optional
        KEEP_LAST history depth.
    """

    reliable: bool = True
    transient_local: bool = False
    depth: int = 5000


STREAM = Qos(reliable=True, transient_local=False, depth=5000)   # per-tick data
LATCHED = Qos(reliable=True, transient_local=True, depth=1)      # provenance, programs
LATCHED_MANY = Qos(reliable=True, transient_local=True, depth=50)


@dataclass(frozen=True)
class Topic:
    """One topic of the standard graph. The launcher (sat_sim.run_files) derives the graph from
    these rows: the nodes it starts (the publishers), each node's subscriptions (`subscribers`;
    the controller's are narrowed to the inputs its mode reads), the start-up wait of the
    dynamics (`lockstep` topics) and what the recorder records by default (`recorded`).

    Parameters
    ----------
    name : str
        Topic name.
    type : str
        ROS type string pkg/msg/Name.
    frame : str
        header.frame_id of its messages (a FRAMES key), or "" when unstamped.
    units : str
        Units of its values.
    qos : Qos
        Its QoS.
    publisher : str
        Node that publishes it in the standard graph.
    description : str
        What it carries.
    subscribers : tuple of str, optional
        Nodes of the standard graph subscribing to it, besides the recorder.
    lockstep : bool, optional
        In the tick chain: the dynamics waits for its endpoints before tick 0.
    needs_wheels : bool, optional
        Exists only when the spacecraft has wheels.
    recorded : bool, optional
        Recorded when the scenario does not list the recorder's topics.
    derived_from : tuple of str, optional
        Not on DDS: the recorder computes it from these recorded topics and writes it into the
        bag (sat_sim.viewer_stream).
    """
    name: str
    type: str          # ROS type string pkg/msg/Name
    frame: str
    units: str
    qos: Qos
    publisher: str     # node name that publishes it in the standard graph
    description: str
    subscribers: tuple = ()    # nodes of the standard graph subscribing to it, besides the recorder
    lockstep: bool = False     # in the tick chain: the dynamics waits for its endpoints before tick 0
    needs_wheels: bool = False  # exists only when the spacecraft has wheels
    recorded: bool = True      # recorded when the scenario does not list the recorder's topics
    derived_from: tuple = ()   # not on DDS: the recorder computes it from these recorded topics
    #                            and writes it into the bag (sat_sim.viewer_stream)


TOPICS = [
    Topic("/clock", "rosgraph_msgs/msg/Clock", "-", "sim time", STREAM, "dynamics",
          "sim time, once per control tick",
          lockstep=True),
    Topic("/truth/odom", "nav_msgs/msg/Odometry", "eci -> body", "m, m/s, rad/s", STREAM, "dynamics",
          "true state at each tick: position ECI, orientation body->ECI, twist in body axes "
          "(angular = omega_BN_B, linear = orbital velocity in body axes)",
          subscribers=("environment", "sensors"), lockstep=True),
    Topic("/environment/magnetic_field", "sensor_msgs/msg/MagneticField", "body", "T", STREAM,
          "environment", "true geomagnetic field in body axes at the tick",
          subscribers=("sensors",), lockstep=True),
    Topic("/environment/magnetic_field_eci", "geometry_msgs/msg/Vector3Stamped", "eci", "T", STREAM,
          "environment", "true geomagnetic field in ECI at the tick"),
    Topic("/environment/torque/gravity_gradient", "geometry_msgs/msg/WrenchStamped", "body", "N m",
          STREAM, "environment", "gravity-gradient torque [A, eq. (2)] at the tick"),
    Topic("/environment/torque/body_magnetism", "geometry_msgs/msg/WrenchStamped", "body", "N m",
          STREAM, "environment", "residual + induced body magnetism (m + K B) x B [A, eq. (4)]; none while the model is off"),
    Topic("/environment/torque/aerodynamic", "geometry_msgs/msg/WrenchStamped", "body", "N m",
          STREAM, "environment", "aerodynamic torque [A, eq. (5)]; none while the model is off"),
    Topic("/environment/torque/solar_pressure", "geometry_msgs/msg/WrenchStamped", "body", "N m",
          STREAM, "environment", "solar radiation pressure torque [A, eq. (6)]; none while the model is off"),
    Topic("/environment/torque/held", "geometry_msgs/msg/WrenchStamped", "body", "N m", STREAM,
          "environment", "sum of the torques the integrator holds over the tick "
          "(body magnetism + aerodynamic + solar); lockstep input of dynamics",
          subscribers=("dynamics",), lockstep=True),
    Topic("/environment/torque/total", "geometry_msgs/msg/WrenchStamped", "body", "N m", STREAM,
          "environment", "sum of all environment torques [A, eq. (1)] at the tick"),
    Topic("/sensors/magnetometer", "sensor_msgs/msg/MagneticField", "body", "T", STREAM, "sensors",
          "measured field: (1 + scale error) B + noise; magnetic_field_covariance = "
          "diag(magnetometer.noise_std_T^2) [T^2]",
          subscribers=("controller",), lockstep=True),
    Topic("/sensors/gyro", "sensor_msgs/msg/Imu", "body", "rad/s", STREAM, "sensors",
          "measured omega_BN_B (angular_velocity only; orientation_covariance[0] = -1); "
          "angular_velocity_covariance = diag(gyro.noise_std^2) [(rad/s)^2]",
          subscribers=("controller",), lockstep=True),
    Topic("/sensors/attitude", "geometry_msgs/msg/QuaternionStamped", "orbital", "-", STREAM,
          "sensors", "attitude determination: rotation body -> orbital frame, with error",
          subscribers=("controller",), lockstep=True),
    Topic("/sensors/orbit", "nav_msgs/msg/Odometry", "eci", "m, m/s", STREAM, "sensors",
          "orbit knowledge: estimated ECI position (pose.position) and ECI velocity (twist.linear)",
          subscribers=("controller",), lockstep=True),
    Topic("/sensors/orbit_error", "nav_msgs/msg/Odometry", "eci", "m, m/s", STREAM, "sensors",
          "orbit knowledge minus truth: position error (pose.position) and velocity error "
          "(twist.linear), published with orbit_knowledge.model sgp4 only"),
    Topic("/actuators/dipole_cmd", "geometry_msgs/msg/Vector3Stamped", "body", "A m^2", STREAM,
          "controller", "magnetorquer dipole command, stamped with the tick it answers",
          subscribers=("dynamics",), lockstep=True),
    Topic("/actuators/wheel_torque_cmd", "sensor_msgs/msg/JointState", "wheel axes", "N m", STREAM,
          "controller", "wheel motor torque command per wheel (effort; name = wheel_0..), stamped "
          "with the tick it answers; a lockstep input of dynamics when wheels exist",
          subscribers=("dynamics",), lockstep=True, needs_wheels=True),
    Topic("/truth/wheels", "sensor_msgs/msg/JointState", "wheel axes", "rad/s, N m", STREAM,
          "dynamics", "true wheel speeds relative to the body at the tick (velocity) and the "
          "motor torques applied over the previous tick after the plant's limits (effort); "
          "position = 0 (not modelled)",
          subscribers=("sensors",), lockstep=True, needs_wheels=True),
    Topic("/sensors/wheels", "sensor_msgs/msg/JointState", "wheel axes", "rad/s", STREAM, "sensors",
          "tachometers: measured wheel speeds relative to the body (velocity)",
          subscribers=("controller",), lockstep=True, needs_wheels=True),
    Topic("/controller/mode", "std_msgs/msg/String", "-", "-", STREAM, "controller",
          "controller mode of the tick (detumble, acquire, hold, paper, bdot; wheel_track: "
          "wheel_hold, wheel_lead_in, wheel_program, wheel_lead_out), one per command"),
    Topic("/stereo/program", "trajectory_msgs/msg/MultiDOFJointTrajectory", "orbital", "rad, rad/s, rad/s^2",
          LATCHED, "stereo_planner", "stereo-imaging attitude program relative to the orbital frame "
          "(paper B); header.stamp = plan t = 0, points by time_from_start",
          subscribers=("controller",)),
    Topic("/stereo/timeline", "std_msgs/msg/String", "-", "JSON, s", LATCHED, "stereo_planner",
          "t_n1, t_k1, t_n2, t_k2 (sim s), slew duration, feasibility",
          subscribers=("controller",)),
    Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "-", "-", LATCHED_MANY, "dynamics",
          "lockstep timeouts and rejected commands"),
    Topic("/satsim/provenance", "std_msgs/msg/String", "-", "JSON", LATCHED, "recorder",
          "scenario, seed, interpretations, versions, git commit"),
    Topic("/satsim/node_parameters", "std_msgs/msg/String", "-", "JSON", LATCHED_MANY, "every node",
          "resolved parameters of each node (one latched message per node)"),
    Topic("/satsim/node_stats", "std_msgs/msg/String", "-", "JSON", LATCHED_MANY, "every node",
          "per-topic publish counts and fault counters, sent by each node at exit"),
    Topic("/satsim/recorder_progress", "std_msgs/msg/String", "-", "JSON", STREAM, "recorder",
          "last tick fully received by the recorder (back-pressure for lockstep)",
          subscribers=("dynamics",), recorded=False),
]

# Derived topics (issue 15): written into every bag by the recorder from the truth it records
# (sat_sim.viewer_stream; tf2_msgs has no Python package here, and the graph's own topics stay as
# they are), so Foxglove's 3D panel has frames and markers and its plots need no offline step.
_VIEW = ("/truth/odom",)
TOPICS += [
    Topic("/tf", "tf2_msgs/msg/TFMessage", "eci -> ecef, eci -> orbital -> body", "m", STREAM, "recorder",
          "frame tree from the truth: ecef (Earth rotation angle of the run), orbital (A-2, origin at "
          "the spacecraft), body (attitude body -> orbital); every viewer.tf_period_s of sim time",
          derived_from=_VIEW),
    Topic("/tf_static", "tf2_msgs/msg/TFMessage", "body -> magnetometer, gyro, camera", "m", LATCHED,
          "recorder", "body-fixed mounts (camera +z = body -z boresight, B-4), once at the first tick",
          derived_from=_VIEW),
    Topic("/attitude/angles", "geometry_msgs/msg/Vector3Stamped", "orbital", "deg", STREAM, "recorder",
          "roll (x), pitch (y), yaw (z) of the body relative to the orbital frame (A-2, A-3), every "
          "tick; R1 limit +-5 deg", derived_from=_VIEW),
    Topic("/attitude/rates", "geometry_msgs/msg/Vector3Stamped", "body", "deg/s", STREAM, "recorder",
          "body rate relative to the orbital frame in body axes (A-1), every tick; R2 limit +-0.01 deg/s",
          derived_from=_VIEW),
    Topic("/attitude/margin/angle", "geometry_msgs/msg/Vector3Stamped", "orbital", "-", STREAM, "recorder",
          "R1 margin per axis, 1 - |angle| / 5 deg (negative: beyond the limit); its minimum over "
          "the steady-state window is the analysis' margin", derived_from=_VIEW),
    Topic("/attitude/margin/rate", "geometry_msgs/msg/Vector3Stamped", "body", "-", STREAM, "recorder",
          "R2 margin per axis, 1 - |rate| / 0.01 deg/s", derived_from=_VIEW),
    Topic("/viewer/scene", "visualization_msgs/msg/MarkerArray", "ecef, eci, body, camera", "m", STREAM,
          "recorder", "Earth (sphere, graticule), osculating orbit, body shape (faceted geometry) and "
          "axes, camera boresight with a planner; at the first tick and every viewer.scene_period_s",
          derived_from=_VIEW),
    Topic("/viewer/vectors", "visualization_msgs/msg/MarkerArray", "orbital, camera", "m", STREAM,
          "recorder", "field (2.5 m), Sun (3 m, grey in eclipse) and dipole (0.2 m per A m^2) arrows; "
          "with a planner the boresight ray to the ground; every viewer.marker_period_s",
          derived_from=("/truth/odom", "/environment/magnetic_field", "/actuators/dipole_cmd")),
]

# The frames the topics name (frame ids; "pose of the child in the parent" for the tree).
FRAMES = {
    "eci": "inertial frame of the truth, the root of /tf",
    "ecef": "Earth-fixed: eci rotated about z by the run's Earth rotation angle",
    "orbital": "orbital frame (A-2): X0 along-track, Y0 along r x v, Z0 along r (zenith), origin at the spacecraft",
    "body": "spacecraft body axes (principal axes of the paper's inertia), origin at the centre of mass",
    "magnetometer": "magnetometer mount: body axes",
    "gyro": "gyro mount: body axes",
    "camera": "imager of paper B: +z = body -z boresight, x = body x",
}

TOPIC_BY_NAME = {t.name: t for t in TOPICS}


def default_recorded_topics():
    """The topics the recorder records when the scenario does not list them (`Topic.recorded`).

    Returns
    -------
    list of str
        Topic names, in TOPICS order.
    """
    return [t.name for t in TOPICS if t.recorded]

# Topics that are bookkeeping, excluded from "simulation data" counts.
META_TOPICS = ("/satsim/node_stats", "/satsim/recorder_progress")

# Exit status of the dynamics node when the state became non-finite and it stopped the run (the
# launcher reports it as a run failure, not a start-up failure, even before the first progress).
NODE_EXIT_NONFINITE_STATE = 4
