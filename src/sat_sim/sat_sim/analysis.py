"""Offline analysis of a run from its bag alone (issue 4): attitude of the body relative to the
orbital frame from /truth/odom (Z0 along r, Y0 along r x v, X0 = Y0 x Z0; A-2), roll/pitch/yaw
(pitch about Y0, then roll, then yaw; A-3) and rates relative to the orbital frame (A-1),
detumbling and acquisition times, the steady-state window (A-13: from 250 min to the end),
per-axis max, mean, std and 3-sigma (|mean| + 3 std, A-12) of angle and rate errors, and the
requirement R1-R3 [A, sec. 2] pass/fail with margins.

API: `analyse_bag(bag) -> dict`, `format_summary(dict) -> str`, `write_report(dict, folder)`.
Any rosbag2 MCAP bag with /truth/odom works; the other topics (dipole, torques, mode) are used
when present. Errors are `BagError` with a one-line message.
"""
import json
import os

import numpy as np

from sat_dynamics.attitude import attitude_to_orbital, pitch_roll_yaw, quat_rotate, relative_rate_body

from sat_common.requirement import REQUIREMENT

from .bag import BagError, _stamp, read_messages, strings
AXES = ("roll", "pitch", "yaw")
TORQUES = ("/environment/torque/gravity_gradient", "/environment/torque/body_magnetism",
           "/environment/torque/aerodynamic", "/environment/torque/solar_pressure")


def attitude_errors(r_eci, q_body_to_eci, omega_body, v_body):
    """Attitude errors of a truth time series against the orbital frame (A-2).

    Parameters
    ----------
    r_eci : ndarray, shape (K, 3)
        Position [m].
    q_body_to_eci : ndarray, shape (K, 4)
        Attitude body -> ECI.
    omega_body : ndarray, shape (K, 3)
        Body rate [rad/s].
    v_body : ndarray, shape (K, 3)
        Orbital velocity in body axes [m/s].

    Returns
    -------
    angles_deg : ndarray, shape (K, 3)
        Roll, pitch, yaw [deg].
    rates_deg_s : ndarray, shape (K, 3)
        Rate relative to the orbital frame, body axes [deg/s].
    """
    v_eci = quat_rotate(q_body_to_eci, v_body).reshape(-1, 3)
    q_bo = attitude_to_orbital(q_body_to_eci, r_eci, v_eci)
    pry = np.degrees(pitch_roll_yaw(q_bo))
    angles = pry[:, [1, 0, 2]]
    rates = np.degrees(relative_rate_body(omega_body, q_body_to_eci, r_eci, v_eci))
    return angles, rates


def time_for_good(t, ok):
    """First time from which `ok` holds to the end (None if it does not hold at the end).

    Parameters
    ----------
    t : ndarray, shape (K,)
        Times [s].
    ok : ndarray of bool, shape (K,)
        The condition at each time.

    Returns
    -------
    float or None
        Time [s].
    """
    bad = np.nonzero(~ok)[0]
    if len(bad) == 0:
        return float(t[0])
    if bad[-1] == len(ok) - 1:
        return None
    return float(t[bad[-1] + 1])


def _stats(x):
    mean = x.mean(0)
    std = x.std(0)
    return {"max_abs": np.abs(x).max(0).tolist(), "mean": mean.tolist(), "std": std.tolist(),
            "three_sigma": (np.abs(mean) + 3 * std).tolist()}


def evaluate(t_s, angles_deg, rates_deg_s, omega_deg_s, req=REQUIREMENT, window_start_s=None):
    """Requirement evaluation of one run from its time series (see module docstring).

    Parameters
    ----------
    t_s : array_like, shape (K,)
        Times [s].
    angles_deg : ndarray, shape (K, 3)
        Roll, pitch, yaw [deg].
    rates_deg_s : ndarray, shape (K, 3)
        Rates relative to the orbital frame [deg/s].
    omega_deg_s : ndarray, shape (K, 3)
        Inertial body rate [deg/s] (detumbling).
    req : Mapping, optional
        The requirement (sat_common.requirement.REQUIREMENT: angle_deg, rate_deg_s,
        detumble_rate_deg_s, acquisition_s).
    window_start_s : float, optional
        Start of the steady-state window [s] (default: req["acquisition_s"]).

    Returns
    -------
    dict
        detumble_time_s, acquisition_time_s, duration_s, window, requirement, angle_deg and
        rate_deg_s statistics, margins, passed, reason.
    """
    t = np.asarray(t_s, dtype=float)
    ok = np.all(np.abs(angles_deg) <= req["angle_deg"], 1) & np.all(np.abs(rates_deg_s) <= req["rate_deg_s"], 1)
    t_det = time_for_good(t, np.linalg.norm(omega_deg_s, axis=1) < req["detumble_rate_deg_s"])
    t_acq = time_for_good(t, ok)
    w0 = req["acquisition_s"] if window_start_s is None else window_start_s
    win = t >= w0
    out = {"detumble_time_s": t_det, "acquisition_time_s": t_acq, "duration_s": float(t[-1] - t[0]),
           "window": [float(w0), float(t[-1])], "requirement": dict(req)}
    if not win.any():
        out.update(passed=False, reason=f"run ends before the steady-state window ({w0:.0f} s)")
        return out
    a, r = angles_deg[win], rates_deg_s[win]
    out["angle_deg"] = _stats(a)
    out["rate_deg_s"] = _stats(r)
    amax, rmax = np.abs(a).max(0), np.abs(r).max(0)
    out["margin_angle"] = (1 - amax / req["angle_deg"]).tolist()
    out["margin_rate"] = (1 - rmax / req["rate_deg_s"]).tolist()
    acq_ok = t_acq is not None and t_acq <= req["acquisition_s"]
    hold_ok = bool(np.all(amax <= req["angle_deg"]) and np.all(rmax <= req["rate_deg_s"]))
    out["passed"] = bool(acq_ok and hold_ok)
    out["reason"] = "pass" if out["passed"] else (
        "not acquired within the limit" if not acq_ok else "hold error beyond the limit")
    return out


def read_bag(path):
    """Arrays of the topics the analysis uses. Raises BagError (one line) on a bad bag.

    Parameters
    ----------
    path : str
        The bag folder.

    Returns
    -------
    dict
        t_s (K,), r_eci, q, omega, v_body of /truth/odom; optionally dipole and the torque
        topics as (t_s, (M, 3)) pairs, and mode (list of str).
    """
    topics = ["/truth/odom", "/actuators/dipole_cmd", "/controller/mode"] + list(TORQUES)
    try:
        msgs = read_messages(path, topics)
    except BagError:
        raise
    except Exception as e:  # noqa: BLE001 - truncated or corrupt files raise many types
        raise BagError(f"{path}: unreadable bag ({type(e).__name__})") from None
    odom = msgs["/truth/odom"]
    if len(odom) < 2:
        raise BagError(f"{path}: no /truth/odom messages (not a satsim run bag?)")
    try:
        d = {"t_s": np.array([_stamp(m) for _, m in odom]) / 1e9,
             "r_eci": np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z] for _, m in odom]),
             "q": np.array([[m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z,
                             m.pose.pose.orientation.w] for _, m in odom]),
             "omega": np.array([[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z] for _, m in odom]),
             "v_body": np.array([[m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z] for _, m in odom])}
    except AttributeError:
        raise BagError(f"{path}: /truth/odom is not nav_msgs/msg/Odometry") from None
    if "/actuators/dipole_cmd" in msgs and msgs["/actuators/dipole_cmd"]:
        dm = msgs["/actuators/dipole_cmd"]
        d["dipole"] = (np.array([_stamp(m) for _, m in dm]) / 1e9,
                       np.array([[m.vector.x, m.vector.y, m.vector.z] for _, m in dm]))
    for tp in TORQUES:
        if msgs.get(tp):
            d[tp] = (np.array([_stamp(m) for _, m in msgs[tp]]) / 1e9,
                     np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for _, m in msgs[tp]]))
    if msgs.get("/controller/mode"):
        d["mode"] = [m.data for _, m in msgs["/controller/mode"]]
    return d


def analyse_bag(bag_path, out_dir=None, plots=True, req=REQUIREMENT):
    """Analyse one bag; write analysis.json, analysis.md, analysis.html and PNG
    plots to `out_dir` (default:
    the folder that holds the bag, i.e. the run folder).

    Parameters
    ----------
    bag_path : str
        The bag folder.
    out_dir : str, optional
        Where the report goes.
    plots : bool, optional
        Write the PNG plots.
    req : Mapping, optional
        The requirement (`evaluate`).

    Returns
    -------
    dict
        The summary (`evaluate` plus bag, mode_changes, final_mode, outputs).
    """
    bag_path = os.path.abspath(bag_path)
    d = read_bag(bag_path)
    angles, rates = attitude_errors(d["r_eci"], d["q"], d["omega"], d["v_body"])
    s = evaluate(d["t_s"], angles, rates, np.degrees(d["omega"]), req)
    s["bag"] = bag_path
    if "mode" in d:
        modes = d["mode"]
        s["mode_changes"] = [(i, modes[i]) for i in range(len(modes)) if i == 0 or modes[i] != modes[i - 1]]
        s["final_mode"] = modes[-1]
    out_dir = out_dir or os.path.dirname(bag_path.rstrip(os.sep))
    d["label"] = run_label(bag_path)
    s["outputs"] = write_report(s, out_dir, d, angles, rates, plots)
    return s


def run_label(bag_path):
    """'scenario default, seed 7' from the bag's recorded provenance ('' without one): the
    plots' titles say which run they show.

    Parameters
    ----------
    bag_path : str
        The run's bag folder.

    Returns
    -------
    str
        The label, or '' when the bag has no readable provenance.
    """
    try:
        prov = strings(bag_path, "/satsim/provenance")
    except Exception:  # noqa: BLE001 - a bag without (readable) provenance still gets its plots
        return ""
    if not prov or not isinstance(prov[0], dict):
        return ""
    return f"scenario {prov[0].get('scenario', '?')}, seed {prov[0].get('seed', '?')}"


def modes_in_order(modes):
    """The distinct controller modes in the order the run first entered them (detumble,
    acquire, hold; align or the wheel modes where the controller has them).

    Parameters
    ----------
    modes : iterable of str
        The controller mode of every sample, in time order.

    Returns
    -------
    list of str
        Each mode once, in the order of its first sample.
    """
    return list(dict.fromkeys(modes))


def format_summary(s):
    """A few lines for the run summary.

    Parameters
    ----------
    s : dict
        A summary of `evaluate` / `analyse_bag`.

    Returns
    -------
    str
        The lines.
    """
    def tm(x):
        return "never" if x is None else f"{x:.0f} s ({x / 60:.1f} min)"
    lines = [f"  detumbling (|omega| < {s['requirement']['detumble_rate_deg_s']} deg/s for good): {tm(s['detumble_time_s'])}",
             f"  acquisition (all angles <= {s['requirement']['angle_deg']} deg, rates <= "
             f"{s['requirement']['rate_deg_s']} deg/s for good): {tm(s['acquisition_time_s'])}"]
    if "angle_deg" in s:
        a, r = s["angle_deg"], s["rate_deg_s"]
        lines.append("  steady state from {:.0f} s: max |roll, pitch, yaw| = {} deg, 3-sigma = {} deg".format(
            s["window"][0], ", ".join(f"{x:.3f}" for x in a["max_abs"]), ", ".join(f"{x:.3f}" for x in a["three_sigma"])))
        lines.append("  max |rate rel. orbital| = {} deg/s, 3-sigma = {} deg/s".format(
            ", ".join(f"{x:.5f}" for x in r["max_abs"]), ", ".join(f"{x:.5f}" for x in r["three_sigma"])))
        lines.append("  margins: angle {}, rate {}".format(
            ", ".join(f"{x:+.0%}" for x in s["margin_angle"]), ", ".join(f"{x:+.0%}" for x in s["margin_rate"])))
    lines.append(f"  requirement R1-R3: {'PASS' if s['passed'] else 'FAIL'} ({s['reason']})")
    return "\n".join(lines)


def write_report(s, out_dir, d=None, angles=None, rates=None, plots=True):
    """Write analysis.json, analysis.md and (with the time series) the PNG plots.

    Parameters
    ----------
    s : dict
        The summary.
    out_dir : str
        Output folder (created).
    d : dict, optional
        The bag's arrays (`read_bag`), for the plots.
    angles, rates : ndarray, shape (K, 3), optional
        The attitude errors [deg, deg/s] (`attitude_errors`).
    plots : bool, optional
        Write the plots.

    Returns
    -------
    dict
        {kind: path} of the files written.
    """
    os.makedirs(out_dir, exist_ok=True)
    out = {"json": os.path.join(out_dir, "analysis.json"), "markdown": os.path.join(out_dir, "analysis.md")}
    with open(out["json"], "w", encoding="utf-8") as f:
        json.dump({k: v for k, v in s.items() if k != "outputs"}, f, indent=1)
    md = ["# Attitude analysis", "", f"bag: `{s.get('bag', '')}`", "", "```", format_summary(s), "```", ""]
    if "angle_deg" in s:
        md += ["| quantity | axis | max abs | mean | std | 3-sigma | limit | margin |", "|---|---|---|---|---|---|---|---|"]
        for key, lim, marg in (("angle_deg", s["requirement"]["angle_deg"], s["margin_angle"]),
                               ("rate_deg_s", s["requirement"]["rate_deg_s"], s["margin_rate"])):
            st = s[key]
            for i, ax in enumerate(AXES):
                md.append(f"| {key} | {ax} | {st['max_abs'][i]:.4g} | {st['mean'][i]:.4g} | {st['std'][i]:.4g} | "
                          f"{st['three_sigma'][i]:.4g} | {lim} | {marg[i]:+.0%} |")
    with open(out["markdown"], "w", encoding="utf-8") as f:
        f.write("\n".join(md) + "\n")
    if plots and d is not None:
        out["plots"] = _plots(out_dir, d, angles, rates, s)
    from .run_report import write_run_html
    out["html"] = write_run_html(s, out_dir, out.get("plots", ()))
    return out


def _plots(out_dir, d, angles, rates, s):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = d["t_s"] / 60.0
    files = []

    label = d.get("label", "")

    def save(fig, name):
        p = os.path.join(out_dir, name)
        if label:
            fig.axes[0].set_title(f"{fig.axes[0].get_title()} ({label})" if fig.axes[0].get_title() else label,
                                  fontsize=9)
        fig.tight_layout()
        fig.savefig(p, dpi=90)
        plt.close(fig)
        files.append(p)

    for name, y, unit, lim in (("angles", angles, "deg", s["requirement"]["angle_deg"]),
                               ("rates", rates, "deg/s", s["requirement"]["rate_deg_s"])):
        fig, ax = plt.subplots(figsize=(9, 4))
        for i, a in enumerate(AXES):
            ax.plot(t, y[:, i], lw=0.7, label=a)
        ax.axhline(lim, color="k", ls="--", lw=0.6)
        ax.axhline(-lim, color="k", ls="--", lw=0.6)
        ax.axvline(s["requirement"]["acquisition_s"] / 60, color="r", ls=":", lw=0.8)
        ax.set_ylim(-8 * lim, 8 * lim)
        ax.set_xlabel("t [min]")
        ax.set_ylabel(f"{name} rel. orbital [{unit}]")
        ax.legend(loc="upper right")
        save(fig, f"analysis_{name}.png")
    if "dipole" in d:
        fig, ax = plt.subplots(figsize=(9, 3.5))
        td, m = d["dipole"]
        for i, a in enumerate("xyz"):
            ax.plot(td / 60, m[:, i], lw=0.5, label=f"m_{a}")
        ax.set_xlabel("t [min]")
        ax.set_ylabel("dipole [A m^2]")
        ax.legend(loc="upper right")
        save(fig, "analysis_dipole.png")
    tq = [tp for tp in TORQUES if tp in d]
    if tq:
        fig, ax = plt.subplots(figsize=(9, 3.5))
        for tp in tq:
            tt, v = d[tp]
            n = np.linalg.norm(v, axis=1)
            # a zero torque (the solar pressure in eclipse) has no place on a log axis: a gap
            ax.semilogy(tt / 60, np.where(n > 0, n, np.nan), lw=0.5, label=tp.rsplit("/", 1)[-1])
        ax.set_xlabel("t [min]")
        ax.set_ylabel("|torque| [N m]")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)   # beside the curves
        save(fig, "analysis_torques.png")
    if "mode" in d:
        names = modes_in_order(d["mode"])
        fig, ax = plt.subplots(figsize=(9, 2.5))
        ax.step(d["dipole"][0] / 60 if "dipole" in d and len(d["dipole"][0]) == len(d["mode"]) else np.arange(len(d["mode"])) / 60,
                [names.index(m) for m in d["mode"]], where="post")
        ax.set_yticks(range(len(names)), names)
        ax.set_xlabel("t [min]")
        save(fig, "analysis_mode.png")
    return files
