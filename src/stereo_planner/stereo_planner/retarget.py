"""Retarget capability W(angle) and the two-segment retarget slew profile.

* :class:`RetargetTable` is the pitch-retarget time table theta_i -> t_i of [B, eq. (1)],
  interpolated with the "parabolic run-out" cubic spline (MathCAD ``pspline``).
* :func:`bang_bang_retarget_table` is the default table (reconstruction B-3): a time-optimal
  rest-to-rest slew (constant acceleration, then constant deceleration) scaled to the paper's
  70 deg in 45 s.
* :func:`retarget_slew_profile` is the two-segment constant-acceleration profile used for every
  channel between the two images [B, eq. (59)-(77)], reconstruction B-15.

Angles are in radians here; the paper's W takes degrees, which only changes the abscissa unit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import StereoInputError

__all__ = [
    "RetargetTable",
    "bang_bang_retarget_table",
    "slew_accelerations",
    "retarget_slew_profile",
    "DEFAULT_TABLE_ANGLES_DEG",
]

#: Angles of the default table [B-3]: 0, 1, 2, 5, 10, 15 ... 70 deg.
DEFAULT_TABLE_ANGLES_DEG = (0.0, 1.0, 2.0, 5.0) + tuple(float(a) for a in range(10, 71, 5))


def _parabolic_runout_second_derivatives(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Knot second derivatives M of the cubic spline with S''(x0)=S''(x1), S''(xN)=S''(xN-1).

    This is MathCAD's ``pspline`` end condition [B, eq. (1)]: the spline is a parabola on the
    first and the last interval. Two knots give a straight line.
    """
    n = x.size
    if n == 2:
        return np.zeros(2)
    h = np.diff(x)
    a = np.zeros((n, n))
    b = np.zeros(n)
    a[0, 0], a[0, 1] = 1.0, -1.0
    a[-1, -1], a[-1, -2] = 1.0, -1.0
    for k in range(1, n - 1):
        a[k, k - 1] = h[k - 1]
        a[k, k] = 2.0 * (h[k - 1] + h[k])
        a[k, k + 1] = h[k]
        b[k] = 6.0 * ((y[k + 1] - y[k]) / h[k] - (y[k] - y[k - 1]) / h[k - 1])
    return np.linalg.solve(a, b)


@dataclass(frozen=True)
class RetargetTable:
    """Retarget time W(angle) from a table, spline-interpolated as in [B, eq. (1)].

    Calling the table, ``W(q_rad)``, evaluates the parabolic run-out cubic spline (vectorised);
    angles outside ``[angles_rad[0], angles_rad[-1]]`` give NaN (beyond the table: the planner
    reports that as infeasible instead of extrapolating).

    Parameters
    ----------
    angles_rad : sequence of float
        Retarget angles, strictly ascending, >= 0 [rad].
    times_s : sequence of float
        Retarget times for those angles, >= 0 [s].
    """

    angles_rad: tuple
    times_s: tuple
    _m: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        try:
            q = np.asarray(self.angles_rad, dtype=float).ravel()
            t = np.asarray(self.times_s, dtype=float).ravel()
        except (TypeError, ValueError) as exc:
            raise StereoInputError(f"retarget table: values must be numbers ({exc})") from None
        if q.size != t.size:
            raise StereoInputError(
                f"retarget table: {q.size} angles but {t.size} times (need equal lengths)")
        if q.size < 2:
            raise StereoInputError("retarget table: need at least 2 points")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(t))):
            raise StereoInputError("retarget table: angles and times must be finite (NaN/inf given)")
        if np.any(np.diff(q) <= 0.0):
            raise StereoInputError("retarget table: angles must be strictly ascending (unsorted W table)")
        if q[0] < 0.0 or np.any(t < 0.0):
            raise StereoInputError("retarget table: angles and times must be >= 0")
        object.__setattr__(self, "angles_rad", tuple(q.tolist()))
        object.__setattr__(self, "times_s", tuple(t.tolist()))
        object.__setattr__(self, "_m", _parabolic_runout_second_derivatives(q, t))

    @property
    def max_angle_rad(self) -> float:
        """Largest tabulated retarget angle [rad]; W is undefined beyond it."""
        return self.angles_rad[-1]

    def __call__(self, q_rad):
        """W(q): retarget time [s] for retarget angle ``q_rad`` [rad], [B, eq. (1)]."""
        x = np.asarray(self.angles_rad)
        y = np.asarray(self.times_s)
        m = self._m
        q = np.asarray(q_rad, dtype=float)
        k = np.clip(np.searchsorted(x, q, side="right") - 1, 0, x.size - 2)
        x0, x1 = x[k], x[k + 1]
        h = x1 - x0
        a, b = x1 - q, q - x0
        s = (m[k] * a**3 + m[k + 1] * b**3) / (6.0 * h) \
            + (y[k] / h - m[k] * h / 6.0) * a + (y[k + 1] / h - m[k + 1] * h / 6.0) * b
        eps = 1e-12 * max(1.0, x[-1])
        s = np.where((q < x[0] - eps) | (q > x[-1] + eps) | np.isnan(q), np.nan, s)
        return s if s.ndim else float(s)

    def to_dict(self) -> dict:
        """Table in degrees and seconds (for JSON output).

        Returns
        -------
        dict
            {"angles_deg": list of float, "times_s": list of float}.
        """
        return {"angles_deg": [math.degrees(a) for a in self.angles_rad],
                "times_s": list(self.times_s)}


def bang_bang_retarget_table(ref_angle_rad: float = math.radians(70.0), ref_time_s: float = 45.0,
                             angles_rad=None) -> RetargetTable:
    """Default retarget table: time-optimal rest-to-rest slew, reconstruction B-3.

    A bang-bang slew with constant acceleration magnitude alpha over two equal halves takes
    ``t(q) = 2 sqrt(q / alpha)``; alpha is chosen so that ``ref_angle_rad`` takes ``ref_time_s``
    (paper: 70 deg in 45 s, alpha = 0.13827 deg/s^2), hence ``t(q) = ref_time_s sqrt(q / ref_angle)``.

    Parameters
    ----------
    ref_angle_rad : float, optional
        Reference retarget angle [rad] (default 70 deg).
    ref_time_s : float, optional
        Its retarget time [s] (default 45 s).
    angles_rad : array_like, optional
        Table angles [rad]; default 0, 1, 2, 5, 10, 15 ... 70 deg scaled to the reference angle.

    Returns
    -------
    RetargetTable
        The table W of [B, eq. (1)].
    """
    if not (math.isfinite(ref_angle_rad) and ref_angle_rad > 0.0):
        raise StereoInputError(f"retarget reference angle must be > 0 rad (got {ref_angle_rad!r})")
    if not (math.isfinite(ref_time_s) and ref_time_s > 0.0):
        raise StereoInputError(f"retarget reference time must be > 0 s (got {ref_time_s!r})")
    if angles_rad is None:
        scale = ref_angle_rad / math.radians(70.0)
        angles_rad = [math.radians(a) * scale for a in DEFAULT_TABLE_ANGLES_DEG]
    q = np.asarray(angles_rad, dtype=float)
    return RetargetTable(tuple(q.tolist()), tuple((ref_time_s * np.sqrt(np.maximum(q, 0.0) / ref_angle_rad)).tolist()))


def slew_accelerations(delta_rad, duration_s, rate_start_rad_s, rate_end_rad_s):
    """Accelerations (a1, a2) of the two-segment retarget [B, eq. (59), (66), (73)], B-15.

    ``a1 = 4 d / T^2 - (w_k + 3 w_n) / T`` on the first half and ``a2 = -4 d / T^2 + (3 w_k + w_n) / T``
    on the second half meet the end angle ``chi0 + d`` and the end rate ``w_k`` exactly.

    Parameters
    ----------
    delta_rad : array_like
        Angle change d of the channel [rad].
    duration_s : array_like
        Retarget duration T = T_2 [s].
    rate_start_rad_s, rate_end_rad_s : array_like
        Start rate w_n and end rate w_k [rad/s].

    Returns
    -------
    a1, a2 : ndarray
        Accelerations of the first and the second half [rad/s^2].
    """
    d = np.asarray(delta_rad, dtype=float)
    T = np.asarray(duration_s, dtype=float)
    wn = np.asarray(rate_start_rad_s, dtype=float)
    wk = np.asarray(rate_end_rad_s, dtype=float)
    a1 = 4.0 * d / T**2 - (wk + 3.0 * wn) / T
    a2 = -4.0 * d / T**2 + (3.0 * wk + wn) / T
    return a1, a2


def retarget_slew_profile(t_s, t_start_s, duration_s, angle_start_rad, angle_end_rad,
                          rate_start_rad_s=0.0, rate_end_rad_s=0.0):
    """Angle, rate and acceleration of the two-segment retarget at given times.

    [B, eq. (59)-(63)] for pitch, (66)-(70) roll, (73)-(77) yaw, as reconstructed in B-15: the
    acceleration is ``a1`` for ``t <= t_start + T/2`` and ``a2`` after; angle and rate are
    continuous at both ends and at the switch. Times outside ``[t_start, t_start + T]`` are
    evaluated on the nearest parabola (extrapolated).

    Parameters
    ----------
    t_s : array_like
        Evaluation times [s], any shape.
    t_start_s : float
        Start of the retarget t_k1 [s].
    duration_s : float
        Duration T = T_2 [s], > 0.
    angle_start_rad, angle_end_rad : float
        Angle at the end of image 1 and at the start of image 2 [rad].
    rate_start_rad_s, rate_end_rad_s : float, optional
        Rates at the two ends [rad/s] (default 0).

    Returns
    -------
    angle_rad, rate_rad_s, accel_rad_s2 : ndarray
        Same shape as ``t_s``; [rad], [rad/s], [rad/s^2].
    """
    t = np.asarray(t_s, dtype=float)
    T = float(duration_s)
    if not (math.isfinite(T) and T > 0.0):
        raise StereoInputError(f"duration_s must be > 0 s (got {duration_s!r})")
    chi0 = float(angle_start_rad)
    wn, wk = float(rate_start_rad_s), float(rate_end_rad_s)
    a1, a2 = slew_accelerations(float(angle_end_rad) - chi0, T, wn, wk)
    t_mid = t_start_s + T / 2.0                      # t_r2 of (60), B-11
    rate_mid = wn + a1 * T / 2.0                     # (60), (67), (74)
    angle_mid = chi0 + wn * T / 2.0 + a1 * T**2 / 8.0  # (61), (68), (75)
    first = t <= t_mid
    d1 = t - t_start_s
    d2 = t - t_mid
    acc = np.where(first, a1, a2)
    rate = np.where(first, wn + a1 * d1, rate_mid + a2 * d2)
    angle = np.where(first, chi0 + wn * d1 + 0.5 * a1 * d1**2,
                     angle_mid + rate_mid * d2 + 0.5 * a2 * d2**2)
    return angle, rate, acc
