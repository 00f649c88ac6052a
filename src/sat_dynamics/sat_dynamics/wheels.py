"""Reaction / momentum wheels of the gyrostat (issue 7): geometry, limits and the per-tick
motor-torque limiting shared by the dynamics node and the in-process driver.

Model (a gyrostat: rigid body plus n_w axisymmetric wheels on fixed spin axes a_i, body axes):
    h_i = I_s,i (a_i . omega + Omega_i)              wheel spin momentum [N m s]
    J omega_dot = T_ext - omega x (J omega + A h) - A h_dot
    h_dot_i     = u_i - c Omega_i                    (c: viscous bearing friction, internal)
with A = [a_1 ... a_n] (3, n_w), Omega_i the wheel speed relative to the body [rad/s] and u_i
the applied motor torque (body on wheel) [N m]. J is `plant.inertia_kg_m2`: the body inertia
including the wheels' mass and transverse inertia, but not their axial spin inertia (which
enters through h). Total angular momentum H = J omega + A h is constant without external torque
(friction and motor torques are internal); kinetic energy E = 1/2 omega.J omega + sum h_i^2 /
(2 I_s,i) changes by the motor and friction power sum (u_i - c Omega_i) Omega_i.

Configurations (`wheels.configuration`):
  none         no wheel (n_w = 0): the rigid-body code path, bit-identical to before wheels;
  pitch_bias   one wheel on body +y (the pitch axis, orbit normal r x v in the orbital hold, A-2);
               a positive momentum is along +y, the sense of the body's orbital rate;
  orthogonal3  wheels on body +x, +y, +z;
  pyramid4     four wheels, spin axis i at elevation e (`wheels.pyramid_elevation_deg`) from the
               body x-y plane and azimuth 45, 135, 225, 315 deg from +x towards +y:
               a_i = (cos e cos az_i, cos e sin az_i, sin e).

Limits (applied by the plant, not by the controller): the commanded torque is clipped to
+-max_torque, then to the interval that keeps |h_i| <= max_momentum at the end of the tick if
held constant, (-h_max - h_i)/T <= u_i <= (h_max - h_i)/T (so a wheel at its speed limit gets
zero torque further out; friction can only slow it).
"""
from dataclasses import dataclass
import math

import numpy as np

CONFIGURATIONS = ("none", "pitch_bias", "orthogonal3", "pyramid4")


def spin_axes(configuration, pyramid_elevation_deg=30.0):
    """Unit spin axes of a wheel configuration, in body axes.

    Parameters
    ----------
    configuration : {"none", "pitch_bias", "orthogonal3", "pyramid4"}
        Wheel configuration (`wheels.configuration`).
    pyramid_elevation_deg : float, optional
        Elevation of the pyramid's axes above the body x-y plane [deg].

    Returns
    -------
    ndarray, shape (3, n_w)
        Spin axes as columns (n_w = 0, 1, 3 or 4).
    """
    if configuration == "none":
        return np.zeros((3, 0))
    if configuration == "pitch_bias":
        return np.array([[0.0], [1.0], [0.0]])
    if configuration == "orthogonal3":
        return np.eye(3)
    if configuration == "pyramid4":
        e = math.radians(pyramid_elevation_deg)
        az = np.radians([45.0, 135.0, 225.0, 315.0])
        return np.stack([math.cos(e) * np.cos(az), math.cos(e) * np.sin(az),
                         np.full(4, math.sin(e))])
    raise ValueError(f"unknown wheel configuration {configuration!r}")


@dataclass
class WheelSet:
    """The reaction wheels of the spacecraft (n_w of them, 0 with wheels.configuration none).

    Parameters
    ----------
    configuration : str
        "none", "orthogonal3" or "pyramid4" (`spin_axes`).
    axes : ndarray, shape (3, n_w)
        Spin axes a_i, body axes (columns).
    spin_inertia : ndarray, shape (n_w,)
        Spin inertia I_s,i [kg m^2].
    max_torque : ndarray, shape (n_w,)
        Motor torque limit [N m].
    max_momentum : ndarray, shape (n_w,)
        Spin momentum limit [N m s].
    friction : float
        Viscous friction coefficient c [N m s/rad].
    initial_momentum : ndarray, shape (n_w,)
        Spin momenta at t = 0 [N m s].
    """

    configuration: str
    axes: np.ndarray            # (3, n_w) body axes
    spin_inertia: np.ndarray    # (n_w,) kg m^2
    max_torque: np.ndarray      # (n_w,) N m
    max_momentum: np.ndarray    # (n_w,) N m s
    friction: float             # viscous coefficient c [N m s/rad]
    initial_momentum: np.ndarray  # (n_w,) N m s

    @property
    def n(self):
        return self.axes.shape[1]

    @property
    def names(self):
        return [f"wheel_{i}" for i in range(self.n)]

    @classmethod
    def from_parameters(cls, p):
        """The wheel set of the resolved dynamics parameters (wheels.*).

        Parameters
        ----------
        p : dict
            Resolved parameters; without ``wheels.configuration`` (or "none"): no wheel.

        Returns
        -------
        WheelSet
            The wheels.
        """
        if p.get("wheels.configuration", "none") == "none":   # also parameter sets from before wheels
            z = np.zeros(0)
            return cls("none", np.zeros((3, 0)), z, z, z, 0.0, z)
        axes = spin_axes(p["wheels.configuration"], p["wheels.pyramid_elevation_deg"])
        n = axes.shape[1]
        h0 = np.array(p["wheels.initial_momentum_Nms"], dtype=float)
        if n and len(h0) == 1:
            h0 = np.full(n, h0[0])
        return cls(p["wheels.configuration"], np.ascontiguousarray(axes),
                   np.full(n, p["wheels.spin_inertia_kg_m2"]), np.full(n, p["wheels.max_torque_Nm"]),
                   np.full(n, p["wheels.max_momentum_Nms"]), float(p["wheels.friction_viscous_Nm_s"]),
                   h0 if n else np.zeros(0))

    def initial_state(self, n_runs):
        """Initial wheel momenta of N runs.

        Parameters
        ----------
        n_runs : int
            Number of runs N.

        Returns
        -------
        ndarray, shape (N, n_w)
            Spin momenta [N m s].
        """
        return np.ascontiguousarray(np.tile(self.initial_momentum, (n_runs, 1)), dtype=float)

    def speed(self, h, omega):
        """Wheel speeds relative to the body Omega_i = h_i / I_s,i - a_i . omega.

        Parameters
        ----------
        h : ndarray, shape (N, n_w)
            Spin momenta [N m s].
        omega : ndarray, shape (N, 3)
            Body rate, body axes [rad/s].

        Returns
        -------
        ndarray, shape (N, n_w)
            Omega [rad/s].
        """
        return h / self.spin_inertia - omega @ self.axes

    def momentum(self, wheel_speed, omega):
        """Spin momenta h_i = I_s,i (a_i . omega + Omega_i).

        Parameters
        ----------
        wheel_speed : ndarray, shape (N, n_w)
            Wheel speeds relative to the body Omega [rad/s].
        omega : ndarray, shape (N, 3)
            Body rate, body axes [rad/s].

        Returns
        -------
        ndarray, shape (N, n_w)
            h [N m s].
        """
        return self.spin_inertia * (omega @ self.axes + wheel_speed)

    def applied_torque(self, command, h, tick_s):
        """Motor torques the plant applies over a tick for a command at momenta h.

        The command clipped to the torque limit, and further so that no wheel passes its
        momentum limit within the tick (a torque towards zero momentum is always allowed).

        Parameters
        ----------
        command : array_like, shape (N, n_w)
            Commanded motor torque [N m].
        h : ndarray, shape (N, n_w)
            Spin momenta at the tick [N m s].
        tick_s : float
            Tick length [s].

        Returns
        -------
        ndarray, shape (N, n_w)
            Applied motor torque [N m].
        """
        u = np.clip(np.asarray(command, dtype=float), -self.max_torque, self.max_torque)
        lo = (-self.max_momentum - h) / tick_s
        hi = (self.max_momentum - h) / tick_s
        return np.ascontiguousarray(np.minimum(np.maximum(u, np.minimum(lo, 0.0)), np.maximum(hi, 0.0)))

    def total_momentum_body(self, J, omega, h):
        """Total angular momentum J omega + A h in body axes.

        Parameters
        ----------
        J : ndarray, shape (N, 3, 3)
            Inertia [kg m^2].
        omega : ndarray, shape (N, 3)
            Body rate [rad/s].
        h : ndarray, shape (N, n_w)
            Spin momenta [N m s].

        Returns
        -------
        ndarray, shape (N, 3)
            Momentum [N m s].
        """
        return np.einsum("nij,nj->ni", J, omega) + h @ self.axes.T

    def kinetic_energy(self, J, omega, h):
        """Kinetic energy 1/2 omega.J omega + sum h_i^2 / (2 I_s,i).

        Parameters
        ----------
        J : ndarray, shape (N, 3, 3)
            Inertia [kg m^2].
        omega : ndarray, shape (N, 3)
            Body rate [rad/s].
        h : ndarray, shape (N, n_w)
            Spin momenta [N m s].

        Returns
        -------
        ndarray, shape (N,)
            Energy [J].
        """
        return 0.5 * np.einsum("ni,nij,nj->n", omega, J, omega) + np.sum(
            h * h / (2.0 * self.spin_inertia), axis=1)


def check_wheel_parameters(p):
    """Cross-parameter checks of the wheel parameters.

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters (`wheels.*`).

    Returns
    -------
    str or None
        A one-line error text, or None when consistent.
    """
    n = spin_axes(p["wheels.configuration"], p["wheels.pyramid_elevation_deg"]).shape[1]
    h0 = p["wheels.initial_momentum_Nms"]
    if n and len(h0) not in (1, n):
        return (f"parameter 'wheels.initial_momentum_Nms': must have 1 or {n} elements for "
                f"configuration {p['wheels.configuration']}")
    if n and any(abs(x) > p["wheels.max_momentum_Nms"] for x in h0):
        return "parameter 'wheels.initial_momentum_Nms': beyond wheels.max_momentum_Nms"
    return None


def wheel_demand(r_body_to_inertial, omega_body_rad_s, inertia_kg_m2, h_total_inertial_n_m_s, t_s):
    """Momentum and torque the wheels must supply so the body follows a given attitude history
    with no external torque (the gyrostat of the module docstring, solved for the wheels).

    The total angular momentum H is constant in inertial space; the wheels hold what the body
    does not, ``h_w = R_BI H - J w`` (body components), and from ``J w' = -w x (J w + h_w) -
    h_w'`` the body needs the torque ``tau = J w' + w x (J w + h_w)`` from the wheels, i.e. the
    wheels' momentum changes by ``h_w' = -tau`` (body-axes derivative; the motor torques of
    wheels with spin-axis matrix A are ``-A^+ tau``). ``w'`` by `numpy.gradient` over ``t_s``
    (second order inside, first order at the ends).

    Used on a planned programme (`stereo_planner.schedule.acquisition_demand`) and on a
    reference along a flown orbit (`sat_sim.stereo_analysis.program_demand`).

    Parameters
    ----------
    r_body_to_inertial : array_like, shape (M, 3, 3)
        Attitude matrices, body -> inertial components.
    omega_body_rad_s : array_like, shape (M, 3)
        Inertial angular velocity of the body, body axes [rad/s].
    inertia_kg_m2 : array_like, shape (3, 3)
        Body inertia J [kg m^2].
    h_total_inertial_n_m_s : array_like, shape (3,)
        Total angular momentum H, inertial components [N m s].
    t_s : array_like, shape (M,)
        Times [s], increasing.

    Returns
    -------
    h_w_n_m_s : ndarray, shape (M, 3)
        Wheels' total momentum, body axes [N m s].
    tau_n_m : ndarray, shape (M, 3)
        Torque the wheels exert on the body, body axes [N m] (``-h_w'``).
    """
    j = np.asarray(inertia_kg_m2, dtype=float)
    w = np.asarray(omega_body_rad_s, dtype=float)
    h_w = np.einsum("mji,j->mi", r_body_to_inertial, h_total_inertial_n_m_s) - w @ j.T
    dw = np.gradient(w, t_s, axis=0)
    tau = dw @ j.T + np.cross(w, w @ j.T + h_w)
    return h_w, tau
