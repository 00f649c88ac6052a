"""Stereo analysis (sat_sim.stereo_analysis) on synthetic bags whose answer is known by
construction: the truth orbit is the planner's own circular orbit, the truth attitude the planned
line attitudes (optionally times a known constant rotation), wheel speeds chosen so the momenta
have known peaks."""
import json
import math
import os

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from sat_sim.bag import BagError
from sat_sim.stereo_analysis import analyse_stereo_bag, format_stereo_summary, interpolate_truth

STORE = get_typestore(Stores.ROS2_JAZZY)
G = STORE.types
PLANNER = {"target_latitude_deg": 45.0, "cross_track_offset_km": 200.0, "strip_length_km": 550.0,
           "ascending_node_time_s": 0.0, "altitude_km": 650.0, "inclination_deg": 98.0,
           "start_argument_of_latitude_deg": 60.0, "earth_rotation": True, "method": "exact",
           "program_step_s": 1.0, "use_sim_time": True}
J = [14.151, 0.0, 0.0, 0.0, 15.2, 0.0, 0.0, 0.0, 12.454]
IS = 0.01


@pytest.fixture(scope="module")
def plan():
    from stereo_planner.planner import plan_stereo_pair
    from stereo_planner.parameters import PARAMETERS, build_inputs
    p = dict(PARAMETERS)
    p.update({k: v for k, v in PLANNER.items() if k in PARAMETERS})
    task, options, table, step, t0 = build_inputs(p)
    return plan_stereo_pair(task, options, table), step


def planned_q_bo(plan, t):
    """Planned attitude body -> orbital: each image's lines (extrapolated linearly one tick
    beyond the image), the first image's first line before, the second's last after, and a
    straight interpolation of the angles across the retarget (not analysed)."""
    tl = plan.timeline
    ims = plan.images
    def lin(im, tt):
        k = np.clip(np.searchsorted(im.t_s, tt) - 1, 0, im.t_s.size - 2)
        x = (tt - im.t_s[k]) / (im.t_s[k + 1] - im.t_s[k])
        return im.angles_rad[k] + x * (im.angles_rad[k + 1] - im.angles_rad[k])
    if t < tl.t_n1_s - 1.0:
        ang = ims[0].angles_rad[0]
    elif t <= tl.t_k1_s + 1.0:
        ang = lin(ims[0], t)
    elif t < tl.t_n2_s - 1.0:
        x = (t - tl.t_k1_s - 1) / (tl.t_n2_s - tl.t_k1_s - 2)
        ang = (1 - x) * ims[0].angles_rad[-1] + x * ims[1].angles_rad[0]
    elif t <= tl.t_k2_s + 1.0:
        ang = lin(ims[1], t)
    else:
        ang = ims[1].angles_rad[-1]
    return Rotation.from_euler("YXZ", ang)


def truth_state(plan, t, extra):
    from stereo_planner.verification import _Scene
    pos, vel = _Scene(plan.task).sc_inertial(t)
    z = pos / np.linalg.norm(pos)
    y = np.cross(pos, vel)
    y /= np.linalg.norm(y)
    R_io = Rotation.from_matrix(np.stack([np.cross(y, z), y, z], 1))   # orbital -> inertial
    return pos, vel, R_io * planned_q_bo(plan, t) * extra


def write_bag(path, plan, step, extra=Rotation.identity(), h_peak=(1.2, 0.9, 0.6), cmd_peak=0.06,
              t_end=None):
    from stereo_planner.messages import program_to_msg
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    Header, Time, V3 = G["std_msgs/msg/Header"], G["builtin_interfaces/msg/Time"], G["geometry_msgs/msg/Vector3"]
    conn = {name: w.add_connection(name, typ, typestore=STORE) for name, typ in (
        ("/truth/odom", "nav_msgs/msg/Odometry"), ("/stereo/program", "trajectory_msgs/msg/MultiDOFJointTrajectory"),
        ("/stereo/timeline", "std_msgs/msg/String"), ("/satsim/provenance", "std_msgs/msg/String"),
        ("/truth/wheels", "sensor_msgs/msg/JointState"), ("/actuators/wheel_torque_cmd", "sensor_msgs/msg/JointState"))}
    prov = {"parameters": {"stereo_planner": PLANNER, "controller": {},
                           "dynamics": {"orbit.raan_deg": 0.0, "plant.inertia_kg_m2": J,
                                        "wheels.configuration": "orthogonal3",
                                        "wheels.spin_inertia_kg_m2": IS, "wheels.max_torque_Nm": 0.1,
                                        "wheels.max_momentum_Nms": 1.5}}}
    from stereo_planner.messages import timeline_to_json
    for name, data in (("/satsim/provenance", json.dumps(prov)), ("/stereo/timeline", timeline_to_json(plan, 0.0))):
        w.write(conn[name], 0, STORE.serialize_cdr(G["std_msgs/msg/String"](data=data), "std_msgs/msg/String"))
    # the rclpy program message, converted field by field into the rosbags type
    m = program_to_msg(plan, step, 0.0)
    pts = []
    for p in m.points:
        r, a, b = p.transforms[0].rotation, p.velocities[0].angular, p.accelerations[0].angular
        tr = G["geometry_msgs/msg/Transform"](translation=V3(x=0.0, y=0.0, z=0.0),
                                              rotation=G["geometry_msgs/msg/Quaternion"](x=r.x, y=r.y, z=r.z, w=r.w))
        tw = lambda v: G["geometry_msgs/msg/Twist"](linear=V3(x=0.0, y=0.0, z=0.0), angular=V3(x=v.x, y=v.y, z=v.z))
        pts.append(G["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
            transforms=[tr], velocities=[tw(a)], accelerations=[tw(b)],
            time_from_start=G["builtin_interfaces/msg/Duration"](sec=p.time_from_start.sec, nanosec=p.time_from_start.nanosec)))
    prog = G["trajectory_msgs/msg/MultiDOFJointTrajectory"](
        header=Header(stamp=Time(sec=0, nanosec=0), frame_id="orbital"), joint_names=["body"], points=pts)
    w.write(conn["/stereo/program"], 0, STORE.serialize_cdr(prog, "trajectory_msgs/msg/MultiDOFJointTrajectory"))
    t_end = t_end or plan.timeline.t_k2_s + 200
    ticks = np.arange(800.0, t_end + 0.5, 1.0)
    for k, t in enumerate(ticks):
        pos, vel, R_ib = truth_state(plan, t, extra)
        e = 1e-3
        om = (truth_state(plan, t - e, extra)[2].inv() * truth_state(plan, t + e, extra)[2]).as_rotvec() / (2 * e)
        vb = R_ib.inv().apply(vel)
        q = R_ib.as_quat()
        ns = int(round(t * 1e9))
        hdr = Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="eci")
        pose = G["geometry_msgs/msg/PoseWithCovariance"](
            pose=G["geometry_msgs/msg/Pose"](position=G["geometry_msgs/msg/Point"](x=pos[0], y=pos[1], z=pos[2]),
                                            orientation=G["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])),
            covariance=np.zeros(36))
        twist = G["geometry_msgs/msg/TwistWithCovariance"](
            twist=G["geometry_msgs/msg/Twist"](linear=V3(x=vb[0], y=vb[1], z=vb[2]), angular=V3(x=om[0], y=om[1], z=om[2])),
            covariance=np.zeros(36))
        odom = G["nav_msgs/msg/Odometry"](header=hdr, child_frame_id="body", pose=pose, twist=twist)
        w.write(conn["/truth/odom"], ns, STORE.serialize_cdr(odom, "nav_msgs/msg/Odometry"))
        # wheel momenta with known peaks: h_i = peak_i sin(2 pi (t - 800) / 400)
        h = np.array(h_peak) * math.sin(2 * math.pi * (t - 800.0) / 400.0)
        speed = h / IS - om                       # orthogonal3: a_i . omega = omega_i
        u = np.array([cmd_peak, -cmd_peak / 2, cmd_peak / 3]) * math.cos(2 * math.pi * (t - 800.0) / 400.0)
        js = lambda **kw: G["sensor_msgs/msg/JointState"](
            header=Header(stamp=hdr.stamp, frame_id="body"), name=["wheel_0", "wheel_1", "wheel_2"], **kw)
        z3 = np.zeros(3)
        w.write(conn["/truth/wheels"], ns, STORE.serialize_cdr(js(position=z3, velocity=speed, effort=u),
                                                               "sensor_msgs/msg/JointState"))
        w.write(conn["/actuators/wheel_torque_cmd"], ns, STORE.serialize_cdr(
            js(position=np.zeros(0), velocity=np.zeros(0), effort=u), "sensor_msgs/msg/JointState"))
    w.close()


def test_truth_on_the_program_acquires_the_pair(tmp_path, plan):
    path = str(tmp_path / "bag")
    write_bag(path, *plan)
    s = analyse_stereo_bag(path, out_dir=str(tmp_path / "out"), plots=True)
    assert s["acquired"], s["reason"]
    assert sorted(os.path.basename(f) for f in s["plots"]) == [
        "stereo_miss.png", "stereo_pointing.png", "stereo_wheels.png"]
    assert all(os.path.getsize(f) > 1000 for f in s["plots"])
    for im in s["images"]:
        assert im["covered"] and im["lines"] == 5500 and im["lines_within_limit"] == 5500
        assert im["pointing_error_deg"]["max"] < 1e-5
        assert im["miss_m"]["max"] < 1.0           # the planner's own verification: 1.2 mm
    lim = {x["quantity"]: x for x in s["wheels"]["limits"]}
    mom = lim["momentum [N m s]"]
    assert np.allclose(mom["peak"], [1.2, 0.9, 0.6], rtol=1e-3)
    assert mom["margin"][0] == pytest.approx(0.2, abs=1e-3) and not mom["hit"]
    cmd = lim["commanded torque [N m]"]
    assert cmd["peak"][0] == pytest.approx(0.06, rel=1e-9) and cmd["margin"][0] == pytest.approx(0.4)
    text = format_stereo_summary(s)
    assert "ACQUIRED" in text and "NOT ACQUIRED" not in text


def test_known_attitude_offsets(tmp_path, plan):
    """0.5 deg about the boresight: pointing error 0.5 deg, no miss; 0.2 deg about body x: the
    boresight is 0.2 deg off, the miss is slant range x 0.2 deg (> 2.3 km), the pair is lost."""
    p1 = str(tmp_path / "yaw")
    write_bag(p1, *plan, extra=Rotation.from_rotvec([0.0, 0.0, math.radians(0.5)]))
    s = analyse_stereo_bag(p1)
    for im in s["images"]:
        assert im["pointing_error_deg"]["max"] == pytest.approx(0.5, abs=1e-5)
        assert im["pointing_error_deg"]["three_sigma"] == pytest.approx(0.5, abs=1e-4)
        assert im["boresight_error_deg"]["max"] < 1e-5 and im["miss_m"]["max"] < 1.0
    assert s["acquired"]
    p2 = str(tmp_path / "roll")
    write_bag(p2, *plan, extra=Rotation.from_rotvec([math.radians(0.2), 0.0, 0.0]), h_peak=(1.5, 0.2, 0.2),
              cmd_peak=0.1)
    s = analyse_stereo_bag(p2)
    assert not s["acquired"]
    for im in s["images"]:
        assert im["boresight_error_deg"]["max"] == pytest.approx(0.2, abs=1e-5)
        assert 650e3 * math.radians(0.2) < im["miss_m"]["max"] < 1300e3 * math.radians(0.2)
        assert im["lines_within_limit"] == 0
    assert any("momentum" in x and "+0.0%" in x for x in s["limits_hit"]), s["limits_hit"]
    assert any("commanded torque" in x for x in s["limits_hit"]), s["limits_hit"]
    assert "NOT ACQUIRED" in format_stereo_summary(s)


def test_short_run_and_non_stereo_bags(tmp_path, plan):
    p = str(tmp_path / "short")
    write_bag(p, *plan, t_end=1150.0)
    s = analyse_stereo_bag(p)
    assert not s["acquired"] and "ends before" in s["reason"]
    with pytest.raises(BagError):
        analyse_stereo_bag(str(tmp_path / "nothing"))


def test_truth_interpolation_is_exact_for_constant_acceleration():
    """Position and attitude between ticks: a rotation about a fixed axis with constant angular
    acceleration (the ZOH torque of a tick) is followed to 1e-9 rad by the cubic Hermite."""
    t = np.arange(0.0, 6.0)
    alpha, w0 = 2.4e-3, 0.01
    ang = w0 * t + 0.5 * alpha * t * t
    axis = np.array([0.3, 0.9, 0.3]) / np.linalg.norm([0.3, 0.9, 0.3])
    q = Rotation.from_rotvec(ang[:, None] * axis).as_quat()
    om = (w0 + alpha * t)[:, None] * axis
    r = np.stack([7e6 * np.cos(1e-3 * t), 7e6 * np.sin(1e-3 * t), 0 * t], 1)
    v = np.stack([-7e3 * np.sin(1e-3 * t), 7e3 * np.cos(1e-3 * t), 0 * t], 1)
    vb = Rotation.from_quat(q).inv().apply(v)
    tq = np.linspace(0.05, 4.95, 50)
    rr, _, qq = interpolate_truth({"t_s": t, "q": q, "omega": om, "r_eci": r, "v_body": vb}, tq)
    ang_q = w0 * tq + 0.5 * alpha * tq * tq
    err = (Rotation.from_rotvec(ang_q[:, None] * axis).inv() * Rotation.from_quat(qq)).magnitude()
    assert err.max() < 1e-9
    r_true = np.stack([7e6 * np.cos(1e-3 * tq), 7e6 * np.sin(1e-3 * tq), 0 * tq], 1)
    assert np.abs(rr - r_true).max() < 1e-3       # m (1e-3 rad/s for 1 s: 0.9 m for linear)
