"""B-dot detumbling law and magnetorquer saturation, with a leading run axis."""
import numpy as np

from .magnetic_laws import BDOT, MODE_NAMES
from .protocol import ControllerBase


def bdot_dipole(B_now_T, B_prev_T, dt_s, gain_Am2_s_per_T):
    """m = -k (B_k - B_{k-1}) / dt [A m^2]: opposes the change of the body-frame field, which
    dissipates rotational energy (the reference's law).

    Parameters
    ----------
    B_now_T : array_like, shape (N, 3)
        Measured field at tick k, body axes [T].
    B_prev_T : array_like, shape (N, 3)
        Measured field at tick k - 1 [T].
    dt_s : float
        Time between the samples [s] (the control period).
    gain_Am2_s_per_T : float
        Gain k [A m^2 s/T].

    Returns
    -------
    ndarray, shape (N, 3)
        Dipole [A m^2], body axes (before saturation).
    """
    return -gain_Am2_s_per_T * (np.asarray(B_now_T) - np.asarray(B_prev_T)) / dt_s


def saturate_dipole(m_Am2, limit_Am2, mode="clip"):
    """Limit each axis to +-limit: 'clip' per axis (the reference), or 'scale' the whole vector
    uniformly so the largest axis meets the limit (keeps the torque direction).

    Parameters
    ----------
    m_Am2 : array_like, shape (N, 3)
        Dipole [A m^2].
    limit_Am2 : float or array_like, shape (3,)
        Per-axis limit [A m^2].
    mode : {"clip", "scale"}, optional
        Saturation mode (ValueError otherwise).

    Returns
    -------
    ndarray, shape (N, 3)
        The saturated dipole [A m^2].
    """
    m = np.asarray(m_Am2, dtype=float)
    if mode == "clip":
        return np.clip(m, -limit_Am2, limit_Am2)
    if mode == "scale":
        peak = np.max(np.abs(m), axis=-1, keepdims=True)
        return m * np.minimum(1.0, limit_Am2 / np.where(peak > 0, peak, 1.0))
    raise ValueError(f"unknown saturation mode {mode!r}")


class BdotController(ControllerBase):
    """Stateful B-dot over N runs: zero dipole at the first sample (no previous field), then
    m_k = sat(-k (B_k - B_{k-1}) / T) held over [t_k, t_k + T). A `Controller`
    (sat_controller.protocol): it drives no wheel and follows no attitude program.

    Parameters
    ----------
    n_runs : int
        Number of runs N.
    period_s : float
        Control period T [s].
    gain : float
        Gain k [A m^2 s/T].
    limit : float
        Per-axis dipole limit [A m^2].
    saturation : {"clip", "scale"}, optional
        Saturation mode (`saturate_dipole`).
    """

    mode_names = MODE_NAMES

    def __init__(self, n_runs, period_s, gain, limit, saturation="clip"):
        self.period_s = period_s
        self.gain = gain
        self.limit = limit
        self.saturation = saturation
        self._prev = None
        self.n_runs = n_runs

    def reset(self):
        """Forget the previous field sample: the next step commands zero."""
        self._prev = None

    def step(self, B_meas_T):
        """One B-dot tick from the magnetometer sample.

        Parameters
        ----------
        B_meas_T : array_like, shape (N, 3)
            Measured field, body axes [T].

        Returns
        -------
        ndarray, shape (N, 3)
            Dipole [A m^2] held over the tick (zeros at the first sample).
        """
        B = np.array(B_meas_T, dtype=float).reshape(self.n_runs, 3)
        if self._prev is None:
            m = np.zeros_like(B)
        else:
            m = saturate_dipole(bdot_dipole(B, self._prev, self.period_s, self.gain), self.limit,
                                self.saturation)
        self._prev = B
        return m

    required_inputs = ("/sensors/magnetometer",)

    @property
    def mode(self):
        """Mode code of every run (BDOT = 4, sat_controller.magnetic_laws)."""
        return np.full(self.n_runs, BDOT, dtype=int)

    def step_measurements(self, meas):
        """The `Controller` tick (sat_controller.protocol).

        Parameters
        ----------
        meas : Mapping[str, ndarray]
            The tick's samples; only "magnetometer" (N, 3) [T] is read.

        Returns
        -------
        ndarray, shape (N, 3)
            Dipole [A m^2].
        """
        return self.step(meas["magnetometer"])

    @classmethod
    def from_parameters(cls, p, n_runs):
        """The B-dot law of the resolved controller parameters.

        Parameters
        ----------
        p : dict
            Resolved parameters (time.control_period_s, bdot.gain_Am2_s_per_T, dipole_limit_Am2,
            saturation).
        n_runs : int
            Number of runs N.

        Returns
        -------
        BdotController
            The law.
        """
        return cls(n_runs, p["time.control_period_s"], p["bdot.gain_Am2_s_per_T"],
                   p["dipole_limit_Am2"], p["saturation"])
