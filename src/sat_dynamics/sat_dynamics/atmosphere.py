"""Real atmosphere: NRLMSIS 2.1 total mass density through `pymsis`, the space weather that drives
it, WGS-84 geodetic coordinates of an Earth-fixed position, and the flow velocity relative to the
co-rotating atmosphere.

ROS-agnostic and vectorised over points. The space-weather indices are always passed to pymsis
explicitly (constant per scenario, or looked up in a daily file), so pymsis never reads or
downloads its own space-weather file at run time.

Conventions
-----------
* Dates: ``numpy.datetime64`` (any unit, UTC) or UTC Julian dates (float). NRLMSIS takes the day
  of year and the UT seconds; pymsis truncates the time to whole seconds.
* Geodetic latitude/longitude/height on the WGS-84 ellipsoid (what NRLMSIS expects); degrees and
  km only at the pymsis call, radians and metres everywhere else.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field

import numpy as np

from .attitude import cross

# WGS-84 defining constants (NIMA TR8350.2)
WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
WGS84_EARTH_RATE_RAD_S = 7.2921150e-5   # WGS-84 / IERS nominal mean angular velocity

NRLMSIS_VERSION = 2.1
_JD_UNIX_EPOCH = 2440587.5

# ECSS-E-ST-10-04C (15 Nov 2008), Table 6-3 "reference fixed index values", long-term (>= 27 days)
# levels: low, moderate and high solar activity, each with the 81-day mean equal to the daily
# F10.7. The same table's short-term high values (F10.7 = 300, Ap = 240) are not for combination
# with a long-term mean, so they are not offered as a preset.
_PRESETS = {
    "solar_min": (65.0, 65.0, 0.0),
    "moderate": (140.0, 140.0, 15.0),
    "solar_max": (250.0, 250.0, 45.0),
}
_F107_RANGE_SFU = (0.0, 1000.0)
_AP_RANGE = (0.0, 400.0)
FILE_COLUMNS = ("date", "f107_sfu", "f107a_sfu", "ap")


def _as_datetime64_ns(dates):
    """UTC dates as datetime64[ns], from datetime64 of any unit or from UTC Julian dates."""
    a = np.atleast_1d(np.asarray(dates))
    if np.issubdtype(a.dtype, np.datetime64):
        return a.astype("datetime64[ns]")
    if np.issubdtype(a.dtype, np.number):
        ns = np.rint((a.astype(np.float64) - _JD_UNIX_EPOCH) * 86400.0e9).astype(np.int64)
        return ns.astype("datetime64[ns]")
    return a.astype("datetime64[ns]")


def _check_index(name, value, lo, hi):
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"space weather: {name} = {value!r} outside [{lo:g}, {hi:g}]")


@dataclass(frozen=True)
class SpaceWeather:
    """Solar and geomagnetic activity indices that drive NRLMSIS.

    Either constant (``f107_sfu``, ``f107a_sfu``, ``ap``) or a daily table read by
    :meth:`from_file`, in which case the constants are unused and :meth:`indices` looks the values
    up per date.

    Parameters
    ----------
    f107_sfu : float
        Daily 10.7 cm solar radio flux F10.7 of the previous day [sfu = 1e-22 W m^-2 Hz^-1].
    f107a_sfu : float
        81-day centred mean of F10.7 [sfu].
    ap : float
        Daily planetary geomagnetic index Ap [-] (NRLMSIS daily-Ap mode).
    source : str, optional
        Where the indices come from ("constant", "preset:NAME", "file:PATH"), for reports.
    _day0 : numpy.datetime64, optional
        First day of a file's table (set by `from_file`, None for constants).
    _table : ndarray, shape (D, 3), optional
        A file's (F10.7, F10.7a, Ap) per day from `_day0`, NaN for a missing day (set by
        `from_file`).
    """

    f107_sfu: float
    f107a_sfu: float
    ap: float
    source: str = "constant"
    _day0: np.datetime64 = field(default=None, repr=False, compare=False)
    _table: np.ndarray = field(default=None, repr=False, compare=False)   # (D, 3) per day

    def __post_init__(self):
        _check_index("f107_sfu", float(self.f107_sfu), *_F107_RANGE_SFU)
        _check_index("f107a_sfu", float(self.f107a_sfu), *_F107_RANGE_SFU)
        _check_index("ap", float(self.ap), *_AP_RANGE)

    @classmethod
    def preset(cls, name):
        """Preset activity level: ``solar_min`` (65, 65, 0), ``moderate`` (140, 140, 15) or
        ``solar_max`` (250, 250, 45) as (F10.7, F10.7a, Ap): the long-term low, moderate and
        high levels of ECSS-E-ST-10-04C Table 6-3.

        Parameters
        ----------
        name : str
            "solar_min", "moderate" or "solar_max" (ValueError otherwise).

        Returns
        -------
        SpaceWeather
            Constant indices of the preset.
        """
        if name not in _PRESETS:
            raise ValueError(f"space weather: unknown preset {name!r} (one of {', '.join(_PRESETS)})")
        f, fa, ap = _PRESETS[name]
        return cls(f, fa, ap, source=f"preset:{name}")

    @classmethod
    def from_file(cls, path):
        """Read a daily space-weather CSV.

        Columns (header line required, in this order): ``date`` (UTC day, ISO ``YYYY-MM-DD``),
        ``f107_sfu`` (observed F10.7 of that day [sfu]), ``f107a_sfu`` (81-day mean of F10.7
        centred on that day [sfu]), ``ap`` (daily Ap of that day). Lines starting with ``#`` are
        comments. Days must be strictly increasing; a missing day is allowed in the file but any
        date whose lookup needs it is an error (see :meth:`indices`).

        Parameters
        ----------
        path : str or path-like
            The CSV file.

        Returns
        -------
        SpaceWeather
            The table's indices (the constants are the first day's).

        Raises
        ------
        ValueError
            One line naming the file, the line and the problem.
        """
        days, rows = [], []
        try:
            with open(path, newline="") as fh:
                lines = [(n, ln) for n, ln in enumerate(fh, 1) if ln.strip() and not ln.lstrip().startswith("#")]
        except OSError as exc:
            raise ValueError(f"space-weather file {path}: {exc.strerror or exc}") from None
        if not lines:
            raise ValueError(f"space-weather file {path}: empty")
        header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
        if tuple(header) != FILE_COLUMNS:
            raise ValueError(f"space-weather file {path}: header must be {','.join(FILE_COLUMNS)}, got {','.join(header)}")
        for n, ln in lines[1:]:
            cells = [c.strip() for c in next(csv.reader([ln]))]
            if len(cells) != 4:
                raise ValueError(f"space-weather file {path}:{n}: expected 4 columns, got {len(cells)}")
            try:
                day = np.datetime64(cells[0], "D")
                vals = [float(c) for c in cells[1:]]
            except ValueError:
                raise ValueError(f"space-weather file {path}:{n}: unparsable line {ln.strip()!r}") from None
            for name, v, rng in zip(FILE_COLUMNS[1:], vals, (_F107_RANGE_SFU, _F107_RANGE_SFU, _AP_RANGE)):
                if not (math.isfinite(v) and rng[0] <= v <= rng[1]):
                    raise ValueError(f"space-weather file {path}:{n}: {name} = {cells[FILE_COLUMNS.index(name)]} "
                                     f"outside [{rng[0]:g}, {rng[1]:g}]")
            if days and day <= days[-1]:
                raise ValueError(f"space-weather file {path}:{n}: date {day} not after {days[-1]}")
            days.append(day)
            rows.append(vals)
        if not days:
            raise ValueError(f"space-weather file {path}: no data lines")
        day0 = days[0]
        span = int((days[-1] - day0).astype(int)) + 1
        table = np.full((span, 3), np.nan)
        table[(np.array(days) - day0).astype(int)] = rows
        return cls(rows[0][0], rows[0][1], rows[0][2], source=f"file:{path}", _day0=day0, _table=table)

    def indices(self, dates):
        """F10.7 of the previous day, F10.7a and Ap for each date, arrays (M,) each.

        For a file, the previous UTC day's F10.7 and the date's own F10.7a and Ap are used (the
        NRLMSIS convention); every day needed must be in the file.

        Parameters
        ----------
        dates : array_like of datetime64 or ISO str, shape (M,)
            UTC instants.

        Returns
        -------
        f107_sfu, f107a_sfu, ap : ndarray, shape (M,)
            F10.7 of the previous day [sfu], the 81-day mean F10.7a [sfu], the daily Ap [-].

        Raises
        ------
        ValueError
            A date outside the file, or a day missing from the file inside the span needed.
        """
        d = _as_datetime64_ns(dates)
        m = d.shape[0]
        if self._table is None:
            return (np.full(m, float(self.f107_sfu)), np.full(m, float(self.f107a_sfu)),
                    np.full(m, float(self.ap)))
        day = (d.astype("datetime64[D]") - self._day0).astype(np.int64)
        last = self._day0 + np.timedelta64(self._table.shape[0] - 1, "D")
        if m and (day.min() - 1 < 0 or day.max() >= self._table.shape[0]):
            lo = self._day0 + np.timedelta64(int(day.min()) - 1, "D")
            hi = self._day0 + np.timedelta64(int(day.max()), "D")
            raise ValueError(f"space weather {self.source}: dates need {lo}..{hi}, file covers "
                             f"{self._day0}..{last}")
        f107 = self._table[day - 1, 0]
        f107a = self._table[day, 1]
        ap = self._table[day, 2]
        bad = np.isnan(f107) | np.isnan(f107a)
        if bad.any():
            i = int(np.argmax(bad))
            missing = self._day0 + np.timedelta64(int(day[i] - 1 if np.isnan(f107[i]) else day[i]), "D")
            raise ValueError(f"space weather {self.source}: gap, day {missing} missing (needed for {d[i]})")
        return f107, f107a, ap

    def check_span(self, start, end):
        """Raise the one-line ValueError of :meth:`indices` unless every day from ``start`` to
        ``end`` can be looked up; for validating a scenario.

        Parameters
        ----------
        start, end : datetime64 or ISO str
            First and last UTC instants of the run (dates as for :meth:`indices`).
        """
        s, e = _as_datetime64_ns([start, end]).astype("datetime64[D]")
        n = int((e - s).astype(int)) + 1
        self.indices(s + np.arange(max(n, 1)).astype("timedelta64[D]"))


def density_kg_m3(dates, lat_deg, lon_deg, alt_km, space_weather, version=NRLMSIS_VERSION):
    """Total mass density of NRLMSIS at points along a trajectory [kg/m^3].

    A thin wrapper of ``pymsis.calculate`` in fly-through mode (one date per point) with the
    indices of ``space_weather`` passed explicitly (daily-Ap mode, default switches), returning
    the ``Variable.MASS_DENSITY`` column, which pymsis gives in kg/m^3.

    Parameters
    ----------
    dates : array_like (M,) or scalar
        UTC, datetime64 or Julian dates (broadcast against the positions).
    lat_deg, lon_deg : array_like (M,)
        Geodetic latitude and longitude on WGS-84 [deg].
    alt_km : array_like (M,)
        Height above the WGS-84 ellipsoid [km].
    space_weather : SpaceWeather
    version : float
        NRLMSIS version passed to pymsis (2.1 default; 2.0 and 0 for NRLMSISE-00 also work).

    Returns
    -------
    ndarray (M,)
        Total mass density [kg/m^3].
    """
    import pymsis   # imported here: the papers' environment does not need it

    d = _as_datetime64_ns(dates)
    shape = np.broadcast_shapes(d.shape, np.shape(lat_deg), np.shape(lon_deg), np.shape(alt_km))
    m = int(np.prod(shape)) if shape else 1
    d = np.broadcast_to(d, shape).reshape(m)
    lat = np.broadcast_to(np.asarray(lat_deg, dtype=np.float64), shape).reshape(m)
    lon = np.broadcast_to(np.asarray(lon_deg, dtype=np.float64), shape).reshape(m)
    alt = np.broadcast_to(np.asarray(alt_km, dtype=np.float64), shape).reshape(m)
    f107, f107a, ap = space_weather.indices(d)
    aps = np.repeat(ap[:, None], 7, axis=1)
    out = pymsis.calculate(d, lon, lat, alt, f107, f107a, aps, version=version)
    return np.asarray(out[:, pymsis.Variable.MASS_DENSITY], dtype=np.float64)


def geodetic_from_ecef(r_ecef_m):
    """WGS-84 geodetic latitude, longitude [rad] and ellipsoidal height [m] of Earth-fixed
    positions, Heikkinen's closed form (exact up to rounding; sub-micrometre in double for
    points near the surface and in LEO).

    Parameters
    ----------
    r_ecef_m : array_like (M, 3) or (3,)
        Earth-fixed (ITRS) positions [m].

    Returns
    -------
    lat_rad, lon_rad, h_m : ndarray (M,) each (scalars for a (3,) input)
    """
    r = np.asarray(r_ecef_m, dtype=np.float64)
    single = r.ndim == 1
    r = r.reshape(-1, 3)
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    a, b, e2 = WGS84_A_M, WGS84_B_M, WGS84_E2
    ep2 = (a * a - b * b) / (b * b)
    p = np.hypot(x, y)
    z2 = z * z
    F = 54.0 * b * b * z2
    G = p * p + (1.0 - e2) * z2 - e2 * (a * a - b * b)
    c = e2 * e2 * F * p * p / (G * G * G)
    s = np.cbrt(1.0 + c + np.sqrt(c * c + 2.0 * c))
    k = s + 1.0 + 1.0 / s
    P = F / (3.0 * k * k * G * G)
    Q = np.sqrt(1.0 + 2.0 * e2 * e2 * P)
    r0 = (-P * e2 * p / (1.0 + Q)
          + np.sqrt(np.maximum(0.5 * a * a * (1.0 + 1.0 / Q) - P * (1.0 - e2) * z2 / (Q * (1.0 + Q))
                               - 0.5 * P * p * p, 0.0)))
    t = p - e2 * r0
    U = np.sqrt(t * t + z2)
    V = np.sqrt(t * t + (1.0 - e2) * z2)
    z0 = b * b * z / (a * V)
    h = U * (1.0 - b * b / (a * V))
    lat = np.arctan2(z + ep2 * z0, p)
    lon = np.arctan2(y, x)
    if single:
        return lat[0], lon[0], h[0]
    return lat, lon, h


def ecef_from_geodetic(lat_rad, lon_rad, h_m):
    """Earth-fixed position of WGS-84 geodetic coordinates (the inverse of :func:`geodetic_from_ecef`).

    Parameters
    ----------
    lat_rad, lon_rad : array_like, shape (M,)
        Geodetic latitude and longitude [rad].
    h_m : array_like, shape (M,)
        Height above the ellipsoid [m].

    Returns
    -------
    ndarray, shape (M, 3)
        Earth-fixed position [m].
    """
    lat = np.atleast_1d(np.asarray(lat_rad, dtype=np.float64))
    lon = np.atleast_1d(np.asarray(lon_rad, dtype=np.float64))
    h = np.atleast_1d(np.asarray(h_m, dtype=np.float64))
    sl, cl = np.sin(lat), np.cos(lat)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * sl * sl)
    return np.stack([(n + h) * cl * np.cos(lon), (n + h) * cl * np.sin(lon),
                     (n * (1.0 - WGS84_E2) + h) * sl], axis=-1)


def flow_velocity_eci(r_eci, v_eci, earth_rate_rad_s=WGS84_EARTH_RATE_RAD_S):
    """Spacecraft velocity relative to the co-rotating atmosphere, v - omega_E x r.

    The atmosphere turns rigidly with the Earth about the inertial z axis (the pole offset of the
    ITRS from GCRS z, under 0.5 deg over 2000-2050, changes |v_rel| by under 5 m/s in LEO; winds
    are neglected). The air meets the spacecraft along -v_rel.

    Parameters
    ----------
    r_eci, v_eci : array_like, shape (N, 3)
        Inertial position [m] and velocity [m/s].
    earth_rate_rad_s : float
        Earth rotation rate [rad/s]; 0 gives the inertial velocity.

    Returns
    -------
    ndarray, shape (N, 3)
        Relative velocity, inertial axes [m/s].
    """
    return np.atleast_2d(v_eci) - cross(np.array([[0.0, 0.0, earth_rate_rad_s]]), np.atleast_2d(r_eci))
