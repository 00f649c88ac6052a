"""The simulation's orbit sources and epoch for the stereo planner (issue 17, item 2).

The planner propagates nothing itself: :class:`OrbitSource` wraps the propagators of
`sat_dynamics.orbits` (a TLE with SGP4 converted to the GCRS, `tle_state_gcrs`; a GCRS state vector
with point mass + J2..J4, `propagate_numerical`) together with the scenario epoch
(`sat_dynamics.timescales.Epoch`), exactly as the simulation's trajectory providers
(`sat_dynamics.real_world`) use them. Time t_s is SI seconds after the epoch everywhere.

:class:`OrbitEphemeris` samples a source once over a time window (default every 10 s) in the GCRS
and, with the epoch's Earth rotation (`Epoch.gcrs_to_itrs`, IAU 2006/2000A, polar motion zero), in
the ITRS, and interpolates position and velocity with cubic splines of each (scipy
`CubicSpline`, not-a-knot; at the default 10 s step: < 0.3 mm (3 mm in the end intervals) and
< 1e-4 m/s from SGP4 itself, tested). The GCRS -> ITRS matrix between nodes is the node's matrix turned about the ITRS z axis by the Earth
rotation angle's rate (the precession-nutation change over 10 s is < 1e-9 rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from sat_dynamics.orbits import (EARTH_ROTATION_RATE_RAD_S, EGM2008_MU_M3_S2, Tle, _r3,
                                 gcrs_to_itrs_state, propagate_numerical, tle_state_gcrs)
from sat_dynamics.timescales import Epoch

from .errors import StereoInputError

__all__ = ["OrbitSource", "OrbitEphemeris", "as_epoch"]


def as_epoch(epoch) -> Epoch:
    """An `Epoch` from an `Epoch` or an ISO 8601 UTC string.

    Parameters
    ----------
    epoch : Epoch or str
        The epoch, or e.g. ``"2026-03-20T12:00:00Z"``.

    Returns
    -------
    Epoch
        StereoInputError (one line) when the string is malformed.
    """
    if isinstance(epoch, Epoch):
        return epoch
    try:
        return Epoch.from_iso(epoch)
    except ValueError as exc:
        raise StereoInputError(str(exc)) from None


@dataclass(frozen=True, eq=False)
class OrbitSource:
    """An orbit of the simulation: a TLE (SGP4) or a GCRS state vector (J2..J4 numerical), and the
    scenario epoch (t = 0) with its DUT1.

    Construct with :meth:`from_tle` or :meth:`from_state_vector`.

    Parameters
    ----------
    kind : {'tle', 'state_vector'}
        Which orbit the source holds.
    epoch : Epoch
        The scenario epoch (t = 0).
    dut1_s : float, optional
        UT1 - UTC at the epoch [s].
    tle : Tle, optional
        The two-line element set (kind 'tle').
    r0_m : tuple of float, optional
        GCRS position at the epoch [m] (kind 'state_vector').
    v0_m_s : tuple of float, optional
        GCRS velocity at the epoch [m/s] (kind 'state_vector').
    mu_m3_s2 : float, optional
        Gravitational parameter [m^3/s^2] (kind 'state_vector').
    zonal_degree : int, optional
        Highest zonal term of the numerical propagation: 0 (point mass), 2, 3 or 4.
    """

    kind: str
    epoch: Epoch
    dut1_s: float = 0.0
    tle: Tle | None = None
    r0_m: tuple | None = None
    v0_m_s: tuple | None = None
    mu_m3_s2: float = EGM2008_MU_M3_S2
    zonal_degree: int = 2

    @classmethod
    def from_tle(cls, line1, line2, epoch, dut1_s=0.0):
        """Source of a two-line element set (parsed and checked by `orbits.Tle.parse`).

        Parameters
        ----------
        line1 : str or Tle
            First TLE line, or an already parsed `Tle` (then `line2` is ignored).
        line2 : str
            Second TLE line.
        epoch : Epoch or str
            The scenario epoch (t = 0), e.g. ``"2026-03-20T12:00:00Z"``.
        dut1_s : float, optional
            UT1 - UTC [s].

        Returns
        -------
        OrbitSource
            Kind 'tle'; StereoInputError (one line) for a malformed TLE.
        """
        try:
            tle = line1 if isinstance(line1, Tle) else Tle.parse(line1, line2)
        except ValueError as exc:
            raise StereoInputError(f"TLE: {exc}") from None
        return cls("tle", as_epoch(epoch), float(dut1_s), tle=tle)

    @classmethod
    def from_state_vector(cls, r0_m, v0_m_s, epoch, mu_m3_s2=EGM2008_MU_M3_S2, zonal_degree=2,
                          dut1_s=0.0):
        """Source of a GCRS state at the epoch, propagated with point mass + zonal terms.

        Parameters
        ----------
        r0_m : array_like, shape (3,)
            GCRS position at the epoch [m].
        v0_m_s : array_like, shape (3,)
            GCRS velocity at the epoch [m/s].
        epoch : Epoch or str
            The scenario epoch (t = 0), e.g. ``"2026-03-20T12:00:00Z"``.
        mu_m3_s2 : float, optional
            Gravitational parameter [m^3/s^2] (EGM2008 by default).
        zonal_degree : {0, 2, 3, 4}, optional
            Highest zonal term (0: point mass only).
        dut1_s : float, optional
            UT1 - UTC [s].

        Returns
        -------
        OrbitSource
            Kind 'state_vector'.
        """
        r0 = np.asarray(r0_m, dtype=float).reshape(-1)
        v0 = np.asarray(v0_m_s, dtype=float).reshape(-1)
        if r0.shape != (3,) or v0.shape != (3,) or not np.all(np.isfinite(np.r_[r0, v0])):
            raise StereoInputError("state vector: r0_m and v0_m_s must be finite 3-vectors")
        if zonal_degree not in (0, 2, 3, 4):
            raise StereoInputError(f"zonal_degree must be 0, 2, 3 or 4 (got {zonal_degree!r})")
        return cls("state_vector", as_epoch(epoch), float(dut1_s), r0_m=tuple(r0), v0_m_s=tuple(v0),
                   mu_m3_s2=float(mu_m3_s2), zonal_degree=int(zonal_degree))

    def state_gcrs(self, t_s):
        """Position [m] and velocity [m/s] in the GCRS at sorted times t_s >= 0, (M, 3) each,
        straight from the propagator (no interpolation).

        Parameters
        ----------
        t_s : array_like, shape (M,)
            Times after the epoch [s] (>= 0 for a state vector).

        Returns
        -------
        r_m : ndarray, shape (M, 3)
            Positions, GCRS [m].
        v_m_s : ndarray, shape (M, 3)
            Velocities, GCRS [m/s].
        """
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        if self.kind == "tle":
            try:
                return tle_state_gcrs(self.tle, self.epoch, t, self.dut1_s)
            except ValueError as exc:
                raise StereoInputError(str(exc)) from None
        if np.any(t < 0.0):
            raise StereoInputError("state-vector orbit: times before the epoch are not propagated")
        order = np.argsort(t, kind="stable")
        r, v = propagate_numerical(self.r0_m, self.v0_m_s, t[order], self.mu_m3_s2,
                                   zonal_degree=self.zonal_degree, rtol=1e-11)
        out_r, out_v = np.empty_like(r), np.empty_like(v)
        out_r[order], out_v[order] = r, v
        return out_r, out_v

    def gcrs_to_itrs(self, t_s):
        """GCRS -> ITRS matrices (M, 3, 3) of the epoch's Earth rotation (`Epoch.gcrs_to_itrs`).

        Parameters
        ----------
        t_s : array_like, shape (M,)
            Times after the epoch [s].

        Returns
        -------
        ndarray, shape (M, 3, 3)
            Rotation matrices GCRS -> ITRS.
        """
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        return np.reshape(self.epoch.gcrs_to_itrs(t, self.dut1_s), (t.size, 3, 3))


class OrbitEphemeris:
    """A source sampled over ``[t_start_s, t_end_s]`` and interpolated (see the module docstring).

    Parameters
    ----------
    source : OrbitSource
        The orbit and epoch.
    t_start_s, t_end_s : float
        Window [s after the epoch]; a state vector needs t_start_s >= 0.
    step_s : float, optional
        Node spacing [s] (<= 60 s; the interpolation error grows as step^4).
    """

    def __init__(self, source: OrbitSource, t_start_s: float, t_end_s: float, step_s: float = 10.0):
        t0, t1, h = float(t_start_s), float(t_end_s), float(step_s)
        if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
            raise StereoInputError(f"time window must be finite with end > start (got {t0!r}, {t1!r})")
        if not 0.0 < h <= 60.0:
            raise StereoInputError(f"ephemeris step must be in (0, 60] s (got {step_s!r})")
        n = int(math.ceil((t1 - t0) / h)) + 1
        self.source = source
        self.epoch = source.epoch
        self.t_start_s, self.t_end_s, self.step_s = t0, t0 + (n - 1) * h, h
        self.t_nodes_s = t0 + h * np.arange(n)
        r, v = source.state_gcrs(self.t_nodes_s)
        self.c_nodes = source.gcrs_to_itrs(self.t_nodes_s)
        ri, vi = gcrs_to_itrs_state(r, v, self.epoch, self.t_nodes_s, source.dut1_s)
        # position and velocity are splined separately: SGP4's velocity is not the exact time
        # derivative of its position (~2 cm/s apart), and the velocity the verification and
        # the simulation use is the propagator's own (it orients the orbital frame)
        self._gcrs = (CubicSpline(self.t_nodes_s, r, axis=0), CubicSpline(self.t_nodes_s, v, axis=0))
        self._itrs = CubicSpline(self.t_nodes_s, ri, axis=0)
        self._itrs_v = CubicSpline(self.t_nodes_s, vi, axis=0)
        self.earth_rate_rad_s = EARTH_ROTATION_RATE_RAD_S

    def _check(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.size and (t.min() < self.t_start_s - 1e-6 or t.max() > self.t_end_s + 1e-6):
            raise StereoInputError(f"time {t.min():.3f}..{t.max():.3f} s outside the ephemeris "
                                   f"window {self.t_start_s:.3f}..{self.t_end_s:.3f} s")
        return t

    def state_gcrs(self, t_s):
        """Interpolated GCRS position [m] and velocity [m/s], (M, 3) each.

        Parameters
        ----------
        t_s : array_like, shape (M,)
            Times after the epoch [s], inside the ephemeris window.

        Returns
        -------
        r_m : ndarray, shape (M, 3)
            Positions, GCRS [m].
        v_m_s : ndarray, shape (M, 3)
            Velocities, GCRS [m/s].
        """
        t = self._check(t_s)
        return self._gcrs[0](t), self._gcrs[1](t)

    def state_itrs(self, t_s):
        """Interpolated ITRS position [m] and velocity (C v - w x r, `orbits.gcrs_to_itrs_state`) [m/s], (M, 3) each.

        Parameters
        ----------
        t_s : array_like, shape (M,)
            Times after the epoch [s], inside the ephemeris window.

        Returns
        -------
        r_m : ndarray, shape (M, 3)
            Positions, ITRS [m].
        v_m_s : ndarray, shape (M, 3)
            Velocities, ITRS [m/s].
        """
        t = self._check(t_s)
        return self._itrs(t), self._itrs_v(t)

    def gcrs_to_itrs(self, t_s):
        """GCRS -> ITRS matrices (M, 3, 3): the nearest node's matrix turned by w_E (t - t_node).

        Parameters
        ----------
        t_s : array_like, shape (M,)
            Times after the epoch [s], inside the ephemeris window.

        Returns
        -------
        ndarray, shape (M, 3, 3)
            Rotation matrices GCRS -> ITRS.
        """
        t = self._check(t_s)
        k = np.clip(np.rint((t - self.t_start_s) / self.step_s).astype(int), 0, self.t_nodes_s.size - 1)
        return _r3(self.earth_rate_rad_s * (t - self.t_nodes_s[k])) @ self.c_nodes[k]
