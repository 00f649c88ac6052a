"""Stereo-pair analysis of a run from its bag alone (issue 7, paper B): was the pair acquired?

From the bag: the program (/stereo/program), the timeline (/stereo/timeline), the truth
(/truth/odom), the wheels (/truth/wheels, /actuators/wheel_torque_cmd, when present) and the
provenance (/satsim/provenance: the planner's, the dynamics' and the controller's parameters).

* The plan is recomputed from the recorded planner parameters (the same planner, so the image
  line times and attitudes are those the program was sampled from) and checked against the
  recorded timeline.
* Truth at each image line's time: position by cubic Hermite interpolation between ticks (with
  the velocity), attitude by cubic Hermite of the rotation vector (with the body rate).
* Pointing error per image: principal angle between the truth attitude relative to the orbital
  frame (A-2) and the planned attitude of the line (the program at line resolution; the 1 s
  message samples it), and the angle between the truth and the planned boresight (body -z).
  Max, mean and 3-sigma (|mean| + 3 std, A-12) in degrees.
* Ground miss per line (statistics over the lines whose boresight meets the Earth; the others
  are counted as off the Earth): the truth boresight cast to the sphere with the planner's own ray cast
  (`stereo_planner.verification.ground_points_from_state`) in the planner's Earth-fixed frame
  (Greenwich at the ascending node at plan t = 0; sim ECI -> planner inertial by -RAAN about z),
  great-circle distance to the line centre built by `strip_line_centres`.
* Wheels: per wheel peak |h| (h_i = I_s,i (a_i . omega + Omega_i)) and peak |u| (applied and
  commanded) against max_momentum / max_torque, margins 1 - peak / limit, which limit was hit
  (|h| >= 99.9 % of the limit; command at the torque limit) and, a priori, what the program
  demands of each wheel (the reference's inertial rate and acceleration with the truth orbit;
  total momentum conserved from the start of the program's span; minimum-norm split).
* Verdict: the pair is acquired when every line of both images misses by at most
  `miss_limit_m` (default 1 km, ten 100 m lines; a small fraction of a push-broom swath).
* A real target (the recorded planner parameters say ``target_mode: real``, issue 17 item 5):
  the plan is the real planner's on the recorded shared orbit (`stereo_planner.real_target`), the
  miss per line is the recorded truth boresight cast onto the WGS-84 ellipsoid with the epoch's
  Earth rotation (`real_image_metrics`, `stereo_planner.real_verification.ray_cast_gcrs`) against
  the planned ground line centre, and the footprint check passes when every line of both images
  misses by at most `REAL_FOOTPRINT_LIMIT_M` (50 m, half the line spacing); docs/stereo_closed_loop.md.

API: `analyse_stereo_bag(path) -> dict`, `format_stereo_summary(dict) -> str`. `is_stereo_bag`
tells whether a bag has a program. Errors are `BagError` with a one-line message.
"""
import json

import numpy as np
from scipy.spatial.transform import Rotation

from sat_controller.wheel_control import AttitudeProgram
from sat_dynamics.attitude import attitude_to_orbital, quat_rotate

from . import bag as B
from .bag import BagError

PROGRAM = "/stereo/program"
TIMELINE = "/stereo/timeline"
TRUTH_WHEELS = "/truth/wheels"
WHEEL_CMD = "/actuators/wheel_torque_cmd"
MISS_LIMIT_M = 1000.0
#: Footprint check of a real target's pair: every line's boresight within half the 100 m line
#: spacing of its planned ground line (never on the neighbour's), the tolerance issue 17 sets for
#: the plan's own images.
REAL_FOOTPRINT_LIMIT_M = 50.0


def is_stereo_bag(path):
    """Whether a bag holds a /stereo/program message (a stereo run).

    Parameters
    ----------
    path : str
        The bag folder.

    Returns
    -------
    bool
        False also for an unreadable bag.
    """
    try:
        return B.topic_counts(path).get(PROGRAM, 0) > 0
    except BagError:
        return False


def _stats_deg(x_rad):
    x = np.degrees(np.asarray(x_rad, dtype=float))
    return {"max": float(x.max()), "mean": float(x.mean()),
            "three_sigma": float(abs(x.mean()) + 3 * x.std())}


def _rz(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def interpolate_truth(truth, t_s):
    """(r_eci (M,3), v_eci (M,3), q body->ECI (M,4)) at times t_s inside the ticks: cubic
    Hermite of the position with the velocity, of the attitude with the body rate.

    Parameters
    ----------
    truth : dict
        t_s (K,), r_eci (K, 3), q (K, 4) body -> ECI, omega (K, 3), v_body (K, 3) (sat_sim.bag.truth_arrays).
    t_s : array_like, shape (M,)
        Times [s] inside the recorded span (ValueError otherwise).

    Returns
    -------
    r_eci : ndarray, shape (M, 3)
        Position [m].
    v_eci : ndarray, shape (M, 3)
        Velocity [m/s].
    q : ndarray, shape (M, 4)
        Attitude body -> ECI.
    """
    t = truth["t_s"]
    tq = np.asarray(t_s, dtype=float)
    if tq.min() < t[0] or tq.max() > t[-1]:
        raise ValueError("times outside the recorded truth")
    v = quat_rotate(truth["q"], truth["v_body"]).reshape(-1, 3)
    k = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 2)
    h = (t[k + 1] - t[k])[:, None]
    x = (tq - t[k])[:, None]
    x = x / h
    h00, h10, h01, h11 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x, -2 * x**3 + 3 * x**2, x**3 - x**2
    r = h00 * truth["r_eci"][k] + h10 * h * v[k] + h01 * truth["r_eci"][k + 1] + h11 * h * v[k + 1]
    dh00, dh10, dh01, dh11 = 6 * x**2 - 6 * x, 3 * x**2 - 4 * x + 1, -6 * x**2 + 6 * x, 3 * x**2 - 2 * x
    vv = (dh00 * truth["r_eci"][k] + dh01 * truth["r_eci"][k + 1]) / h + dh10 * v[k] + dh11 * v[k + 1]
    return r, vv, hermite_attitude(t, truth["q"], truth["omega"], tq, k)


def hermite_attitude(t, q, omega_body, tq, k=None):
    """Attitude (M, 4) at times tq from ticks (t, q body -> ECI, omega body axes): per tick
    interval, R_k exp(phi(x)) with phi the cubic Hermite of the rotation vector (phi(0) = 0,
    phi(1) = log(R_k^T R_k+1), end derivatives h omega_k, h omega_k+1). A torque held over the tick
    gives a near-constant acceleration, which the cubic follows (slerp would not: 1e-4 rad at the
    start of a 2.4e-3 rad/s^2 slew).

    Parameters
    ----------
    t : ndarray, shape (K,)
        Tick times [s].
    q : ndarray, shape (K, 4)
        Attitudes body -> ECI.
    omega_body : ndarray, shape (K, 3)
        Body rates [rad/s].
    tq : ndarray, shape (M,)
        Query times [s].
    k : ndarray of int, shape (M,), optional
        The tick interval of each query (default: searched).

    Returns
    -------
    ndarray, shape (M, 4)
        Attitudes body -> ECI.
    """
    if k is None:
        k = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 2)
    rot = Rotation.from_quat(q)
    h = (t[k + 1] - t[k])[:, None]
    x = ((tq - t[k])[:, None]) / h
    seg = (rot[k].inv() * rot[k + 1]).as_rotvec()
    phi = (x**3 - 2 * x**2 + x) * h * omega_body[k] + (-2 * x**3 + 3 * x**2) * seg \
        + (x**3 - x**2) * h * omega_body[k + 1]
    return (rot[k] * Rotation.from_rotvec(phi)).as_quat()


def read_stereo_bag(path):
    """What the stereo analysis reads from a bag (BagError, one line, when it is not a stereo run).

    Parameters
    ----------
    path : str
        The bag folder.

    Returns
    -------
    dict
        truth (sat_sim.bag.truth_arrays), program (the last /stereo/program message), timeline
        and provenance (decoded JSON); with wheels wheel_t, wheel_speed, wheel_applied and
        cmd_t, wheel_cmd (sat_sim.bag.joint_fields).
    """
    topics = ["/truth/odom", PROGRAM, TIMELINE, "/satsim/provenance", TRUTH_WHEELS, WHEEL_CMD]
    try:
        msgs = B.read_messages(path, topics)
    except BagError:
        raise
    except Exception as e:  # noqa: BLE001 - truncated or corrupt files raise many types
        raise BagError(f"{path}: unreadable bag ({type(e).__name__})") from None
    if not msgs[PROGRAM]:
        raise BagError(f"{path}: no {PROGRAM} message (not a stereo run)")
    if not msgs[TIMELINE] or not msgs["/satsim/provenance"]:
        raise BagError(f"{path}: no {TIMELINE} or /satsim/provenance message")
    if len(msgs["/truth/odom"]) < 2:
        raise BagError(f"{path}: no /truth/odom messages")
    d = {"truth": B.truth_arrays(path), "program": msgs[PROGRAM][-1][1],
         "timeline": json.loads(msgs[TIMELINE][-1][1].data),
         "provenance": json.loads(msgs["/satsim/provenance"][-1][1].data)}
    if msgs[TRUTH_WHEELS]:
        d["wheel_t"], d["wheel_speed"], d["wheel_applied"] = B.joint_fields(msgs[TRUTH_WHEELS])
    if msgs[WHEEL_CMD]:
        d["cmd_t"], _, d["wheel_cmd"] = B.joint_fields(msgs[WHEEL_CMD])
    return d


def _wheel_set(dyn):
    """(axes (3, n_w), spin inertia (n_w,), max torque, max momentum) or None (no wheels), from
    the recorded dynamics parameters (the plant's WheelSet; defaults for absent names)."""
    from sat_common.shared_parameters import SHARED
    from sat_dynamics.wheels import WheelSet
    p = SHARED.defaults()
    p.update({k: v for k, v in dyn.items() if k in SHARED})
    ws = WheelSet.from_parameters(p)
    if ws.n == 0:
        return None
    return ws.axes, ws.spin_inertia, float(np.min(ws.max_torque)), float(np.min(ws.max_momentum))


def _limit_report(name, peak, limit, hit):
    """One dict per quantity: per-wheel peaks, limit, margins, and whether/how far it was hit."""
    peak = np.asarray(peak, dtype=float)
    return {"quantity": name, "peak": peak.tolist(), "limit": limit,
            "margin": (1.0 - peak / limit).tolist(), "hit": bool(hit),
            "worst_wheel": int(np.argmax(peak)), "excess": float(peak.max() / limit - 1.0)}


def program_demand(program, truth, J, A, h0_body, n_rad_s, t_s):
    """What the program asks of the wheels (a priori, no external torque): per-wheel momentum
    and torque (M, n_w) at times t_s. Reference inertial rate w_r = w_ref + R_ref^T n Y0 (body
    axes), body momentum J w_r, the wheels hold the rest of the total momentum (inertial, fixed
    at its value at t_s[0], from h0_body and the reference attitude there); torque
    tau = J w_r' + w_r x (J w_r + A h), u = -A^+ tau, h = A^+ h_w (minimum norm).

    Parameters
    ----------
    program : sat_controller.wheel_control.AttitudeProgram
        The reference.
    truth : dict
        t_s (K,), r_eci (K, 3), q (K, 4) body -> ECI, omega (K, 3), v_body (K, 3) (sat_sim.bag.truth_arrays).
    J : ndarray, shape (3, 3)
        Inertia [kg m^2].
    A : ndarray, shape (3, n_w)
        Spin axes.
    h0_body : ndarray, shape (3,)
        Wheels' momentum in body axes at t_s[0] [N m s].
    n_rad_s : float
        Orbit rate [rad/s].
    t_s : ndarray, shape (M,)
        Times [s].

    Returns
    -------
    h : ndarray, shape (M, n_w)
        Per-wheel momentum [N m s].
    u : ndarray, shape (M, n_w)
        Per-wheel torque [N m].
    """
    r, v, _ = interpolate_truth(truth, t_s)
    from sat_dynamics.attitude import orbital_frame
    C_oe = orbital_frame(r, v)                                     # (M, 3, 3) ECI -> orbital
    refs = [program.at(t) for t in t_s]
    R_ob = Rotation.from_quat(np.array([x[0] for x in refs])).as_matrix()
    w_ref = np.array([x[1] for x in refs])
    R_eb = np.einsum("mji,mjk->mik", C_oe, R_ob)                  # body -> ECI
    y = np.array([0.0, 1.0, 0.0])
    w_r = w_ref + np.einsum("mji,j->mi", R_ob, y) * n_rad_s
    from sat_dynamics.wheels import wheel_demand
    H_eci = R_eb[0] @ (J @ w_r[0] + h0_body)
    h_w, tau = wheel_demand(R_eb, w_r, J, H_eci, t_s)              # wheels' momentum, body
    P = np.linalg.pinv(A)
    return h_w @ P.T, -tau @ P.T


def image_metrics(plan, t0, truth, raan_rad, miss_limit_m=MISS_LIMIT_M):
    """Per image: pointing error, boresight error and ground miss of every line from a truth
    time series (dict t_s, r_eci, q body->ECI, omega, v_body: /truth/odom or the in-process
    driver's record).

    Parameters
    ----------
    plan : stereo_planner.planner.StereoPlan
        The plan flown.
    t0 : float
        Sim time of the plan's t = 0 [s].
    truth : dict
        t_s (K,), r_eci (K, 3), q (K, 4) body -> ECI, omega (K, 3), v_body (K, 3) (sat_sim.bag.truth_arrays).
    raan_rad : float
        RAAN of the orbit [rad] (the planner's frame against ECI).
    miss_limit_m : float, optional
        Ground miss counted as within the limit [m].

    Returns
    -------
    images : list of dict
        Per image: covered, pointing/boresight error statistics [deg], miss statistics [m],
        lines off the Earth and within the limit.
    series : list of (ndarray, ndarray, ndarray)
        Per image (line times [s], pointing error [rad], miss [m]).
    covered : bool
        Both images inside the run.
    """
    from stereo_planner.attitude import body_quaternion
    from stereo_planner.verification import (great_circle_distance_m, ground_points_from_state,
                                             strip_line_centres)
    to_planner = _rz(-raan_rad)
    centres, _ = strip_line_centres(plan.task, plan.images[0].t_s.size, plan.options.centre_mode)

    def miss_of(im, t_lines, r, b_eci):
        hit = ground_points_from_state(plan.task, im.t_s, r @ to_planner.T, b_eci @ to_planner.T)
        return great_circle_distance_m(plan.task, hit, centres)
    return _line_metrics(plan, t0, truth, miss_limit_m, lambda im: body_quaternion(im.angles_rad),
                         miss_of)


def _line_metrics(plan, t0, truth, miss_limit_m, planned_q, miss_of, footprint_limit_m=None):
    """The per-image loop of `image_metrics` and `real_image_metrics`: truth at the line times
    (t0 + line times), pointing error against `planned_q(image)` (body -> orbital), ground miss
    `miss_of(image, line times, r_eci, truth boresight ECI)` [m] (non-finite: off the Earth),
    statistics; with `footprint_limit_m` also each image's footprint check."""
    images = []
    series = []
    covered = True
    for i, im in enumerate(plan.images):
        t_lines = t0 + im.t_s
        rep = {"image": i + 1, "t_start": float(t_lines[0]), "t_end": float(t_lines[-1]),
               "lines": int(t_lines.size)}
        if t_lines[-1] > truth["t_s"][-1] or t_lines[0] < truth["t_s"][0]:
            rep["covered"] = covered = False
            images.append(rep)
            continue
        r, v, q = interpolate_truth(truth, t_lines)
        err, bore = _pointing(attitude_to_orbital(q, r, v), planned_q(im))
        miss = miss_of(im, t_lines, r, Rotation.from_quat(q).apply([0.0, 0.0, -1.0]))
        fin = np.isfinite(miss)
        mf = miss[fin] if fin.any() else np.array([np.nan])
        rep.update(covered=True, pointing_error_deg=_stats_deg(err), boresight_error_deg=_stats_deg(bore),
                   miss_m={"max": float(mf.max()), "mean": float(mf.mean()),
                           "three_sigma": float(abs(mf.mean()) + 3 * mf.std()),
                           "worst_line": int(np.argmax(np.where(fin, miss, -1.0))) + 1},
                   lines_off_earth=int(np.sum(~fin)),
                   lines_within_limit=int(np.sum(miss <= miss_limit_m)))
        if footprint_limit_m is not None:
            worst = float(np.max(np.where(fin, miss, np.inf)))
            rep["footprint"] = {"limit_m": footprint_limit_m, "max_m": worst, "mean_m": float(mf.mean()),
                                "passed": bool(worst <= footprint_limit_m)}
        images.append(rep)
        series.append((t_lines, err, miss))
    return images, series, covered


def _pointing(q_bo, q_plan):
    """Principal angle truth vs plan and the angle between their body -z boresights (M,) [rad]."""
    err = (Rotation.from_quat(q_plan).inv() * Rotation.from_quat(q_bo)).magnitude()
    bz = np.array([0.0, 0.0, -1.0])
    b_true = Rotation.from_quat(q_bo).apply(bz)
    b_plan = Rotation.from_quat(q_plan).apply(bz)
    return err, np.arccos(np.clip(np.sum(b_true * b_plan, 1), -1.0, 1.0))


def real_image_metrics(plan, truth, miss_limit_m=MISS_LIMIT_M, footprint_limit_m=REAL_FOOTPRINT_LIMIT_M):
    """`image_metrics` of a real target's pair (`stereo_planner.real_planner.RealStereoPlan`,
    sim time = plan time after the epoch): at each planned line time the recorded TRUTH position
    (GCRS) and attitude (body -> GCRS) give the body -z boresight, cast onto the WGS-84 ellipsoid
    at the strip's height with the epoch's Earth rotation (`real_verification.ray_cast_gcrs`, the
    plan verification's ray cast); the miss is the distance to the plan's ground line centre
    (ITRS). Pointing error: truth attitude relative to the truth orbital frame (A-2) vs the plan's
    body -> orbital attitude of the line.

    Parameters
    ----------
    plan : RealStereoPlan
        The plan flown (with images).
    truth : dict
        t_s (K,), r_eci (K, 3) GCRS, q (K, 4) body -> GCRS, omega (K, 3), v_body (K, 3)
        (sat_sim.bag.truth_arrays).
    miss_limit_m : float, optional
        Ground miss counted as within the acquisition limit [m].
    footprint_limit_m : float, optional
        Footprint check: largest miss of any line [m].

    Returns
    -------
    images, series, covered
        As `image_metrics`; each image also has ``footprint`` {limit_m, max_m, mean_m, passed}.
    """
    from stereo_planner.real_verification import ray_cast_gcrs
    src = plan.ephemeris.source

    def miss_of(im, t_lines, r, b_gcrs):
        hit = ray_cast_gcrs(src.epoch, t_lines, r, b_gcrs, plan.strip.height_m, src.dut1_s)
        return np.linalg.norm(hit - im.ground_itrs_m, axis=-1)      # NaN: off the Earth
    return _line_metrics(plan, 0.0, truth, miss_limit_m, lambda im: im.q_body_to_orbital, miss_of,
                         footprint_limit_m)


def analyse_stereo_bag(path, miss_limit_m=MISS_LIMIT_M, out_dir=None, plots=False):
    """The stereo analysis of a bag (see the module docstring); returns a JSON-ready dict.
    With `plots`, writes stereo_miss.png (miss per line), stereo_pointing.png (pointing error
    over the images) and stereo_wheels.png (wheel momenta and torques against their limits) to
    `out_dir` (default: the folder holding the bag).

    Parameters
    ----------
    path : str
        The bag folder.
    miss_limit_m : float, optional
        Ground miss limit [m].
    out_dir : str, optional
        Folder of the plots.
    plots : bool, optional
        Write the plots.

    Returns
    -------
    dict
        The analysis (timeline, images, wheels, ...), JSON-ready.
    """
    d = read_stereo_bag(path)
    prov = d["provenance"].get("parameters", {})
    if "stereo_planner" not in prov:
        raise BagError(f"{path}: the provenance has no stereo_planner parameters")
    dyn = prov.get("dynamics", {})
    ctl = prov.get("controller", {})
    from stereo_planner.parameters import plan_from_parameters
    plan, _, t0 = plan_from_parameters(prov["stereo_planner"])
    tl = d["timeline"]
    out = {"bag": str(path), "miss_limit_m": miss_limit_m, "feasible": bool(tl.get("feasible")),
           "timeline": {k: tl.get(k) for k in ("t_n1", "t_k1", "t_n2", "t_k2", "slew_duration_s")}}
    if plan.timeline is None or not plan.feasibility.feasible:
        out.update(acquired=False, reason=f"plan infeasible: {plan.feasibility.reason}")
        return out
    ptl = plan.timeline
    for k in ("t_n1", "t_k1", "t_n2", "t_k2"):
        if tl.get(k) is None or abs(t0 + getattr(ptl, k + "_s") - tl[k]) > 1e-6:
            raise BagError(f"{path}: the recorded timeline does not match the recorded planner "
                           f"parameters ({k})")
    truth = d["truth"]
    real = prov["stereo_planner"].get("target_mode", "paper") == "real"
    if real:
        images, series, covered = real_image_metrics(plan, truth, miss_limit_m)
        out["target"] = plan.summary()["strip"]
    else:
        images, series, covered = image_metrics(plan, t0, truth, np.radians(dyn.get("orbit.raan_deg", 0.0)),
                                                miss_limit_m)
    out["images"] = images
    out["wheels"] = _wheel_report(d, dyn, ctl, truth, plan, t0)
    if plots:
        import os
        folder = out_dir or os.path.dirname(os.path.abspath(str(path)).rstrip(os.sep))
        out["plots"] = _plots(folder, series, d, dyn, miss_limit_m)
    if not covered:
        out.update(acquired=False, reason="the run ends before the images (or starts after them)")
    else:
        worst = max(images, key=lambda r: (r["lines_off_earth"], r["miss_m"]["max"]))
        ok = all(r["lines_within_limit"] == r["lines"] for r in images)
        out["acquired"] = bool(ok)
        out["reason"] = (f"every line within {miss_limit_m:.0f} m (max {worst['miss_m']['max']:.1f} m, "
                         f"image {worst['image']})" if ok else
                         f"image {worst['image']}: {worst['lines'] - worst['lines_within_limit']} lines "
                         f"miss by more than {miss_limit_m:.0f} m (max {worst['miss_m']['max']:.0f} m"
                         + (f"; {worst['lines_off_earth']} lines off the Earth)" if worst["lines_off_earth"] else ")"))
    if real and covered:
        fp = [im["footprint"] for im in images]
        out["footprint"] = {"limit_m": REAL_FOOTPRINT_LIMIT_M, "max_m": [f["max_m"] for f in fp],
                            "mean_m": [f["mean_m"] for f in fp], "passed": all(f["passed"] for f in fp)}
    hits = [x for x in (out["wheels"] or {}).get("limits", []) if x["hit"]]
    if hits:
        out["limits_hit"] = [f"{x['quantity']}: wheel {x['worst_wheel']} peak {max(x['peak']):.4g} vs "
                             f"limit {x['limit']:.4g} ({x['excess']:+.1%})" for x in hits]
    return out


def _wheel_report(d, dyn, ctl, truth, plan, t0):
    ws = _wheel_set(dyn)
    if ws is None:
        return None
    A, Is, u_max, h_max = ws
    rep = {"configuration": dyn.get("wheels.configuration"), "max_torque_Nm": u_max,
           "max_momentum_Nms": h_max, "limits": []}
    J = np.reshape(dyn.get("plant.inertia_kg_m2"), (3, 3)).astype(float)
    if "wheel_speed" in d:
        w = np.array([np.interp(d["wheel_t"], truth["t_s"], truth["omega"][:, j]) for j in range(3)]).T
        h = Is * (w @ A + d["wheel_speed"])
        h_peak = np.abs(h).max(0)
        rep["limits"].append(_limit_report("momentum [N m s]", h_peak, h_max, h_peak.max() >= 0.999 * h_max))
        u_peak = np.abs(d["wheel_applied"]).max(0)
        rep["limits"].append(_limit_report("applied torque [N m]", u_peak, u_max, False))
        rep["final_momentum_Nms"] = h[-1].tolist()
        h0_body = A @ np.array([np.interp(ptl_start(plan, ctl, t0), d["wheel_t"], h[:, j])
                                for j in range(A.shape[1])])
    else:
        h0_body = np.zeros(3)
    if "wheel_cmd" in d:
        c_peak = np.abs(d["wheel_cmd"]).max(0)
        rep["limits"].append(_limit_report("commanded torque [N m]", c_peak, u_max,
                                           c_peak.max() >= u_max * (1 - 1e-9)))
    # a priori: what the program (with the controller's lead-in / lead-out) asks of the wheels
    prog = AttitudeProgram.from_trajectory_msg(
        d["program"], lead_in_s=ctl.get("wheel_track.lead_in_s", 120.0),
        settle_s=ctl.get("wheel_track.settle_s", 60.0), lead_out_s=ctl.get("wheel_track.lead_out_s", 120.0))
    a, b = prog.span_s
    ts = np.arange(max(a, truth["t_s"][0]), min(b, truth["t_s"][-1]), 0.5)
    if ts.size > 4:
        r0 = truth["r_eci"][0]
        n = float(np.linalg.norm(np.cross(r0, quat_rotate(truth["q"][:1], truth["v_body"][:1]).reshape(3)))
                  / np.dot(r0, r0))
        hd, ud = program_demand(prog, truth, J, A, h0_body, n, ts)
        hp, up = np.abs(hd).max(0), np.abs(ud).max(0)
        rep["demand"] = {"momentum_peak_Nms": hp.tolist(), "torque_peak_Nm": up.tolist(),
                         "momentum_margin": (1 - hp / h_max).tolist(),
                         "torque_margin": (1 - up / u_max).tolist()}
        if hp.max() > h_max:
            rep["limits"].append(_limit_report("program momentum demand [N m s]", hp, h_max, True))
        if up.max() > u_max:
            rep["limits"].append(_limit_report("program torque demand [N m]", up, u_max, True))
    return rep


def ptl_start(plan, ctl, t0):
    """Sim time at which the controller leaves orbital hold for the program (its lead-in).

    Parameters
    ----------
    plan : stereo_planner.planner.StereoPlan
        The plan.
    ctl : dict
        The controller's parameters (wheel_track.settle_s, wheel_track.lead_in_s).
    t0 : float
        Sim time of the plan's t = 0 [s].

    Returns
    -------
    float
        Time [s].
    """
    return t0 + plan.timeline.t_n1_s - ctl.get("wheel_track.settle_s", 60.0) \
        - ctl.get("wheel_track.lead_in_s", 120.0)


def format_stereo_summary(s):
    """A few lines for the run summary and scripts/analyze_bag.py.

    Parameters
    ----------
    s : dict
        An analysis of `analyse_stereo_bag`.

    Returns
    -------
    str
        The lines.
    """
    lines = []
    tl = s.get("timeline", {})
    if tl.get("t_n1") is not None:
        lines.append(f"  stereo pair: image 1 {tl['t_n1']:.1f}-{tl['t_k1']:.1f} s, retarget "
                     f"{tl['slew_duration_s']:.1f} s, image 2 {tl['t_n2']:.1f}-{tl['t_k2']:.1f} s")
    for im in s.get("images", []):
        if not im.get("covered"):
            lines.append(f"  image {im['image']}: not covered by the run")
            continue
        pe, be, mi = im["pointing_error_deg"], im["boresight_error_deg"], im["miss_m"]
        off = f", boresight off the Earth on {im['lines_off_earth']} lines" if im.get("lines_off_earth") else ""
        lines.append(f"  image {im['image']}: pointing error max {pe['max']:.4f} deg, mean {pe['mean']:.4f}, "
                     f"3-sigma {pe['three_sigma']:.4f} (boresight max {be['max']:.4f} deg); line miss "
                     f"max {mi['max']:.1f} m, mean {mi['mean']:.1f} m (line {mi['worst_line']}){off}")
    w = s.get("wheels")
    if w:
        for x in w["limits"]:
            lines.append(f"  wheels {x['quantity']}: peak {max(x['peak']):.4g} (wheel {x['worst_wheel']}) "
                         f"limit {x['limit']:.4g}, margin {min(x['margin']):+.0%}{'  LIMIT HIT' if x['hit'] else ''}")
        if "demand" in w:
            dm = w["demand"]
            lines.append(f"  program demand per wheel: momentum {max(dm['momentum_peak_Nms']):.4g} N m s "
                         f"(margin {min(dm['momentum_margin']):+.0%}), torque {max(dm['torque_peak_Nm']):.4g} N m "
                         f"(margin {min(dm['torque_margin']):+.0%})")
    for x in s.get("limits_hit", []):
        lines.append(f"  limit hit: {x}")
    fp = s.get("footprint")
    if fp:
        t = s.get("target", {})
        lines.append(f"  real target {t.get('name', '')} ({t.get('latitude_deg', 0):.4f}, "
                     f"{t.get('longitude_deg', 0):.4f} deg, azimuth {t.get('azimuth_deg', 0):.1f} deg, "
                     f"{t.get('length_m', 0) / 1e3:.1f} km): footprint on WGS-84 max miss "
                     + ", ".join(f"image {i + 1} {m:.1f} m (mean {a:.1f})"
                                 for i, (m, a) in enumerate(zip(fp["max_m"], fp["mean_m"])))
                     + f" vs {fp['limit_m']:.0f} m: {'PASSED' if fp['passed'] else 'FAILED'}")
    lines.append(f"  stereo pair {'ACQUIRED' if s.get('acquired') else 'NOT ACQUIRED'} "
                 f"(criterion: every line's miss <= {s['miss_limit_m']:.0f} m): {s.get('reason', '')}")
    return "\n".join(lines)


def _plots(folder, series, d, dyn, miss_limit_m):
    import os
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(folder, exist_ok=True)
    files = []

    def save(fig, name):
        f = os.path.join(folder, name)
        fig.tight_layout()
        fig.savefig(f, dpi=90)
        plt.close(fig)
        files.append(f)
    if series:
        fig, ax = plt.subplots(figsize=(9, 3.5))
        for i, (_, _, miss) in enumerate(series):
            ax.semilogy(np.arange(1, miss.size + 1), np.maximum(miss, 1e-3), lw=0.7, label=f"image {i + 1}")
        ax.axhline(miss_limit_m, color="k", ls="--", lw=0.6)
        ax.set_xlabel("line")
        ax.set_ylabel("ground miss [m]")
        ax.legend(loc="upper right")
        save(fig, "stereo_miss.png")
        fig, ax = plt.subplots(figsize=(9, 3.5))
        for i, (t, err, _) in enumerate(series):
            ax.semilogy(t, np.maximum(np.degrees(err), 1e-7), lw=0.7, label=f"image {i + 1}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("pointing error [deg]")
        ax.legend(loc="upper right")
        save(fig, "stereo_pointing.png")
    ws = _wheel_set(dyn)
    if ws is not None and "wheel_speed" in d:
        A, Is, u_max, h_max = ws
        truth = d["truth"]
        w = np.array([np.interp(d["wheel_t"], truth["t_s"], truth["omega"][:, j]) for j in range(3)]).T
        h = Is * (w @ A + d["wheel_speed"])
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
        for j in range(h.shape[1]):
            a1.plot(d["wheel_t"], h[:, j], lw=0.7, label=f"wheel_{j}")
            a2.plot(d["wheel_t"], d["wheel_applied"][:, j], lw=0.7)
        for ax, lim in ((a1, h_max), (a2, u_max)):
            ax.axhline(lim, color="k", ls="--", lw=0.6)
            ax.axhline(-lim, color="k", ls="--", lw=0.6)
        a1.set_ylabel("momentum [N m s]")
        a2.set_ylabel("applied torque [N m]")
        a2.set_xlabel("t [s]")
        a1.legend(loc="upper right")
        save(fig, "stereo_wheels.png")
    return files
