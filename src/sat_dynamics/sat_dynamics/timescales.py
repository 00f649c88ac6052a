"""Time scales and the GCRS <-> ITRS rotation for real-world scenarios (issue 14, item 1).

A scenario's epoch (UTC, ISO 8601) is the single time anchor. Simulation time ``t_s`` is the
number of SI seconds elapsed since the epoch (the seconds a TAI clock counts), so

- TAI = TAI(epoch) + t_s exactly, TT = TAI + 32.184 s;
- UTC = the UTC label of that TAI instant: if a leap second is inserted inside a run, UTC lags
  ``epoch + t_s`` by one second after it (23:59:60 is a valid UTC label during the leap second);
- UT1 = UTC + DUT1 at the epoch, with DUT1 (UT1 - UTC, |DUT1| < 0.9 s) a scenario parameter
  that defaults to 0 (there is no Earth-orientation data offline); over the run UT1 advances
  with t_s, i.e. UT1 - TAI is held at its epoch value (the true drift of UT1 - TAI is 1-3 ms a
  day). UT1 is therefore continuous across a leap second inside a run, where DUT1 jumps by +1 s
  as it does in reality.

Frames (project-wide decision, docs/environment_models.md "Time and frames"): the inertial frame
of real-world scenarios is the GCRS (axes within 0.02 arcsec of J2000); the Earth-fixed frame is
the ITRS with polar motion taken as zero; precession-nutation IAU 2006/2000A. pyerfa (the ERFA C
library, the IAU SOFA algorithms) is the implementation; astropy is the reference in the tests.

Leap seconds come from ERFA's built-in table (last entry 2017-01-01, TAI - UTC = 37 s). ERFA
flags UTC dates more than five years after its release as "dubious year": no leap second has
been announced since 2017, so the table is used as it is and that warning is silenced here.
"""
from dataclasses import dataclass, field
import datetime
import math
import re
import warnings

import erfa
import numpy as np

SECONDS_PER_DAY = 86400.0
TT_MINUS_TAI_S = 32.184
EPOCH_YEAR_MIN = 1960
EPOCH_YEAR_MAX = 2100

_ISO_RE = re.compile(
    r"^(\d{4})-(\d{2})-(\d{2})[T ](\d{2}):(\d{2})(?::(\d{2}(?:\.\d*)?))?\s*(Z|[+-]\d{2}:?\d{2})?$")


class _Quiet:
    """Silence ERFA's 'dubious year' warning (see the module docstring)."""

    def __enter__(self):
        self._cm = warnings.catch_warnings()
        self._cm.__enter__()
        warnings.simplefilter("ignore", erfa.ErfaWarning)

    def __exit__(self, *exc):
        return self._cm.__exit__(*exc)


def _offsets(t_s):
    return np.asarray(t_s, dtype=float)


@dataclass(frozen=True)
class Epoch:
    """A UTC instant, the anchor of a run's time t_s [SI s].

    Construct with `Epoch.from_iso` or `Epoch.from_jd_utc`.

    Parameters
    ----------
    jd_utc1, jd_utc2 : float
        Two-part UTC quasi Julian date in ERFA's convention (jd_utc1 + jd_utc2; jd_utc1 is the
        midnight-based day number, jd_utc2 the fraction of the UTC day).
    iso : str
        Canonical ISO 8601 label, ``YYYY-MM-DDTHH:MM:SS.ssssssZ`` (derived when empty).
    """

    jd_utc1: float
    jd_utc2: float
    iso: str = field(default="", compare=False)
    _tai: tuple = field(default=(0.0, 0.0), init=False, repr=False, compare=False)
    _tai_minus_utc_s: float = field(default=0.0, init=False, repr=False, compare=False)

    def __post_init__(self):
        for v in (self.jd_utc1, self.jd_utc2):
            if not math.isfinite(v):
                raise ValueError(f"epoch: non-finite Julian date {v!r}")
        with _Quiet():
            iy, im, iday, fd = erfa.jd2cal(self.jd_utc1, self.jd_utc2)
            if not EPOCH_YEAR_MIN <= int(iy) <= EPOCH_YEAR_MAX:
                raise ValueError(f"epoch: year {int(iy)} outside {EPOCH_YEAR_MIN}..{EPOCH_YEAR_MAX}")
            tai = erfa.utctai(self.jd_utc1, self.jd_utc2)
            dat = erfa.dat(iy, im, iday, fd)                    # TAI - UTC at the epoch [s]
            if not self.iso:
                y, m, d, hmsf = erfa.d2dtf("UTC", 6, self.jd_utc1, self.jd_utc2)
                h, mi, sec, f = (int(x) for x in hmsf)
                object.__setattr__(self, "iso", f"{int(y):04d}-{int(m):02d}-{int(d):02d}T"
                                                f"{h:02d}:{mi:02d}:{sec:02d}.{f:06d}Z")
        object.__setattr__(self, "_tai", (float(tai[0]), float(tai[1])))
        object.__setattr__(self, "_tai_minus_utc_s", float(dat))

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_iso(cls, text):
        """Parse an ISO 8601 UTC instant, e.g. ``"2026-03-20T12:00:00Z"``.

        Accepts ``T`` or a space between date and time, optional seconds with a fraction, and
        a ``Z`` or ``+00:00`` suffix (no suffix: UTC). Seconds = 60 is accepted only inside a
        leap second. Raises ValueError (one line) for anything else, and for years outside
        1960..2100 (UTC before 1960 is not defined; ERFA's leap-second table ends in 2017).

        Parameters
        ----------
        text : str
            The ISO 8601 instant.

        Returns
        -------
        Epoch
            The instant.
        """
        s = str(text).strip()
        m = _ISO_RE.match(s)
        if m is None:
            raise ValueError(f"epoch {text!r}: not an ISO 8601 UTC date-time (YYYY-MM-DDTHH:MM:SSZ)")
        y, mo, d, h, mi = (int(m.group(k)) for k in range(1, 6))
        sec = float(m.group(6) or 0.0)
        zone = m.group(7)
        if zone not in (None, "Z") and zone.replace(":", "")[1:] != "0000":
            raise ValueError(f"epoch {text!r}: time zone {zone} is not UTC (use Z)")
        if not EPOCH_YEAR_MIN <= y <= EPOCH_YEAR_MAX:
            raise ValueError(f"epoch {text!r}: year {y} outside {EPOCH_YEAR_MIN}..{EPOCH_YEAR_MAX}")
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", erfa.ErfaWarning)
                j1, j2 = erfa.dtf2d("UTC", y, mo, d, h, mi, sec)
        except erfa.ErfaError as exc:
            raise ValueError(f"epoch {text!r}: invalid date or time ({exc})") from None
        if any("end of day" in str(w.message) for w in caught):
            raise ValueError(f"epoch {text!r}: second {sec:g} is past the end of that UTC day "
                             "(60 only inside a leap second)")
        return cls(float(j1), float(j2))

    @classmethod
    def from_jd_utc(cls, jd1, jd2=0.0):
        """Epoch from a two-part UTC (quasi) Julian date, ERFA convention.

        Parameters
        ----------
        jd1, jd2 : float
            The two parts (jd1 + jd2; jd2 may be 0).

        Returns
        -------
        Epoch
            The instant.
        """
        return cls(float(jd1), float(jd2))

    # ------------------------------------------------------------------ time scales
    def jd_tai(self, t_s):
        """Two-part TAI Julian date at t_s [s] after the epoch.

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.

        Returns
        -------
        jd1 : float
            First part (the epoch's).
        jd2 : float or ndarray
            Second part, shaped like t_s [d].
        """
        t = _offsets(t_s)
        return self._tai[0], self._tai[1] + t / SECONDS_PER_DAY

    def jd_tt(self, t_s):
        """Two-part TT Julian date (TT = TAI + 32.184 s).

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.

        Returns
        -------
        jd1, jd2 : float, float or ndarray
            The two parts (as `jd_tai`).
        """
        t = _offsets(t_s)
        return self._tai[0], self._tai[1] + (t + TT_MINUS_TAI_S) / SECONDS_PER_DAY

    def jd_utc(self, t_s):
        """Two-part UTC quasi Julian date (ERFA convention) of TAI(epoch) + t_s; arrays like t_s.

        Leap seconds inside the run are applied: after an inserted leap second the UTC label is
        one second behind epoch + t_s.

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.

        Returns
        -------
        jd1, jd2 : float or ndarray
            The two parts, shaped like t_s.
        """
        a, b = self.jd_tai(t_s)
        with _Quiet():
            u1, u2 = erfa.taiutc(a, b)
        return u1, u2

    def jd_ut1(self, t_s, dut1_s=0.0):
        """Two-part UT1 Julian date: UT1(epoch) = UTC(epoch) + dut1_s, then UT1 - TAI constant
        over the run (continuous across a leap second; see the module docstring).

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.
        dut1_s : float, optional
            UT1 - UTC at the epoch [s].

        Returns
        -------
        jd1, jd2 : float, float or ndarray
            The two parts (as `jd_tai`).
        """
        a, b = self.jd_tai(t_s)
        return a, b + (float(dut1_s) - self._tai_minus_utc_s) / SECONDS_PER_DAY

    def decimal_year(self, t_s):
        """UTC decimal year (year + fraction of that calendar year elapsed), as field models
        (IGRF, WMM) take it.

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.

        Returns
        -------
        float or ndarray
            Decimal year, shaped like t_s.
        """
        u1, u2 = self.jd_utc(t_s)
        with _Quiet():
            iy, _, _, _ = erfa.jd2cal(u1, u2)
            a1, a2 = erfa.cal2jd(iy, 1, 1)
            b1, b2 = erfa.cal2jd(iy + 1, 1, 1)
        return iy + ((u1 - a1) + (u2 - a2)) / ((b1 - a1) + (b2 - a2))

    def datetime_utc(self, t_s):
        """UTC labels as timezone-aware `datetime.datetime` (microseconds), object array like
        t_s (a 0-d array for a scalar). A label inside a leap second (23:59:60.x) cannot be a
        datetime: it is clamped to 23:59:59.999999.

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.

        Returns
        -------
        ndarray of datetime.datetime
            UTC labels, shaped like t_s.
        """
        labels = self.datetime64_utc(t_s)
        out = np.empty(labels.shape, dtype=object)
        flat = out.reshape(-1)
        for k, d in enumerate(labels.reshape(-1).astype(datetime.datetime)):
            flat[k] = d.replace(tzinfo=datetime.timezone.utc)
        return out

    def datetime64_utc(self, t_s):
        """The labels of `datetime_utc` as numpy datetime64[us] (naive UTC), array like t_s,
        built without a Python loop (NRLMSIS takes one per table node).

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.

        Returns
        -------
        ndarray of datetime64[us]
            Naive UTC labels, shaped like t_s.
        """
        u1, u2 = self.jd_utc(t_s)
        with _Quiet():
            y, mo, d, hmsf = erfa.d2dtf("UTC", 6, u1, u2)
        y, mo, d = np.atleast_1d(y), np.atleast_1d(mo), np.atleast_1d(d)
        hmsf = np.reshape(hmsf, (-1,))            # structured: hours, minutes, seconds, fraction
        h, mi, sec, frac = (hmsf[name].astype(np.int64) for name in hmsf.dtype.names)
        leap = sec >= 60
        sec = np.where(leap, 59, sec)
        frac = np.where(leap, 999999, frac)
        month = (np.asarray(y, dtype=np.int64) - 1970) * 12 + (np.asarray(mo, dtype=np.int64) - 1)
        day = month.astype("datetime64[M]").astype("datetime64[D]") + (np.asarray(d, dtype=np.int64) - 1)
        us = ((h * 60 + mi) * 60 + sec) * 1_000_000 + frac
        return (day.astype("datetime64[us]") + us.astype("timedelta64[us]")).reshape(np.shape(u2))

    # ------------------------------------------------------------------ Earth rotation
    def earth_rotation_angle_rad(self, t_s, dut1_s=0.0):
        """Earth rotation angle (IAU 2000, erfa.era00 of UT1) [rad] in [0, 2 pi).

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.
        dut1_s : float, optional
            UT1 - UTC at the epoch [s].

        Returns
        -------
        float or ndarray
            ERA [rad], shaped like t_s.
        """
        return erfa.era00(*self.jd_ut1(t_s, dut1_s))

    def gmst_rad(self, t_s, dut1_s=0.0):
        """Greenwich mean sidereal time (IAU 2006, erfa.gmst06 of UT1 and TT) [rad] in [0, 2 pi).

        Parameters
        ----------
        t_s : float or ndarray
            SI seconds after the epoch.
        dut1_s : float, optional
            UT1 - UTC at the epoch [s].

        Returns
        -------
        float or ndarray
            GMST [rad], shaped like t_s.
        """
        u1, u2 = self.jd_ut1(t_s, dut1_s)
        t1, t2 = self.jd_tt(t_s)
        return erfa.gmst06(u1, u2, t1, t2)

    def gcrs_to_itrs(self, t_s, dut1_s=0.0, interpolation_step_s=600.0):
        """GCRS -> ITRS rotation matrices (M, 3, 3) (a 3x3 for scalar t_s): r_itrs = C r_gcrs.

        C = W R3(ERA) Q as erfa.c2t06a (IAU 2006/2000A precession-nutation, CIO based) with
        polar motion xp = yp = 0 (W = R3(-s'), the TIO locator only).

        Parameters
        ----------
        t_s : float or (M,) array, seconds after the epoch.
        dut1_s : UT1 - UTC at the epoch [s].
        interpolation_step_s : float or None
            The celestial-to-intermediate matrix Q (erfa.c2i06a, the 1365-term nutation series:
            ~120 us a call) is evaluated on a grid of this step [s] (only the grid nodes that
            bracket a requested time) and interpolated linearly element by element; ERA and
            s' are exact at every time. At 600 s the interpolation error is < 2e-12 rad
            (0.01 mm at 7000 km; the fastest nutation terms, 0.2 arcsec over 13.7 days, set
            it). None: erfa.c2t06a at every time.

        Returns
        -------
        ndarray, shape (M, 3, 3) or (3, 3)
            C(t) for every time.
        """
        t = np.asarray(t_s, dtype=float)
        u1, u2 = self.jd_ut1(t, dut1_s)
        t1, t2 = self.jd_tt(t)
        if interpolation_step_s is None or t.size < 4:
            return erfa.c2t06a(t1, t2, u1, u2, 0.0, 0.0)
        h = float(interpolation_step_s)
        x = t.ravel() / h
        k = np.floor(x)
        nodes, inv = np.unique(np.concatenate([k, k + 1.0]), return_inverse=True)
        q = erfa.c2i06a(*self.jd_tt(nodes * h))
        q0, q1 = q[inv[:x.size]], q[inv[x.size:]]
        w = (x - k)[:, None, None]
        rc2i = (q0 + w * (q1 - q0)).reshape(t.shape + (3, 3))
        rpom = erfa.pom00(0.0, 0.0, erfa.sp00(t1, t2))
        return erfa.c2tcio(rc2i, erfa.era00(u1, u2), rpom)


def check_rotation_angle(epoch, angle_deg, tolerance_deg=0.01, dut1_s=0.0):
    """Check a scenario's typed Earth rotation angle at the epoch against the GMST computed
    from the epoch (erfa.gmst06, UT1 = UTC + dut1_s).

    Parameters
    ----------
    epoch : Epoch or str
        The scenario's epoch (an ISO string is parsed with `Epoch.from_iso`).
    angle_deg : float
        The typed angle (``earth.rotation_angle_at_epoch_deg``) [deg].
    tolerance_deg : float
        Largest accepted difference [deg] (wrapped to [-180, 180)). The papers' scenarios type
        358.0342 deg for 2026-03-20T12:00:00Z from the linear GMST formula; erfa.gmst06 gives
        358.034161 deg there (3.9e-5 deg difference); the Earth rotation angle (ERA, which
        omits the equinox's accumulated precession) is 0.336 deg away. The default 0.01 deg
        accepts the typed value and any |DUT1| <= 0.9 s (0.0038 deg) and rejects ERA for GMST.
    dut1_s : float
        UT1 - UTC at the epoch [s].

    Returns
    -------
    float
        The computed GMST at the epoch [deg].

    Raises
    ------
    ValueError
        One line naming both angles when they differ by more than tolerance_deg.
    """
    ep = epoch if isinstance(epoch, Epoch) else Epoch.from_iso(epoch)
    gmst_deg = math.degrees(float(ep.gmst_rad(0.0, dut1_s)))
    diff = (float(angle_deg) - gmst_deg + 180.0) % 360.0 - 180.0
    if not abs(diff) <= tolerance_deg:
        raise ValueError(
            f"earth.rotation_angle_at_epoch_deg = {float(angle_deg):.6f} is inconsistent with the "
            f"epoch {ep.iso}: GMST there is {gmst_deg:.6f} deg (difference {diff:+.6f} deg, "
            f"tolerance {tolerance_deg} deg)")
    return gmst_deg
