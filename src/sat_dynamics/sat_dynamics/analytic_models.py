"""The papers' analytic orbit and field of a scenario, as the arguments of the numba kernels:
the circular orbit's mean elements [A, eq. (10), A-9] and the dipole field model (kernels.
circular_orbit, kernels.field_eci). The plant (truth, `trajectory.mode: analytic`), the analytic
trajectory providers (sat_dynamics.trajectory) and the controller's on-board prediction
(sat_controller.onboard) all read them here, so they evaluate the same numbers."""
from dataclasses import dataclass
import math

import numpy as np

from .constants import (EARTH_ROTATION_RAD_S, IGRF2020_G10_T, IGRF2020_G11_T, IGRF2020_H11_T,
                        PAPER_DIPOLE_SURFACE_T, R_EARTH_M, R_IGRF_M)
from .rigid_body import FIELD_DIPOLE, FIELD_FROZEN_ECI


def semi_major_axis_m(p):
    """Radius of the scenario's circular orbit: R_E + altitude if an altitude is set, else from the
    mean motion, a = (mu / n^2)^(1/3) (A-10).

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters (`orbit.altitude_m`, `orbit.mean_motion_deg_s`, `earth.mu_m3_s2`).

    Returns
    -------
    float
        a [m].
    """
    if p["orbit.altitude_m"] > 0:
        return R_EARTH_M + p["orbit.altitude_m"]
    n = math.radians(p["orbit.mean_motion_deg_s"])
    return (p["earth.mu_m3_s2"] / n ** 2) ** (1.0 / 3.0)


def mean_motion_rad_s(p):
    """Mean motion of the scenario's circular orbit, n = sqrt(mu / a^3).

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters.

    Returns
    -------
    float
        n [rad/s].
    """
    return math.sqrt(p["earth.mu_m3_s2"] / semi_major_axis_m(p) ** 3)


def orbit_elements(p):
    """The scenario's mean circular-orbit elements at the epoch [A, eq. (10), A-9].

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters.

    Returns
    -------
    ndarray, shape (5,)
        (a [m], n [rad/s], i [rad], RAAN [rad], u0 [rad]): a row of `Plant.orbit`, the arguments of
        `kernels.circular_orbit`.
    """
    return np.array([semi_major_axis_m(p), mean_motion_rad_s(p), math.radians(p["orbit.inclination_deg"]),
                     math.radians(p["orbit.raan_deg"]), math.radians(p["orbit.argument_of_latitude_deg"])])


@dataclass(frozen=True)
class FieldModel:
    """The analytic field model of a scenario: kernels.field_eci's arguments.

    Parameters
    ----------
    vector : tuple of 3 float
        The dipole in the Earth-fixed frame (mode FIELD_DIPOLE) or the frozen ECI field
        (FIELD_FROZEN_ECI) [T] (at the reference radius for the dipole).
    r_ref_m : float
        Reference radius of the dipole [m].
    mode : int
        kernels.FIELD_DIPOLE or kernels.FIELD_FROZEN_ECI.
    earth_rate_rad_s : float
        Earth rotation rate [rad/s] (0 with earth.rotation off).
    angle0_rad : float
        Earth rotation angle at the epoch [rad]; the angle is angle0 + earth_rate t.
    """
    vector: tuple
    r_ref_m: float
    mode: int
    earth_rate_rad_s: float
    angle0_rad: float

    def row(self):
        """The model as a row of `Plant.field`.

        Returns
        -------
        ndarray, shape (5,)
            (vector[0], vector[1], vector[2] [T], earth rate [rad/s], angle at epoch [rad]).
        """
        return np.array([*self.vector, self.earth_rate_rad_s, self.angle0_rad])


def field_model(p):
    """Analytic field model of `field.model`: the paper's axial dipole [A, eq. (10)] (A-7, A-8), the
    IGRF-2020 degree-1 tilted dipole (also the analytic stand-in for igrf14 / wmm2025, whose truth
    comes from the trajectory table), or a field frozen in ECI (tests).

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters (`field.*`, `earth.rotation`, `earth.rotation_angle_at_epoch_deg`).

    Returns
    -------
    FieldModel
        The arguments of `kernels.field_eci`.
    """
    model = p["field.model"]
    rate = EARTH_ROTATION_RAD_S if p["earth.rotation"] else 0.0
    angle0 = math.radians(p["earth.rotation_angle_at_epoch_deg"])
    if model == "paper_dipole":
        vec, r_ref, mode = (0.0, 0.0, -PAPER_DIPOLE_SURFACE_T), R_EARTH_M, FIELD_DIPOLE
    elif model in ("igrf2020_dipole", "igrf14", "wmm2025"):
        # the real models (igrf14, wmm2025) are table providers (sat_dynamics.real_world); their
        # analytic stand-in here (the plant's field row, the controller's on-board prediction)
        # is the IGRF-2020 tilted dipole rotating from the epoch's angle
        vec, r_ref, mode = (IGRF2020_G11_T, IGRF2020_H11_T, IGRF2020_G10_T), R_IGRF_M, FIELD_DIPOLE
    else:
        vec, r_ref, mode = tuple(p["field.frozen_eci_T"]), R_EARTH_M, FIELD_FROZEN_ECI
    return FieldModel(tuple(float(x) for x in vec), float(r_ref), int(mode), rate, angle0)
