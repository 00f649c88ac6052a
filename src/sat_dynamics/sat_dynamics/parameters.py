"""Parameter schemas of the plant: shared orbit/Earth/time/inertia group, dynamics, environment.

Physical ranges (issue 12): wide enough that no real spacecraft or run meets them, narrow enough
that the arithmetic stays finite (a 1e308 inertia or step must be refused at start-up, not turn
the state into NaN): steps and control periods 1 us .. 60 s, inertia eigenvalues 1e-6 .. 1e6
kg m^2, initial |omega| <= 1000 deg/s, runs of at most 1000 orbits and 1e8 s (about 3 years),
seeds 0 .. 2**63 - 1 (a ROS int64), epochs 1957 .. 2100 with an explicit time zone.
"""
import datetime
import math

import numpy as np

from sat_common.parameters import (Param, ParameterError, ParameterSchema, all_of,
                                   each_positive, length, non_negative, positive)
from sat_common.simtime import seconds_to_ns

from .constants import KGF_N, MU_EARTH_M3_S2
from .facets import default_papers_geometry

_FACETS = default_papers_geometry().to_parameters()

DISTRIBUTIONS = ("uniform", "gaussian", "max", "none")

# Table 1 of paper A [N m] (kgf m x 9.80665): aerodynamic and solar-pressure torque magnitudes.
TABLE1_AERO_NM = np.array([2.3e-7, 2.4e-7, 1.9e-8]) * KGF_N
TABLE1_SOLAR_NM = np.array([5.1e-7, 5.2e-7, 3.5e-8]) * KGF_N
_AREA_M2, _LENGTH_M, _RHO, _SPEED, _QS = 0.580, 0.767, 2.0e-13, 7518.0, 2.314e-6
# The paper gives no coefficients: these are calibrated (not checked) so that eq. (5) and (6)
# with the default density, speed and light pressure give exactly the Table 1 magnitudes.
AERO_CALIBRATED = tuple(float(x) for x in TABLE1_AERO_NM / (_AREA_M2 * _LENGTH_M * 0.5 * _RHO * _SPEED**2))
SOLAR_CALIBRATED = tuple(float(x) for x in TABLE1_SOLAR_NM / (_AREA_M2 * _LENGTH_M * _QS))


STEP_RANGE_S = (1e-6, 60.0)            # integration step and control period
INERTIA_RANGE_KG_M2 = (1e-6, 1e6)       # eigenvalues of the inertia tensor
MAX_INITIAL_RATE_DEG_S = 1000.0
MAX_ORBITS = 1000.0
MAX_DURATION_S = 1e8
EPOCH_YEARS = (1957, 2100)


def in_range(lo, hi):
    """Check of a number: within [lo, hi].

    Parameters
    ----------
    lo, hi : float
        Bounds (inclusive).

    Returns
    -------
    callable (value) -> str or None
        The check: an error text, or None when the value is valid.
    """
    def check(v):
        return None if lo <= v <= hi else f"must be in [{lo:g}, {hi:g}]"
    return check


def inertia_check(v):
    """Check of `plant.inertia_kg_m2`: 9 elements (row-major), symmetric, positive definite, principal
    moments within INERTIA_RANGE_KG_M2.

    Parameters
    ----------
    v : sequence of float
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    if len(v) != 9:
        return "must have 9 elements (row-major 3x3 tensor)"
    lo, hi = INERTIA_RANGE_KG_M2
    if any(abs(x) > hi for x in v):
        return f"every element must be within +-{hi:g} kg m^2"
    J = np.array(v).reshape(3, 3)
    if not np.allclose(J, J.T, rtol=0, atol=1e-12 * max(1.0, np.abs(J).max())):
        return "must be symmetric"
    eig = np.linalg.eigvalsh(J)
    if np.any(eig <= 0):
        return "must be positive definite"
    if eig[0] < lo or eig[-1] > hi:
        return f"principal moments must be in [{lo:g}, {hi:g}] kg m^2"
    return None


def rate_check(v):
    """Check of an initial body rate: 3 elements, |omega| <= MAX_INITIAL_RATE_DEG_S.

    Parameters
    ----------
    v : sequence of float
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    if len(v) != 3:
        return "must have 3 elements"
    ok = max(abs(x) for x in v) <= MAX_INITIAL_RATE_DEG_S and math.hypot(*v) <= MAX_INITIAL_RATE_DEG_S
    return None if ok else f"|omega| must be <= {MAX_INITIAL_RATE_DEG_S:g} deg/s"


def epoch_check(v):
    """Check of `epoch_utc`: ISO 8601 date and time with a time zone ('Z' or +hh:mm), years
    1957 .. 2100.

    Parameters
    ----------
    v : str
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    try:
        e = datetime.datetime.fromisoformat(v.replace("Z", "+00:00"))
    except ValueError:
        return "must be an ISO 8601 UTC time such as 2026-03-20T12:00:00Z"
    if e.tzinfo is None:
        return "must name its time zone (a trailing Z for UTC, or an offset such as +02:00)"
    if not EPOCH_YEARS[0] <= e.year <= EPOCH_YEARS[1]:
        return f"year must be in {EPOCH_YEARS[0]} .. {EPOCH_YEARS[1]}"
    return None


def unit_quaternion_check(v):
    """Check of a quaternion parameter: 4 elements (x, y, z, w) of unit norm (to 1e-6).

    Parameters
    ----------
    v : sequence of float
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    if len(v) != 4:
        return "must have 4 elements (x, y, z, w)"
    return None if abs(np.linalg.norm(v) - 1.0) < 1e-6 else "must be a unit quaternion"


def whole_ns(v):
    """Check of a time step: > 0, within STEP_RANGE_S and a whole number of nanoseconds.

    Parameters
    ----------
    v : float
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    msg = positive(v) or in_range(*STEP_RANGE_S)(v)
    if msg:
        return msg
    try:
        seconds_to_ns(v)
    except ValueError:
        return "must be a whole number of nanoseconds"
    return None


SHARED = ParameterSchema("/**", [
    Param("seed", 1, "run seed; every random draw derives from it (0 .. 2**63 - 1)",
          check=non_negative),
    Param("scenario", "default", "scenario name (provenance only)"),
    Param("epoch_utc", "2026-03-20T00:00:00Z", "epoch of t = 0 (ISO 8601 with a time zone, "
          "years 1957 .. 2100)", check=epoch_check),
    Param("earth.mu_m3_s2", MU_EARTH_M3_S2, "gravitational parameter", "m^3/s^2", positive),
    Param("earth.rotation", False, "rotate the Earth-fixed frame with the Earth; false: the "
          "Earth-fixed frame stays aligned with the inertial frame for the whole run (the real "
          "models: ITRS = GCRS)"),
    Param("earth.rotation_angle_at_epoch_deg", 0.0, "Earth rotation angle (GMST) at epoch of the "
          "papers' dipole models; with earth.rotation it must equal the GMST of epoch_utc to "
          "0.01 deg, and a scenario that does not set it gets that GMST (0 without rotation)",
          "deg"),
    Param("earth.dut1_s", 0.0, "UT1 - UTC at the epoch (real-world Earth rotation)", "s",
          lambda v: None if abs(v) <= 0.9 else "must be within +-0.9 s"),
    Param("orbit.mean_motion_deg_s", 0.0612, "mean motion of the circular orbit [A, sec. 10.2]",
          "deg/s", positive),
    Param("orbit.altitude_m", 0.0, "if > 0, overrides the mean motion: a = R_E + altitude", "m",
          non_negative),
    Param("orbit.inclination_deg", 98.0, "inclination (A-10)", "deg"),
    Param("orbit.raan_deg", 0.0, "right ascension of the ascending node", "deg"),
    Param("orbit.argument_of_latitude_deg", 0.0, "argument of latitude at t = 0 (A-9)", "deg"),
    Param("field.model", "igrf2020_dipole", "geomagnetic field model: the papers' dipoles "
          "(paper_dipole, igrf2020_dipole, frozen_eci) or the real models igrf14 (IGRF-14, degree "
          "13) and wmm2025 (WMM-2025, degree 12) at the ITRS position (trajectory.mode table)",
          choices=("paper_dipole", "igrf2020_dipole", "frozen_eci", "igrf14", "wmm2025")),
    Param("field.degree", 0, "truncation degree of igrf14 / wmm2025 (0 = the model's full degree)",
          "", lambda v: None if 0 <= v <= 13 else "must be in 0..13"),
    Param("field.frozen_eci_T", [0.0, 0.0, 3.0e-5], "field vector for field.model = frozen_eci",
          "T", length(3)),
    Param("time.integration_step_s", 0.1, "fixed RK4 step (1 us .. 60 s, whole ns)", "s", whole_ns),
    Param("time.control_period_s", 1.0, "control tick (a whole number of steps, 1 us .. 60 s)",
          "s", whole_ns),
    Param("run.orbits", 3.0, "run length in orbits (used when run.duration_s = 0; at most 1000 and "
          "1e8 s)", "", all_of(positive, in_range(0.0, MAX_ORBITS))),
    Param("run.duration_s", 0.0, "run length; 0 = run.orbits orbital periods (at most 1e8 s)", "s",
          in_range(0.0, MAX_DURATION_S)),
    Param("plant.inertia_kg_m2", [14.151, 0.0, 0.0, 0.0, 15.200, 0.0, 0.0, 0.0, 12.454],
          "nominal inertia tensor about the centre of mass, row-major [A, sec. 10.2]; principal "
          "moments 1e-6 .. 1e6", "kg m^2", inertia_check),
    Param("plant.inertia_spread_bound", [0.1, 0.1, 0.1],
          "Table 2 #6: relative spread of Ix, Iy, Iz (true plant vs nominal); a negative bound "
          "with the 'max' draw is the signed worst case", "-",
          all_of(length(3), lambda v: None if all(-1 < x < 1 for x in v) else "must be in (-1, 1)")),
    Param("plant.inertia_spread_distribution", "none", "draw of the inertia spread",
          choices=DISTRIBUTIONS),
    # wheels (issue 7; sat_dynamics/wheels.py documents the model, the axes and the limits)
    Param("wheels.configuration", "none", "reaction/momentum wheels: none, pitch_bias (one wheel "
          "on body +y), orthogonal3 (body x, y, z), pyramid4 (four at pyramid_elevation_deg, "
          "azimuths 45/135/225/315 deg)", choices=("none", "pitch_bias", "orthogonal3", "pyramid4")),
    Param("wheels.pyramid_elevation_deg", 30.0, "pyramid4: spin-axis elevation from the body "
          "x-y plane", "deg", lambda v: None if 0 < v < 90 else "must be in (0, 90)"),
    Param("wheels.spin_inertia_kg_m2", 2.0e-3, "axial inertia of each wheel", "kg m^2", positive),
    Param("wheels.max_torque_Nm", 0.01, "motor torque limit of each wheel", "N m", positive),
    Param("wheels.max_momentum_Nms", 1.0, "speed limit of each wheel, as spin momentum", "N m s",
          positive),
    Param("wheels.friction_viscous_Nm_s", 0.0, "viscous bearing friction c (h_dot = u - c Omega)",
          "N m s/rad", non_negative),
    Param("wheels.initial_momentum_Nms", [0.0], "spin momentum of each wheel at t = 0 (one value "
          "= every wheel)", "N m s"),
    Param("startup.expected_subscribers", "", "JSON {topic: n}: before its first message on a "
          "topic a node waits until n subscriptions are matched (set by the launcher)"),
    Param("startup.match_timeout_s", 20.0, "wall-clock limit of that wait", "s", positive),
    # trajectory tables (sat_dynamics/trajectory.py; docs/environment_models.md)
    Param("trajectory.mode", "analytic", "analytic: the truth orbit and field evaluated at every "
          "RK4 stage (the papers' world, bit-identical to before tables); table: orbit, field, Sun, "
          "density tabulated per run before the run and interpolated (required by the real-world "
          "orbit sources)", choices=("analytic", "table")),
    Param("trajectory.node_step_s", 10.0, "node spacing of the trajectory tables (cubic Hermite "
          "position error ~ h^4 n^4 a / 384: 0.2 mm at 10 s in LEO)", "s",
          lambda v: None if 0 < v <= 600 else "must be in (0, 600]"),
    Param("orbit.source", "circular", "truth orbit: circular (the papers' circular orbit of the "
          "orbit.* elements), tle (SGP4 of orbit.tle_line1/2 -> GCRS), state_vector (numerical "
          "J2..J4 + drag propagation of orbit.state_gcrs / orbit.state_elements); tle and "
          "state_vector need trajectory.mode table", choices=("circular", "tle", "state_vector")),
    Param("orbit.tle_line1", "", "TLE line 1 (orbit.source tle)"),
    Param("orbit.tle_line2", "", "TLE line 2 (orbit.source tle)"),
    Param("orbit.tle_max_age_days", 30.0, "largest |TLE epoch - epoch_utc| accepted", "days",
          positive),
    Param("orbit.state_form", "cartesian", "orbit.source state_vector: cartesian "
          "(orbit.state_gcrs) or elements (orbit.state_elements)", choices=("cartesian", "elements")),
    Param("orbit.state_gcrs", [0.0] * 6, "osculating GCRS state at epoch_utc: x, y, z [m], "
          "vx, vy, vz [m/s]", "m, m/s", length(6)),
    Param("orbit.state_elements", [7043.0e3, 0.0, 98.0, 0.0, 0.0, 0.0], "osculating GCRS "
          "elements at epoch_utc: a [m], e, i, RAAN, argument of periapsis, true anomaly [deg]",
          "m, -, deg", length(6)),
    Param("orbit.zonal_degree", 2, "zonal terms of the state-vector propagation: 0 (Kepler), "
          "2, 3, 4 (J2..J4, EGM2008)", choices=(0, 2, 3, 4)),
    Param("orbit.drag", False, "cannonball drag in the state-vector propagation (density of "
          "atmosphere.model nrlmsis)"),
    Param("orbit.drag_cd", 2.2, "drag coefficient of the state-vector propagation", "-", positive),
    Param("orbit.drag_area_m2", 0.58, "drag reference area", "m^2", positive),
    Param("orbit.drag_mass_kg", 97.0, "spacecraft mass (97.0 kg: default_papers_geometry)", "kg",
          positive),
    Param("sun.model", "analytic", "Sun of the tables: analytic (Astronomical Almanac, the "
          "papers' scenarios) or erfa (ERFA epv00 + aberration, GCRS)", choices=("analytic", "erfa")),
    Param("eclipse.model", "cylindrical", "shadow: cylindrical (on/off) or conical (penumbra, "
          "the illuminated fraction)", choices=("cylindrical", "conical")),
    Param("atmosphere.model", "exponential", "density of the tables: exponential (the papers' "
          "aerodynamic.* model) or nrlmsis (NRLMSIS 2.1 through pymsis)",
          choices=("exponential", "nrlmsis")),
    Param("space_weather.preset", "moderate", "NRLMSIS drivers: solar_min, moderate, solar_max "
          "(ECSS-E-ST-10-04C long-term levels), indices (the three values below) or file "
          "(space_weather.file)", choices=("solar_min", "moderate", "solar_max", "indices", "file")),
    Param("space_weather.f107_sfu", 140.0, "F10.7 of the previous day (preset indices)", "sfu",
          non_negative),
    Param("space_weather.f107a_sfu", 140.0, "81-day mean F10.7 (preset indices)", "sfu",
          non_negative),
    Param("space_weather.ap", 15.0, "daily Ap (preset indices)", "", non_negative),
    Param("space_weather.file", "", "daily CSV date,f107_sfu,f107a_sfu,ap (preset file; a "
          "relative path is taken from the launcher's working directory)"),
])

DYNAMICS = ParameterSchema("dynamics", [
    Param("initial.omega_deg_s", [4.0, 4.0, 2.0], "omega_BN_B at t = 0 (R4/R5); |omega| <= 1000",
          "deg/s", rate_check),
    Param("initial.attitude_frame", "eci", "frame the initial quaternion is relative to",
          choices=("eci", "orbital")),
    Param("initial.quaternion_xyzw", [0.0, 0.0, 0.0, 1.0], "initial attitude, body -> frame",
          "-", unit_quaternion_check),
    Param("gravity_gradient", True, "apply the gravity-gradient torque at every RK4 stage"),
    Param("plant.magnetorquer_max_dipole_Am2", [10.0, 10.0, 10.0], "magnetorquer limit per body "
          "axis: the plant clips each commanded axis to it (counted, reported), whatever the "
          "controller sends [A, sec. 10.2]; each in (0, 1e4]", "A m^2",
          all_of(length(3), each_positive,
                 lambda v: None if max(v) <= 1e4 else "every element must be <= 1e4")),
    Param("lockstep.enabled", True, "wait for every actuator command of a tick before integrating"),
    Param("lockstep.timeout_s", 30.0, "wall-clock wait for a tick's inputs before holding the last "
          "valid ones (counted, reported)", "s", positive),
    Param("lockstep.timeout_policy", "hold", "dipole (and wheel torque) applied when a tick's "
          "command is missing after the timeout: hold the last valid command, or zero",
          choices=("hold", "zero")),
    Param("lockstep.degraded_wait_s", 0.05, "after a timeout an input counts as lost: each tick "
          "waits only this long for it, and lockstep resumes as soon as it answers again", "s",
          positive),
    Param("lockstep.recorder_max_lag_ticks", 1000, "back-pressure: do not run more than this many "
          "ticks ahead of the recorder (0 = off)", "", non_negative),
    Param("lockstep.startup_timeout_s", 60.0, "wall-clock wait for the graph to connect", "s", positive),
    Param("lockstep.wait_topics", "", "JSON {topic: [min_publishers, min_subscribers]} to wait for "
          "before the first tick (set by the launcher)"),
    Param("lockstep.input_topics", ["/actuators/dipole_cmd", "/environment/torque/held"],
          "topics whose message for tick k must arrive before integrating past tick k "
          "(/actuators/wheel_torque_cmd is added when wheels exist)"),
    Param("progress_file", "", "if set, the current tick is written there every 50 ticks (the "
          "launcher's fault injection and monitoring read it)"),
    Param("free_run.real_time_factor", 0.0, "pace of the free-running mode (0 = as fast as possible)",
          "", non_negative),
])

ENVIRONMENT = ParameterSchema("environment", [
    Param("body_magnetism.enabled", True, "residual + induced magnetism torque [A, eq. (4)]"),
    Param("body_magnetism.residual_dipole_Am2", [0.3, 0.3, 0.3],
          "residual dipole m (A-5: 300 CGSM = 0.3 A m^2)", "A m^2", length(3)),
    Param("body_magnetism.induced_Am2_per_T",
          [7000.0, 700.0, 700.0, 700.0, 7000.0, 700.0, 700.0, 700.0, 7000.0],
          "induced-magnetism matrix K, row-major (A-5: 700 CGSM/Oe = 7000 A m^2/T)", "A m^2/T",
          length(9)),
    Param("aerodynamic.enabled", True, "aerodynamic torque [A, eq. (5)]"),
    Param("aerodynamic.moment_coefficients", list(AERO_CALIBRATED),
          "m_a of eq. (5); calibrated so that the torque equals Table 1 at the default q", "-",
          length(3)),
    Param("aerodynamic.force_coefficients", [0.0, 0.0, 0.0], "c_a of eq. (5)", "-", length(3)),
    Param("aerodynamic.cm_offset_m", [0.0, 0.0, 0.0],
          "centre-of-mass coordinates in the design frame (r = -offset in eq. (5))", "m", length(3)),
    Param("aerodynamic.density_kg_m3", 2.0e-13, "atmospheric density (constant model)", "kg/m^3",
          non_negative),
    Param("aerodynamic.speed_m_s", 7518.0, "speed relative to the atmosphere (constant model)",
          "m/s", non_negative),
    Param("aerodynamic.model", "constant", "constant: eq. (5) with constant q (the paper's model, "
          "constant in body axes); physical: flow direction in body axes, exponential atmosphere "
          "with a diurnal bulge, coefficients calibrated to Table 1 along the orbit",
          choices=("constant", "physical", "facets")),
    Param("aerodynamic.reference_altitude_m", 672.0e3, "altitude of density_kg_m3 (physical model)",
          "m", positive),
    Param("aerodynamic.scale_height_m", 60.0e3, "density scale height (physical model)", "m", positive),
    Param("aerodynamic.diurnal_amplitude", 0.3, "relative diurnal density variation (physical "
          "model, once per orbit)", "-", non_negative),
    Param("aerodynamic.spread_bound", [0.2, 0.2, 0.2], "Table 2 #7: relative spread per component",
          "-", length(3)),
    Param("aerodynamic.spread_distribution", "none", "draw of the spread", choices=DISTRIBUTIONS),
    Param("solar.enabled", True, "solar radiation pressure torque [A, eq. (6)]"),
    Param("solar.moment_coefficients", list(SOLAR_CALIBRATED),
          "m_C of eq. (6); calibrated so that the torque equals Table 1", "-", length(3)),
    Param("solar.force_coefficients", [0.0, 0.0, 0.0], "c_C of eq. (6)", "-", length(3)),
    Param("solar.pressure_N_m2", 2.314e-6, "light pressure q_S [A, sec. 4.5]", "N/m^2", non_negative),
    Param("solar.model", "constant", "constant: eq. (6) constant in body axes (the paper's "
          "model); physical: Sun from an analytic ephemeris at epoch_utc, cylindrical eclipse, "
          "cannonball force at a centre of pressure, calibrated to Table 1 along the orbit; "
          "facets: the plates geometry.facet_* lit by the table's Sun",
          choices=("constant", "physical", "facets")),
    Param("solar.cp_direction", [0.6, -0.5, 0.62], "direction of the centre of pressure from the "
          "centre of mass, body axes (physical model)", "-", length(3)),
    Param("solar.spread_bound", [0.2, 0.2, 0.2], "Table 2 #8: relative spread per component", "-",
          length(3)),
    Param("solar.spread_distribution", "none", "draw of the spread", choices=DISTRIBUTIONS),
    Param("geometry.area_m2", 0.580, "characteristic area A_k [A, sec. 4.4]", "m^2", positive),
    Param("geometry.length_m", 0.767, "characteristic length l_k [A, sec. 4.4]", "m", positive),
    # faceted geometry (aerodynamic.model / solar.model facets; sat_dynamics/facets.py), default:
    # facets.default_papers_geometry() (docs/environment_models.md)
    Param("geometry.facet_areas_m2", _FACETS["geometry.facet_areas_m2"], "plate areas", "m^2"),
    Param("geometry.facet_normals", _FACETS["geometry.facet_normals"], "outward unit normals, "
          "3 per plate, body axes", "-"),
    Param("geometry.facet_centers_m", _FACETS["geometry.facet_centers_m"], "centres of pressure "
          "from the centre of mass, 3 per plate, body axes", "m"),
    Param("geometry.facet_specular", _FACETS["geometry.facet_specular"], "specular reflectivity "
          "rho_s per plate", "-"),
    Param("geometry.facet_diffuse", _FACETS["geometry.facet_diffuse"], "diffuse reflectivity "
          "rho_d per plate", "-"),
    Param("geometry.facet_drag_coefficient", _FACETS["geometry.facet_drag_coefficient"],
          "drag coefficient per plate", "-"),
])


def cross_check(p):
    """Checks that involve several parameters (wheels, trajectory and real-world inputs, control period
    a whole number of integration steps, ...).

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters.

    Raises
    ------
    ParameterError
        One line naming the first inconsistency.
    """
    from .trajectory import check_trajectory_parameters
    from .wheels import check_wheel_parameters
    msg = check_wheel_parameters(p)
    if msg:
        raise ParameterError(msg)
    msg = check_trajectory_parameters(p)
    if msg:
        raise ParameterError(msg)
    dt = seconds_to_ns(p["time.integration_step_s"])
    tick = seconds_to_ns(p["time.control_period_s"])
    if tick % dt:
        raise ParameterError("parameter 'time.control_period_s': must be a whole number of "
                             f"integration steps ({p['time.integration_step_s']} s)")
    if p["orbit.altitude_m"] > 0:    # the orbital period, without overflow for absurd orbits
        from .constants import R_EARTH_M
        a_m = R_EARTH_M + p["orbit.altitude_m"]
        period_s = 2.0 * math.pi * math.sqrt(a_m * a_m * a_m / p["earth.mu_m3_s2"])   # inf, never OverflowError
    else:
        period_s = 360.0 / p["orbit.mean_motion_deg_s"]
    if not period_s <= MAX_DURATION_S:
        raise ParameterError(f"orbital period {period_s:.6g} s (orbit.mean_motion_deg_s, "
                             f"orbit.altitude_m, earth.mu_m3_s2) exceeds {MAX_DURATION_S:g} s")
    if p["run.duration_s"] == 0:    # run.orbits orbital periods: bounded like run.duration_s
        if not p["run.orbits"] * period_s <= MAX_DURATION_S:
            raise ParameterError(f"parameter 'run.orbits': {p['run.orbits']:g} orbits of "
                                 f"{period_s:.6g} s exceed {MAX_DURATION_S:g} s")
