"""Parameter schemas of the plant's nodes: dynamics and environment, and the plant's
cross-parameter checks. The shared `/**` group (orbit, Earth, time, inertia, wheels, trajectory
tables) every node reads is sat_common.shared_parameters.SHARED.

Physical ranges (issue 12) as in sat_common.shared_parameters, and initial |omega| <= 1000 deg/s.
"""
import math

import numpy as np

from sat_common.parameters import (Param, ParameterError, ParameterSchema, all_of,
                                   each_positive, length, non_negative, positive)
from sat_common.shared_parameters import DISTRIBUTIONS, MAX_DURATION_S
from sat_common.simtime import seconds_to_ns

from .constants import KGF_N
from .geometry import default_papers_geometry

_FACETS = default_papers_geometry().to_parameters()


# Table 1 of paper A [N m] (kgf m x 9.80665): aerodynamic and solar-pressure torque magnitudes.
TABLE1_AERO_NM = np.array([2.3e-7, 2.4e-7, 1.9e-8]) * KGF_N
TABLE1_SOLAR_NM = np.array([5.1e-7, 5.2e-7, 3.5e-8]) * KGF_N
_AREA_M2, _LENGTH_M, _RHO, _SPEED, _QS = 0.580, 0.767, 2.0e-13, 7518.0, 2.314e-6
# The paper gives no coefficients: these are calibrated (not checked) so that eq. (5) and (6)
# with the default density, speed and light pressure give exactly the Table 1 magnitudes.
AERO_CALIBRATED = tuple(float(x) for x in TABLE1_AERO_NM / (_AREA_M2 * _LENGTH_M * 0.5 * _RHO * _SPEED**2))
SOLAR_CALIBRATED = tuple(float(x) for x in TABLE1_SOLAR_NM / (_AREA_M2 * _LENGTH_M * _QS))


MAX_INITIAL_RATE_DEG_S = 1000.0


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
    Param("lockstep.recorder_matched", "", "JSON {topic: min_publishers}: before the first tick, wait "
          "until the recorder reports this many publishers matched on each (set by the launcher)"),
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
    # geometry.default_papers_geometry() (docs/environment_models.md)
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
