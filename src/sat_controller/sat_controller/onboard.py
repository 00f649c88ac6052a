"""What the spacecraft itself knows of its orbit and of the geomagnetic field (on-board models).

The controller predicts the field along the orbit from these functions only, never from the
truth `Plant` or its trajectory table (issue 14 item 8: what runs on board is what a real
satellite carries; the truth runs the full models). Two choices, controller parameters:

- `onboard.orbit_model`
    - `elements` (default): the scenario's mean circular-orbit elements [A, eq. (10), A-9]
      (sat_dynamics.analytic_models.orbit_elements through
      sat_dynamics.trajectory.circular_orbit_provider), the papers' on-board orbit;
    - `tle`: SGP4 of an on-board TLE (`onboard.tle_line1/2`; empty: the scenario's truth TLE
      `orbit.tle_line1/2`), TEME converted to the GCRS (sat_dynamics.orbits.tle_state_gcrs).
- `onboard.field_model`
    - `dipole` (default): the scenario's analytic dipole (`field.model` paper_dipole,
      igrf2020_dipole or frozen_eci; a scenario whose truth field is not one of these gets the
      IGRF-2020 tilted dipole rotating from the GMST of the epoch), the papers' on-board field;
    - `igrf14` / `wmm2025`: the spherical-harmonic main field to `onboard.field_degree`
      (0: the model's full degree, 13 / 12), evaluated at the Earth-fixed position
      r_itrs = C(t) r_gcrs of the epoch-correct Earth rotation (Epoch.gcrs_to_itrs, DUT1
      `earth.dut1_s` if the scenario has it) at the UTC decimal year of each time, rotated back
      B_gcrs = C(t)^T B_itrs. With `earth.rotation: false` C = I (the Earth-fixed axes stay the
      inertial axes, as the truth does then).

Pure functions of the parameters (one run's: its `epoch_utc` is its t = 0) and of the time t_s
[s after the epoch]. The defaults are the arithmetic of before item 8, bit for bit.
"""
import math

import numpy as np

from sat_dynamics.analytic_models import mean_motion_rad_s
from sat_dynamics.attitude import orbital_frame
from sat_dynamics.constants import EARTH_ROTATION_RAD_S
from sat_dynamics.geomagnetic import field_earth_fixed_T
from sat_dynamics.orbits import Tle, check_tle_epoch, tle_state_gcrs
from sat_dynamics.timescales import Epoch
from sat_dynamics.trajectory import circular_orbit_provider, dipole_field_provider, epoch_offset_s

ORBIT_MODELS = ("elements", "tle")
FIELD_MODELS = ("dipole", "igrf14", "wmm2025")
DIPOLE_FIELD_MODELS = ("paper_dipole", "igrf2020_dipole", "frozen_eci")


def _epoch(p):
    return Epoch.from_iso(p["epoch_utc"])


def carried_tle(p, prefix="onboard", selector="onboard.orbit_model: tle"):
    """A TLE the spacecraft carries: `<prefix>.tle_line1/2`, or when both are empty the
    scenario's truth TLE `orbit.tle_line1/2` (the controller's `onboard.*`, the sensors'
    `orbit_knowledge.*`). Raises ValueError (one line) when there is none or it does not parse
    (sat_dynamics.orbits.Tle.parse names the problem).

    Parameters
    ----------
    p : dict
        Resolved parameters.
    prefix : str, optional
        Parameter prefix of the carried TLE ("onboard", "orbit_knowledge").
    selector : str, optional
        The setting that needs the TLE, named in the error.

    Returns
    -------
    sat_dynamics.orbits.Tle
        The parsed TLE.
    """
    l1, l2 = p.get(f"{prefix}.tle_line1", ""), p.get(f"{prefix}.tle_line2", "")
    where = f"{prefix}.tle_line1/2"
    if not (l1 or l2):
        l1, l2 = p.get("orbit.tle_line1", ""), p.get("orbit.tle_line2", "")
        where = f"orbit.tle_line1/2 (the truth TLE; {prefix}.tle_line1/2 are empty)"
        if not (l1 or l2):
            raise ValueError(f"{selector} needs an on-board TLE: set {prefix}.tle_line1/2, or a "
                             "scenario with orbit.tle_line1/2")
    try:
        return Tle.parse(l1, l2)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def onboard_tle(p):
    """The controller's on-board TLE (`onboard.tle_line1/2`, else `orbit.tle_line1/2`).

    Parameters
    ----------
    p : dict
        Resolved controller parameters (onboard.*, epoch_utc, earth.*, orbit.*, field.*).

    Returns
    -------
    sat_dynamics.orbits.Tle
        The parsed TLE (ValueError as `carried_tle`).
    """
    return carried_tle(p)


def predicted_orbit_eci(p, t_s):
    """On-board orbit: inertial position [m] and velocity [m/s] (M, 3) at times t_s (M,) [s
    after the epoch]. `elements`: the nominal circular orbit of the scenario's mean elements
    (sat_dynamics.trajectory.circular_orbit_provider, argument of latitude u0 + n t); `tle`:
    SGP4 of the on-board TLE in the GCRS.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (onboard.*, epoch_utc, earth.*, orbit.*, field.*).
    t_s : array_like, shape (M,)
        Times [s after the epoch].

    Returns
    -------
    r_m, v_m_s : ndarray, shape (M, 3)
        Position [m] and velocity [m/s].
    """
    t = np.asarray(t_s, dtype=float)
    if p.get("onboard.orbit_model", "elements") == "tle":
        return tle_state_gcrs(onboard_tle(p), _epoch(p), t, p.get("earth.dut1_s", 0.0))
    return circular_orbit_provider(p, p["epoch_utc"], t)


def _dipole_parameters(p):
    """p itself when its field.model is an analytic dipole; else the IGRF-2020 tilted dipole
    with the Earth angle at the epoch = GMST of the epoch (erfa.gmst06)."""
    if p["field.model"] in DIPOLE_FIELD_MODELS:
        return p
    gmst_deg = math.degrees(float(_epoch(p).gmst_rad(0.0, p.get("earth.dut1_s", 0.0))))
    return dict(p, **{"field.model": "igrf2020_dipole", "earth.rotation_angle_at_epoch_deg": gmst_deg})


def field_degree(p):
    """`onboard.field_degree`, None (the model's full degree) when 0.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (onboard.*, epoch_utc, earth.*, orbit.*, field.*).

    Returns
    -------
    int or None
        The truncation degree.
    """
    d = int(p.get("onboard.field_degree", 0))
    return None if d == 0 else d


def gcrs_to_earth_fixed(p, t_s):
    """The on-board GCRS -> Earth-fixed rotation (M, 3, 3) at t_s (M,): Epoch.gcrs_to_itrs, or
    the identity with `earth.rotation: false`.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (onboard.*, epoch_utc, earth.*, orbit.*, field.*).
    t_s : array_like, shape (M,)
        Times [s after the epoch].

    Returns
    -------
    ndarray, shape (M, 3, 3)
        r_ef = C r_gcrs.
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    if not p["earth.rotation"]:
        return np.broadcast_to(np.eye(3), (len(t), 3, 3))
    return _epoch(p).gcrs_to_itrs(t, p.get("earth.dut1_s", 0.0))


def predicted_field_eci(p, t_s, r_eci_m):
    """On-board field model [T] (M, 3) in inertial axes at positions r_eci_m (M, 3) and times
    t_s (M,). `dipole`: the scenario's dipole (`field.model`) rotated with the Earth from the
    epoch's rotation angle (sat_dynamics.trajectory.dipole_field_provider); `igrf14` /
    `wmm2025`: the main field at the Earth-fixed position
    (sat_dynamics.geomagnetic.field_earth_fixed_T) rotated back to the inertial axes.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (onboard.*, epoch_utc, earth.*, orbit.*, field.*).
    t_s : array_like, shape (M,)
        Times [s after the epoch].
    r_eci_m : array_like, shape (M, 3)
        Positions [m], inertial axes.

    Returns
    -------
    ndarray, shape (M, 3)
        Field [T], inertial axes.
    """
    t = np.asarray(t_s, dtype=float)
    model = p.get("onboard.field_model", "dipole")
    if model != "dipole":
        c2t = gcrs_to_earth_fixed(p, t)
        r = np.reshape(np.asarray(r_eci_m, dtype=float), (-1, 3))
        r_ef = np.einsum("mij,mj->mi", c2t, r)
        years = _epoch(p).decimal_year(np.atleast_1d(t))
        b_ef = field_earth_fixed_T(r_ef, years, model, field_degree(p))
        return np.einsum("mji,mj->mi", c2t, np.reshape(b_ef, (-1, 3)))
    q = _dipole_parameters(p)
    return dipole_field_provider(q, q["epoch_utc"], t, r_eci_m)


def predicted_field_orbital(p, t_s):
    """The on-board prediction of the field in orbital axes [T] (M, 3) along the on-board orbit
    at times t_s (M,), from the on-board orbit and field models (what the spacecraft knows
    before flight): the time-varying LQR design and the model-preview feed-forward follow it.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (onboard.*, epoch_utc, earth.*, orbit.*, field.*).
    t_s : array_like, shape (M,)
        Times [s after the epoch].

    Returns
    -------
    ndarray, shape (M, 3)
        Field [T] in orbital axes (A-2).
    """
    r, v = predicted_orbit_eci(p, t_s)
    return np.einsum("nij,nj->ni", orbital_frame(r, v), predicted_field_eci(p, t_s, r))


def parameters_at_epoch(p, epoch_utc):
    """One run's parameters when its t = 0 is `epoch_utc` instead of the scenario's epoch: the
    epoch replaced, and the papers' analytic models (the mean elements' argument of latitude,
    the typed Earth rotation angle) advanced by the offset, as the truth's analytic providers do
    (sat_dynamics.trajectory.epoch_offset_s): what the spacecraft is told at its own epoch.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (onboard.*, epoch_utc, earth.*, orbit.*, field.*).
    epoch_utc : str
        The run's epoch (ISO 8601 UTC).

    Returns
    -------
    dict
        The run's parameters.
    """
    dt = epoch_offset_s(p, epoch_utc)
    q = dict(p, epoch_utc=str(epoch_utc))
    q["orbit.argument_of_latitude_deg"] = (p["orbit.argument_of_latitude_deg"]
                                           + math.degrees(mean_motion_rad_s(p) * dt)) % 360.0
    if p["earth.rotation"]:
        q["earth.rotation_angle_at_epoch_deg"] = (p["earth.rotation_angle_at_epoch_deg"]
                                                  + math.degrees(EARTH_ROTATION_RAD_S * dt)) % 360.0
    return q


def check_onboard_parameters(p):
    """Cross-parameter checks of the on-board models; an error text or None (exit 2 at the
    node/script edge). Builds the on-board TLE and evaluates the field once at the epoch, so an
    unparsable TLE, a TLE far from the epoch or an epoch outside the field model's validity is
    reported before the run; a model-preview option set without the model preview
    (hold.model_preview_torques, hold.model_preview_before_fit) is refused, not ignored.

    Parameters
    ----------
    p : dict
        The controller's resolved parameters.

    Returns
    -------
    str or None
        One line naming the problem, or None.
    """
    feed_forward = p.get("hold.feed_forward", "instantaneous")
    for name, default in (("hold.model_preview_torques", "cannonball"),
                          ("hold.model_preview_before_fit", "instantaneous")):
        if p.get(name, default) != default and feed_forward != "model_preview":
            return (f"{name}: {p[name]} is an option of the model preview and would be ignored: "
                    f"it needs hold.feed_forward: model_preview (got {feed_forward})")
    try:
        if p.get("onboard.orbit_model", "elements") == "tle":
            check_tle_epoch(onboard_tle(p), _epoch(p))
        if p.get("onboard.field_model", "dipole") != "dipole":
            predicted_field_orbital(p, np.zeros(1))
    except ValueError as exc:
        return f"on-board model: {exc}"
    return None
