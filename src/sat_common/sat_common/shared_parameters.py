"""The shared `/**` parameter schema: the parameters every satsim node reads from the `/**`
section of a run's parameter file (seed, epoch, Earth, orbit, field, time, run length, inertia,
wheels, trajectory tables, real-world sources), with their physical ranges.

Every node merges it with its own section (`SHARED.merged(DYNAMICS)`, ...), and so does the
in-process driver (sat_sim.schemas): the plant every node builds from it is the same plant. The
cross-parameter checks of the plant are sat_dynamics.parameters.cross_check.

Physical ranges (issue 12): wide enough that no real spacecraft or run meets them, narrow enough
that the arithmetic stays finite (a 1e308 inertia or step must be refused at start-up, not turn
the state into NaN): steps and control periods 1 us .. 60 s, inertia eigenvalues 1e-6 .. 1e6
kg m^2, runs of at most 1000 orbits and 1e8 s (about 3 years), seeds 0 .. 2**63 - 1 (a ROS
int64), epochs 1957 .. 2100 with an explicit time zone.
"""
import datetime

import numpy as np

from .constants import MU_EARTH_M3_S2
from .parameters import Param, ParameterSchema, all_of, length, non_negative, positive
from .simtime import seconds_to_ns

DISTRIBUTIONS = ("uniform", "gaussian", "max", "none")   # draws of the Table 2 spreads

STEP_RANGE_S = (1e-6, 60.0)            # integration step and control period
INERTIA_RANGE_KG_M2 = (1e-6, 1e6)       # eigenvalues of the inertia tensor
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
