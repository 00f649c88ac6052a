"""The real-world trajectory providers (issue 14): SGP4 and numerically propagated orbits, IGRF-14 /
WMM-2025 along the orbit, the ERFA Sun, the conical shadow and NRLMSIS, registered with
`sat_dynamics.trajectory.register_provider` (this module is imported at the end of trajectory.py,
so the registration always happens where tables are built).

Frames and time (docs/environment_models.md, "The real-world scenario"):

* inertial frame: the GCRS; Earth-fixed frame: the ITRS (polar motion zero), C(t) =
  `Epoch.gcrs_to_itrs(t_s, earth.dut1_s)`, r_itrs = C r_gcrs;
* `earth.rotation: false` defines ITRS = GCRS for the whole run (C = identity: the field is the
  model's Earth-fixed field evaluated at the inertial position and left in those axes, the
  geodetic coordinates of NRLMSIS are those of the inertial position), so runs can be compared
  with simulators that do not rotate the Earth;
* every time is `t_s` SI seconds after the run's epoch (`timescales.Epoch`): TT for the Sun, UTC
  for SGP4 and NRLMSIS, the UTC decimal year for the field models, UT1 for the Earth rotation.

Every provider is a plain numpy function (no ROS) of the parameters; the scenario-level checks
(a bad TLE, a TLE far from the epoch, an epoch outside the field model's validity, gaps in a
space-weather file, a bad facet) are `check_real_world_parameters`, called by the schemas'
cross_check so the launcher stops with exit 2 before any node starts.
"""
from functools import lru_cache
import math

import numpy as np

from .atmosphere import SpaceWeather, density_kg_m3, geodetic_from_ecef
from .geomagnetic import field_earth_fixed_T, model_validity
from .geometry import Facets
from .orbits import (Tle, cannonball_drag, check_tle_epoch, elements_to_state, propagate_numerical,
                     state_to_elements, tle_state_gcrs)
from .sun import illuminated_fraction, sun_position_gcrs_m_interpolated
from .timescales import SECONDS_PER_DAY, Epoch
from .trajectory import PERIODS, provider, register_provider

REAL_FIELD_MODELS = ("igrf14", "wmm2025")
# the provider names that only exist as tables (trajectory.mode: table required)
TABLE_ONLY = {"orbit.source": ("tle", "state_vector"), "field.model": REAL_FIELD_MODELS,
              "sun.model": ("erfa",), "eclipse.model": ("conical",), "atmosphere.model": ("nrlmsis",)}


# ------------------------------------------------------------------------------ shared helpers
@lru_cache(maxsize=64)
def _epoch(epoch_utc):
    return Epoch.from_iso(epoch_utc)


@lru_cache(maxsize=16)
def scenario_tle(line1, line2):
    """`orbits.Tle.parse` of the scenario's lines (cached: every provider call reuses it)."""
    return Tle.parse(line1, line2)


def earth_fixed_matrices(p, epoch_utc, t_s):
    """GCRS -> ITRS rotation matrices at times after the run's epoch: `Epoch.gcrs_to_itrs` with
    `earth.dut1_s`, or the identity for every t when `earth.rotation` is false (ITRS = GCRS).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].

    Returns
    -------
    ndarray, shape (M, 3, 3)
        C with r_itrs = C r_gcrs.
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    if not p["earth.rotation"]:
        return np.broadcast_to(np.eye(3), (len(t), 3, 3))
    return _epoch(epoch_utc).gcrs_to_itrs(t, p["earth.dut1_s"])


def _rotate(c, r):
    return np.einsum("mij,mj->mi", c, np.reshape(r, (-1, 3)))


def _rotate_back(c, b):
    return np.einsum("mji,mj->mi", c, np.reshape(b, (-1, 3)))


def space_weather(p):
    """`atmosphere.SpaceWeather` of the scenario: `space_weather.preset` solar_min | moderate |
    solar_max (ECSS-E-ST-10-04C long-term levels), `indices` (space_weather.f107_sfu, f107a_sfu,
    ap), or `file` (the daily CSV `space_weather.file`).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.

    Returns
    -------
    atmosphere.SpaceWeather
        The space weather passed to NRLMSIS.
    """
    kind = p["space_weather.preset"]
    if kind == "indices":
        return SpaceWeather(p["space_weather.f107_sfu"], p["space_weather.f107a_sfu"],
                            p["space_weather.ap"])
    if kind == "file":
        return _space_weather_file(p["space_weather.file"])
    return SpaceWeather.preset(kind)


@lru_cache(maxsize=8)
def _space_weather_file(path):
    return SpaceWeather.from_file(path)


def _jd_utc_datetime64(epoch, t_s):
    """UTC labels of epoch + t_s as datetime64[us] (`Epoch.datetime_utc`, microseconds: exact
    at whole seconds, which matters because pymsis truncates the time to whole seconds)."""
    return np.atleast_1d(epoch.datetime64_utc(np.atleast_1d(np.asarray(t_s, dtype=float))))


# ------------------------------------------------------------------------------------- orbit
def _offset_s(p, epoch_utc):
    """Seconds from the scenario's epoch (where a state vector is given) to the run's epoch."""
    e0, e1 = _epoch(p["epoch_utc"]), _epoch(epoch_utc)
    return float(((e1.jd_tai(0.0)[0] - e0.jd_tai(0.0)[0]) + (e1.jd_tai(0.0)[1] - e0.jd_tai(0.0)[1]))
                 * SECONDS_PER_DAY)


def tle_orbit_provider(p, epoch_utc, t_s):
    """SGP4 of `orbit.tle_line1/2` converted to the GCRS (`orbits.tle_state_gcrs`, DUT1 =
    `earth.dut1_s`) at times after the run's epoch.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].

    Returns
    -------
    r : ndarray, shape (M, 3)
        Position in GCRS [m].
    v : ndarray, shape (M, 3)
        Velocity in GCRS [m/s].
    """
    tle = scenario_tle(p["orbit.tle_line1"], p["orbit.tle_line2"])
    return tle_state_gcrs(tle, _epoch(epoch_utc), t_s, p["earth.dut1_s"])


def initial_state_gcrs(p):
    """The osculating GCRS state at the scenario's epoch: `orbit.state_gcrs` (x, y, z [m], vx, vy,
    vz [m/s]) or `orbit.state_elements` (a [m], e, i, RAAN, argument of periapsis, true anomaly
    [deg]) by `orbit.state_form`.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.

    Returns
    -------
    r : ndarray, shape (3,)
        Position, GCRS [m].
    v : ndarray, shape (3,)
        Velocity, GCRS [m/s].
    """
    if p["orbit.state_form"] == "cartesian":
        s = np.asarray(p["orbit.state_gcrs"], dtype=float)
        return s[:3].copy(), s[3:].copy()
    a, e, i, raan, argp, nu = p["orbit.state_elements"]
    r, v = elements_to_state(a, e, *np.radians([i, raan, argp, nu]), p["earth.mu_m3_s2"])
    return np.asarray(r, dtype=float), np.asarray(v, dtype=float)


def state_vector_orbit_provider(p, epoch_utc, t_s):
    """Numerical propagation (`orbits.propagate_numerical`) of the scenario's initial state with point
    mass + J2..J_n (`orbit.zonal_degree` 0, 2, 3, 4; EGM2008 J, mu = earth.mu_m3_s2) and, with
    `orbit.drag`, the cannonball drag of `orbit.drag_cd/area_m2/mass_kg` in the selected
    atmosphere. The state is given at the scenario's epoch; a later run epoch propagates it there
    first.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].

    Returns
    -------
    r : ndarray, shape (M, 3)
        Position in GCRS [m].
    v : ndarray, shape (M, 3)
        Velocity in GCRS [m/s].
    """
    r0, v0 = initial_state_gcrs(p)
    tau = _offset_s(p, epoch_utc)
    if tau < 0:
        raise ValueError(f"orbit.source state_vector: run epoch {epoch_utc} is before the state's "
                         f"epoch {p['epoch_utc']}")
    drag = None
    if p["orbit.drag"]:
        dens = provider(p, "density")
        ep0 = p["epoch_utc"]

        def rho(t, r):
            return float(dens(p, ep0, np.array([t]), np.reshape(r, (1, 3)))[0])
        drag = cannonball_drag(rho, p["orbit.drag_cd"], p["orbit.drag_area_m2"],
                               p["orbit.drag_mass_kg"])
    t = np.asarray(t_s, dtype=float) + tau
    return propagate_numerical(r0, v0, t, p["earth.mu_m3_s2"], zonal_degree=p["orbit.zonal_degree"],
                               drag=drag, rtol=1e-11)


def tle_period_s(p):
    """Orbital period of the TLE's (Kozai) mean motion.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.

    Returns
    -------
    float
        Period [s].
    """
    tle = scenario_tle(p["orbit.tle_line1"], p["orbit.tle_line2"])
    return 2.0 * math.pi / (tle.satrec.no_kozai / 60.0)


def state_vector_period_s(p):
    """Keplerian period of the initial osculating semi-major axis.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.

    Returns
    -------
    float
        Period [s].
    """
    r, v = initial_state_gcrs(p)
    a = float(state_to_elements(r, v, p["earth.mu_m3_s2"])[0])
    return 2.0 * math.pi * math.sqrt(a ** 3 / p["earth.mu_m3_s2"])


# ------------------------------------------------------------------------------------- field
def model_field_provider(p, epoch_utc, t_s, r_eci_m):
    """IGRF-14 or WMM-2025 (`field.model`; `field.degree`, 0 = the model's full degree) at the ITRS
    position C(t) r of each node and the UTC decimal year of t, rotated back to the GCRS:
    B_gcrs = C^T B_itrs (`geomagnetic.field_earth_fixed_T`).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].
    r_eci_m : array_like, shape (M, 3)
        Positions in ECI (GCRS) at those times [m].

    Returns
    -------
    ndarray, shape (M, 3)
        Field, GCRS [T].
    """
    c = earth_fixed_matrices(p, epoch_utc, t_s)
    year = _epoch(epoch_utc).decimal_year(np.asarray(t_s, dtype=float))
    degree = p["field.degree"] or None
    b = field_earth_fixed_T(_rotate(c, r_eci_m), year, p["field.model"], degree)
    return _rotate_back(c, b)


# ------------------------------------------------------------------------------- sun, shadow
def erfa_sun_provider(p, epoch_utc, t_s):
    """Geocentric Sun in the GCRS (ERFA epv00 + aberration, `sun.sun_position_gcrs_m`) at the TT of
    each node, through `sun.sun_position_gcrs_m_interpolated` (ERFA at whole TT hours and 8-point
    Lagrange: within 1 cm of the direct value, 1/40 of its cost for a table).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].

    Returns
    -------
    ndarray, shape (M, 3)
        Sun position, GCRS [m].
    """
    return sun_position_gcrs_m_interpolated(*_epoch(epoch_utc).jd_tt(np.asarray(t_s, dtype=float)))


def conical_shadow_provider(p, r_eci_m, sun_eci_m):
    """Illuminated fraction of the conical shadow with penumbra (`sun.illuminated_fraction`).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    r_eci_m : array_like, shape (M, 3)
        Positions in ECI (GCRS) at those times [m].
    sun_eci_m : array_like, shape (M, 3)
        Sun positions, GCRS [m].

    Returns
    -------
    ndarray, shape (M,)
        Visible fraction of the solar disc, 0..1.
    """
    return illuminated_fraction(np.reshape(r_eci_m, (-1, 3)), np.reshape(sun_eci_m, (-1, 3)))


# ----------------------------------------------------------------------------------- density
def nrlmsis_density_provider(p, epoch_utc, t_s, r_eci_m):
    """NRLMSIS 2.1 total mass density (`atmosphere.density_kg_m3`) at the WGS-84 geodetic coordinates
    of the ITRS position and the UTC of each node, with the scenario's space weather passed
    explicitly (`space_weather`).

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.
    epoch_utc : str
        The run's epoch, ISO 8601 UTC.
    t_s : array_like, shape (M,)
        Times after the run's epoch [s].
    r_eci_m : array_like, shape (M, 3)
        Positions in ECI (GCRS) at those times [m].

    Returns
    -------
    ndarray, shape (M,)
        Density [kg/m^3].
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    c = earth_fixed_matrices(p, epoch_utc, t)
    lat, lon, h = geodetic_from_ecef(_rotate(c, r_eci_m))
    return density_kg_m3(_jd_utc_datetime64(_epoch(epoch_utc), t), np.degrees(lat),
                         np.degrees(lon), np.asarray(h) / 1000.0, space_weather(p))


# ----------------------------------------------------------------------- scenario validation
def _run_span_s(p):
    from .trajectory import orbital_period_s
    T = orbital_period_s(p)
    run = p["run.duration_s"] if p["run.duration_s"] > 0 else p["run.orbits"] * T
    # the tables (and the physical models' calibration) cover at least one orbit, plus stencil
    return max(run, T) + 3 * p["trajectory.node_step_s"]


def check_real_world_parameters(p):
    """Check the real-world inputs of a resolved parameter set.

    Checks (issue 14 "Bad input"): the epoch parses; the Earth rotation angle agrees with the
    epoch; a real source needs `trajectory.mode: table`; the TLE parses and its epoch is within
    `orbit.tle_max_age_days` of the scenario's; the run lies inside the field model's validity; a
    space-weather file covers every day of the run; the facet geometry is valid.

    Parameters
    ----------
    p : dict
        One scenario's resolved dynamics parameters.

    Returns
    -------
    str or None
        A one-line error text, or None when the inputs are consistent.
    """
    try:
        return _check(p)
    except ValueError as exc:
        return str(exc).splitlines()[0]


def _check(p):
    for param, names in TABLE_ONLY.items():
        if p.get(param) in names and p.get("trajectory.mode") != "table":
            return f"parameter '{param}': {p[param]} needs trajectory.mode: table"
    if "epoch_utc" in p and (p.get("earth.rotation") or p.get("trajectory.mode") == "table"):
        ep = Epoch.from_iso(p["epoch_utc"])
    else:
        ep = None
    if ep is not None and "earth.rotation_angle_at_epoch_deg" in p:
        angle = p["earth.rotation_angle_at_epoch_deg"]
        if p["earth.rotation"]:
            from .timescales import check_rotation_angle
            check_rotation_angle(ep, angle, 0.01, p.get("earth.dut1_s", 0.0))
        elif p.get("field.model") in REAL_FIELD_MODELS and angle != 0.0:
            return ("parameter 'earth.rotation_angle_at_epoch_deg': earth.rotation false means "
                    f"ITRS = GCRS for the whole run, the angle must be 0 (got {angle:g})")
    if p.get("orbit.source") == "tle":
        for k in ("orbit.tle_line1", "orbit.tle_line2"):
            if not p[k].strip():
                return f"parameter '{k}': orbit.source tle needs both TLE lines"
        try:
            tle = scenario_tle(p["orbit.tle_line1"], p["orbit.tle_line2"])
        except ValueError as exc:
            return f"parameter 'orbit.tle_line1/2': {exc}"
        check_tle_epoch(tle, ep, p["orbit.tle_max_age_days"])
    if p.get("orbit.source") == "state_vector":
        r, v = initial_state_gcrs(p)
        if not np.linalg.norm(r) > 6.2e6:
            return ("parameter 'orbit.state_gcrs' / 'orbit.state_elements': the initial position "
                    f"is {np.linalg.norm(r) / 1e3:.0f} km from the Earth's centre (inside the Earth)")
        if float(state_to_elements(r, v, p["earth.mu_m3_s2"])[1]) >= 1.0:
            return "parameter 'orbit.state_gcrs' / 'orbit.state_elements': not a bound orbit (e >= 1)"
        if p["orbit.drag"] and p["atmosphere.model"] != "nrlmsis":
            return "parameter 'orbit.drag': the drag of a state-vector orbit needs atmosphere.model: nrlmsis"
    if "geometry.facet_areas_m2" in p:
        Facets.from_parameters(p)
    if ep is None or p.get("trajectory.mode") != "table":
        return None
    span_s = _run_span_s(p)
    if p.get("field.model") in REAL_FIELD_MODELS:
        lo, hi = model_validity(p["field.model"])
        y0, y1 = (float(y) for y in ep.decimal_year(np.array([0.0, span_s])))
        if not (lo <= y0 and y1 <= hi):
            return (f"parameter 'epoch_utc': the run ({y0:.3f}-{y1:.3f}) is outside the validity "
                    f"of {p['field.model']} ({lo:.1f}-{hi:.1f})")
    if p.get("atmosphere.model") == "nrlmsis":
        sw = space_weather(p)
        sw.check_span(*_jd_utc_datetime64(ep, np.array([0.0, span_s])))
    return None


# -------------------------------------------------------------------------------- registration
register_provider("orbit", "tle", tle_orbit_provider)
register_provider("orbit", "state_vector", state_vector_orbit_provider)
for _name in REAL_FIELD_MODELS:
    register_provider("field", _name, model_field_provider)
register_provider("sun", "erfa", erfa_sun_provider)
register_provider("shadow", "conical", conical_shadow_provider)
register_provider("density", "nrlmsis", nrlmsis_density_provider)
PERIODS["tle"] = tle_period_s
PERIODS["state_vector"] = state_vector_period_s
