"""Real-world orbits (issue 14, item 2): TLEs with SGP4 converted to the GCRS, numerical
propagation with zonal harmonics J2..J4 and drag, and a sun-synchronous TLE generator.

Frames: the simulation's inertial frame for real-world scenarios is the GCRS (see
`sat_dynamics.timescales` and docs/environment_models.md). SGP4 works in TEME (true equator,
mean equinox of date); `teme_to_gcrs` follows Vallado's path TEME -> PEF (rotation by GMST 1982
of UT1) -> ITRS (polar motion zero) -> GCRS (transpose of erfa.c2t06a).

All functions are ROS-agnostic and vectorised over a leading time axis (M,).
"""
from dataclasses import dataclass, field
import math

import erfa
import numpy as np
from sgp4.api import SGP4_ERRORS, WGS72, Satrec
from sgp4.exporter import export_tle

from .timescales import SECONDS_PER_DAY, Epoch, _Quiet

# Earth rotation rate [rad/s] (IERS conventions, rate of the ERA; LOD = 0)
EARTH_ROTATION_RATE_RAD_S = 7.292115146706979e-5
# EGM2008 zonal coefficients (un-normalised J_n = -C_n0) and reference radius, as in Vallado,
# Fundamentals of Astrodynamics and Applications, 4th ed., table D-1.
EGM2008_J = (1.08262617385222e-3, -2.53241051856772e-6, -1.61989759991697e-6)
EGM2008_RADIUS_M = 6378136.3
EGM2008_MU_M3_S2 = 3.986004415e14
# SGP4's own constants (WGS72, the ones TLEs are fitted with)
WGS72_RADIUS_M = 6378135.0
WGS72_J2 = 0.001082616
TROPICAL_YEAR_DAYS = 365.2422
KM = 1000.0


# ====================================================================== TLE and SGP4
def _checksum(line):
    """TLE checksum of the first 68 columns: digits, plus 1 for each '-', modulo 10."""
    return sum(int(c) if c.isdigit() else (1 if c == "-" else 0) for c in line[:68]) % 10


# (line, field name, first column, last column (1-based, inclusive), kind) of the numeric
# fields SGP4 reads; 'exp' is the TLE's implied-decimal exponent form, e.g. " 12345-4"
_TLE_FIELDS = (
    (1, "epoch", 19, 32, "float"), (1, "mean motion derivative", 34, 43, "float"),
    (1, "second derivative", 45, 52, "exp"), (1, "B*", 54, 61, "exp"),
    (2, "inclination", 9, 16, "float"), (2, "RAAN", 18, 25, "float"),
    (2, "eccentricity", 27, 33, "digits"), (2, "argument of perigee", 35, 42, "float"),
    (2, "mean anomaly", 44, 51, "float"), (2, "mean motion", 53, 63, "float"),
)


def _field_ok(text, kind):
    t = text.strip()
    if kind == "digits":
        return t.isdigit()
    if kind == "exp":
        body = t.lstrip("+-")
        return (len(body) >= 3 and body[-2] in "+-" and body[-1].isdigit()
                and (body[:-2].isdigit() or body[:-2] == ""))
    try:
        float(t)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class Tle:
    """A parsed two-line element set (use `Tle.parse`).

    Parameters
    ----------
    line1, line2 : str
        The two 69-column lines.
    satrec : sgp4.api.Satrec
        SGP4's initialised record (WGS72 constants, the standard for published TLEs).
    """

    line1: str
    line2: str
    satrec: Satrec = field(compare=False, repr=False)

    @classmethod
    def parse(cls, line1, line2):
        """Parse and check a TLE; raises ValueError (one line naming the problem) for a wrong
        line number, length, checksum, catalogue-number mismatch, a field SGP4 cannot read,
        or elements SGP4 rejects at initialisation.

        Parameters
        ----------
        line1, line2 : str
            The two 69-column lines.

        Returns
        -------
        Tle
            The element set with SGP4's initialised record.
        """
        lines = []
        for k, line in ((1, line1), (2, line2)):
            s = str(line).rstrip("\r\n").rstrip()
            if len(s) != 69:
                raise ValueError(f"TLE line {k}: {len(s)} characters, expected 69")
            if s[0] != str(k) or s[1] != " ":
                raise ValueError(f"TLE line {k}: must start with '{k} ', found {s[:2]!r}")
            if not s[68].isdigit():
                raise ValueError(f"TLE line {k}: checksum column 69 is {s[68]!r}, not a digit")
            if int(s[68]) != _checksum(s):
                raise ValueError(f"TLE line {k}: checksum {s[68]} wrong (computed {_checksum(s)})")
            lines.append(s)
        for k, name, a, b, kind in _TLE_FIELDS:
            text = lines[k - 1][a - 1:b]
            if not _field_ok(text, kind):
                raise ValueError(f"TLE line {k}: {name} field {text!r} (columns {a}-{b}) is not "
                                 f"{'a number' if kind != 'exp' else 'a TLE exponent number'}")
        if lines[0][2:7] != lines[1][2:7]:
            raise ValueError(f"TLE: catalogue numbers differ ({lines[0][2:7]!r} on line 1, "
                             f"{lines[1][2:7]!r} on line 2)")
        try:
            sat = Satrec.twoline2rv(lines[0], lines[1], WGS72)
        except (ValueError, RuntimeError) as exc:
            msg = " ".join(str(exc).split())
            raise ValueError(f"TLE: unreadable by SGP4: {msg[:160]}") from None
        if sat.error:
            raise ValueError(f"TLE: SGP4 initialisation error {sat.error}: "
                             f"{SGP4_ERRORS.get(sat.error, 'unknown')}")
        return cls(lines[0], lines[1], sat)

    @property
    def epoch(self):
        """The element set's epoch (UTC) as an `Epoch`."""
        return tle_epoch(self)

    @property
    def satnum(self):
        return int(self.satrec.satnum)


def tle_epoch(tle):
    """Epoch (UTC) of a TLE.

    Parameters
    ----------
    tle : Tle
        Parsed two-line element set.

    Returns
    -------
    timescales.Epoch
        The element set's epoch.
    """
    return Epoch.from_jd_utc(tle.satrec.jdsatepoch, tle.satrec.jdsatepochF)


def check_tle_epoch(tle, epoch, max_days=30.0):
    """Age of a TLE at the scenario epoch (positive: TLE older than the epoch).

    Raises ValueError (one line) when |age| > max_days: SGP4's error grows by roughly 1-3 km per day
    away from the element set's epoch in LEO.

    Parameters
    ----------
    tle : Tle
        Parsed two-line element set.
    epoch : timescales.Epoch or str
        Scenario epoch (an ISO 8601 string is parsed).
    max_days : float, optional
        Largest accepted |age| [days].

    Returns
    -------
    float
        Age [days].
    """
    ep = epoch if isinstance(epoch, Epoch) else Epoch.from_iso(epoch)
    age = ((ep.jd_utc1 - tle.satrec.jdsatepoch) + (ep.jd_utc2 - tle.satrec.jdsatepochF))
    if not abs(age) <= max_days:
        raise ValueError(f"TLE epoch {tle.epoch.iso} is {abs(age):.1f} days "
                         f"{'before' if age > 0 else 'after'} the scenario epoch {ep.iso} "
                         f"(limit {max_days:g} days)")
    return age


def sgp4_teme(tle, jd_utc1, jd_utc2):
    """SGP4 state in TEME at UTC Julian dates.

    Parameters
    ----------
    tle : Tle
        Parsed two-line element set.
    jd_utc1, jd_utc2 : array_like
        Two-part UTC Julian dates (broadcast; jd = jd_utc1 + jd_utc2).

    Returns
    -------
    r_m, v_m_s : ndarray, shape (M, 3)
        TEME position [m] and velocity [m/s].

    Raises
    ------
    ValueError
        One line naming the first SGP4 error code (e.g. 6: decayed) and its time.
    """
    j1, j2 = np.broadcast_arrays(np.asarray(jd_utc1, dtype=float), np.asarray(jd_utc2, dtype=float))
    j1, j2 = np.ascontiguousarray(j1.ravel()), np.ascontiguousarray(j2.ravel())
    e, r, v = tle.satrec.sgp4_array(j1, j2)
    if np.any(e):
        k = int(np.flatnonzero(e)[0])
        code = int(e[k])
        dt_min = ((j1[k] - tle.satrec.jdsatepoch) + (j2[k] - tle.satrec.jdsatepochF)) * 1440.0
        raise ValueError(f"SGP4 error {code} for satellite {tle.satnum} at {dt_min:.1f} min from "
                         f"its epoch: {SGP4_ERRORS.get(code, 'unknown')}")
    return r * KM, v * KM


def tle_state_teme(tle, epoch, t_s):
    """SGP4 state in TEME at times after the scenario epoch (SGP4 is driven by UTC, the time scale of
    TLE epochs: the UTC label of epoch + t_s).

    Parameters
    ----------
    tle : Tle
        Parsed two-line element set.
    epoch : timescales.Epoch
        Scenario epoch (t = 0).
    t_s : array_like, shape (M,)
        Times after the epoch [s].

    Returns
    -------
    r_m, v_m_s : ndarray, shape (M, 3)
        TEME position [m] and velocity [m/s].
    """
    u1, u2 = epoch.jd_utc(np.atleast_1d(np.asarray(t_s, dtype=float)))
    return sgp4_teme(tle, u1, u2)


def _r3(angle_rad):
    """Frame rotations about z by angle (M,): R3 = [[c, s, 0], [-s, c, 0], [0, 0, 1]]."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    out = np.zeros(np.shape(angle_rad) + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, s, -s, c
    out[..., 2, 2] = 1.0
    return out


def teme_to_gcrs_matrix(epoch, t_s, dut1_s=0.0):
    """Rotation matrices TEME -> GCRS: M = C(t)^T R3(GMST82(UT1)), C the GCRS -> ITRS matrix of
    `Epoch.gcrs_to_itrs` (polar motion zero).

    Parameters
    ----------
    epoch : timescales.Epoch
        Scenario epoch (t = 0).
    t_s : array_like, shape (M,)
        Times after the epoch [s].
    dut1_s : float, optional
        UT1 - UTC [s].

    Returns
    -------
    ndarray, shape (M, 3, 3)
        M with r_gcrs = M r_teme.
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    u1, u2 = epoch.jd_ut1(t, dut1_s)
    teme_to_pef = _r3(erfa.gmst82(u1, u2))
    c2t = epoch.gcrs_to_itrs(t, dut1_s)
    return np.swapaxes(c2t, -1, -2) @ teme_to_pef


def teme_to_gcrs(r_teme_m, v_teme_m_s, epoch, t_s, dut1_s=0.0):
    """TEME state -> GCRS state (Vallado's path).

    Position: r_gcrs = C^T W^T R3(GMST82) r_teme with W = I (no polar motion). Velocity: TEME -> PEF
    gives v_pef = R3 v_teme - w x r_pef and ITRS -> GCRS adds it back, v_gcrs = C^T (v_itrs + w x
    r_itrs), with the same w (the ERA rate): the two Earth-rotation terms cancel identically, so
    v_gcrs = M v_teme. Neglected: TEME's own slow rotation (precession, 7e-12 rad/s, < 1e-4 m/s in
    LEO); astropy's finite-difference velocity transform agrees to < 1 mm/s (tests).

    Parameters
    ----------
    r_teme_m : array_like, shape (M, 3)
        TEME position [m].
    v_teme_m_s : array_like, shape (M, 3)
        TEME velocity [m/s].
    epoch : timescales.Epoch
        Scenario epoch (t = 0).
    t_s : array_like, shape (M,)
        Times after the epoch [s].
    dut1_s : float, optional
        UT1 - UTC [s].

    Returns
    -------
    r, v : ndarray, shape (M, 3)
        GCRS position [m] and velocity [m/s].
    """
    m = teme_to_gcrs_matrix(epoch, t_s, dut1_s)
    r = np.einsum("mij,mj->mi", m, np.reshape(r_teme_m, (-1, 3)))
    v = np.einsum("mij,mj->mi", m, np.reshape(v_teme_m_s, (-1, 3)))
    return r, v


def tle_state_gcrs(tle, epoch, t_s, dut1_s=0.0):
    """SGP4 state of a TLE in the GCRS at times after the scenario epoch.

    Parameters
    ----------
    tle : Tle
        Parsed two-line element set.
    epoch : timescales.Epoch
        Scenario epoch (t = 0).
    t_s : array_like, shape (M,)
        Times after the epoch [s].
    dut1_s : float, optional
        UT1 - UTC [s].

    Returns
    -------
    r_m, v_m_s : ndarray, shape (M, 3)
        GCRS position [m] and velocity [m/s].
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    r, v = tle_state_teme(tle, epoch, t)
    return teme_to_gcrs(r, v, epoch, t, dut1_s)


def gcrs_to_itrs_state(r_gcrs_m, v_gcrs_m_s, epoch, t_s, dut1_s=0.0):
    """GCRS state -> ITRS (Earth-fixed) state: r = C r_gcrs, v = C v_gcrs - w x r.

    w is the Earth rotation rate about the ITRS z axis (precession-nutation rates neglected, < 1e-6
    relative). The ITRS velocity is the flow velocity of a co-rotating atmosphere reversed.

    Parameters
    ----------
    r_gcrs_m : array_like, shape (M, 3)
        GCRS position [m].
    v_gcrs_m_s : array_like, shape (M, 3)
        GCRS velocity [m/s].
    epoch : timescales.Epoch
        Scenario epoch (t = 0).
    t_s : array_like, shape (M,)
        Times after the epoch [s].
    dut1_s : float, optional
        UT1 - UTC [s].

    Returns
    -------
    r, v : ndarray, shape (M, 3)
        ITRS position [m] and velocity [m/s].
    """
    c2t = epoch.gcrs_to_itrs(np.atleast_1d(np.asarray(t_s, dtype=float)), dut1_s)
    r = np.einsum("mij,mj->mi", c2t, np.reshape(r_gcrs_m, (-1, 3)))
    v = np.einsum("mij,mj->mi", c2t, np.reshape(v_gcrs_m_s, (-1, 3)))
    w = EARTH_ROTATION_RATE_RAD_S
    v = v - np.stack([-w * r[:, 1], w * r[:, 0], np.zeros(len(r))], -1)
    return r, v


# ====================================================================== elements
def elements_to_state(a_m, e, i_rad, raan_rad, argp_rad, nu_rad, mu):
    """Classical (osculating) elements -> inertial state; broadcasts over the inputs.

    Parameters
    ----------
    a_m : array_like
        Semi-major axis [m].
    e : array_like
        Eccentricity (< 1).
    i_rad, raan_rad, argp_rad, nu_rad : array_like
        Inclination, right ascension of the ascending node, argument of periapsis, true anomaly
        [rad].
    mu : float
        Gravitational parameter [m^3/s^2].

    Returns
    -------
    r_m, v_m_s : ndarray, shape (..., 3)
        Position [m] and velocity [m/s].
    """
    a, e, i, O, w, nu = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                             for x in (a_m, e, i_rad, raan_rad, argp_rad, nu_rad)))
    p = a * (1.0 - e * e)
    r = p / (1.0 + e * np.cos(nu))
    sq = np.sqrt(mu / p)
    r_pf = np.stack([r * np.cos(nu), r * np.sin(nu), np.zeros_like(r)], -1)
    v_pf = np.stack([-sq * np.sin(nu), sq * (e + np.cos(nu)), np.zeros_like(r)], -1)
    cO, sO, ci, si, cw, sw = np.cos(O), np.sin(O), np.cos(i), np.sin(i), np.cos(w), np.sin(w)
    q = np.stack([np.stack([cO * cw - sO * sw * ci, -cO * sw - sO * cw * ci, sO * si], -1),
                  np.stack([sO * cw + cO * sw * ci, -sO * sw + cO * cw * ci, -cO * si], -1),
                  np.stack([sw * si, cw * si, ci], -1)], -2)
    return np.einsum("...ij,...j->...i", q, r_pf), np.einsum("...ij,...j->...i", q, v_pf)


def state_to_elements(r_m, v_m_s, mu):
    """Inertial state -> osculating elements, angles in [0, 2 pi) (i in [0, pi]).

    Conventions at the singularities (as Vallado's rv2coe): circular (e < 1e-11): argp = 0 and nu is
    the argument of latitude; equatorial (sin i < 1e-11): raan = 0 and argp is the longitude of
    periapsis (or, if also circular, nu the true longitude).

    Parameters
    ----------
    r_m : array_like, shape (..., 3)
        Position [m].
    v_m_s : array_like, shape (..., 3)
        Velocity [m/s].
    mu : float
        Gravitational parameter [m^3/s^2].

    Returns
    -------
    tuple of ndarray, shape (...)
        (a_m, e, i_rad, raan_rad, argp_rad, nu_rad).
    """
    r = np.asarray(r_m, dtype=float)
    v = np.asarray(v_m_s, dtype=float)
    rn = np.linalg.norm(r, axis=-1)
    h = np.cross(r, v)
    hn = np.linalg.norm(h, axis=-1)
    n = np.stack([-h[..., 1], h[..., 0], np.zeros_like(hn)], -1)
    nn = np.linalg.norm(n, axis=-1)
    rv = np.sum(r * v, -1)
    ev = ((np.sum(v * v, -1) - mu / rn)[..., None] * r - rv[..., None] * v) / mu
    e = np.linalg.norm(ev, axis=-1)
    energy = 0.5 * np.sum(v * v, -1) - mu / rn
    a = -mu / (2.0 * energy)
    i = np.arccos(np.clip(h[..., 2] / hn, -1.0, 1.0))
    tiny = 1e-11
    equatorial = nn < tiny * hn
    circular = e < tiny
    two_pi = 2.0 * np.pi
    # node direction (x axis when equatorial)
    nx = np.where(equatorial, 1.0, n[..., 0] / np.where(equatorial, 1.0, nn))
    ny = np.where(equatorial, 0.0, n[..., 1] / np.where(equatorial, 1.0, nn))
    raan = np.where(equatorial, 0.0, np.arctan2(ny, nx) % two_pi)
    nhat = np.stack([nx, ny, np.zeros_like(nx)], -1)
    hhat = h / hn[..., None]
    m = np.cross(hhat, nhat)            # in-plane, 90 deg ahead of the node

    def in_plane_angle(u):
        return np.arctan2(np.sum(u * m, -1), np.sum(u * nhat, -1)) % two_pi

    argp = np.where(circular, 0.0, in_plane_angle(ev))
    nu = (in_plane_angle(r) - argp) % two_pi
    return a, e, i, raan, argp, nu


# ====================================================================== numerical propagation
def zonal_potential(r_m, mu, zonal_degree=2, earth_radius_m=EGM2008_RADIUS_M, J=EGM2008_J):
    """Specific gravitational potential energy V = -mu/r [1 - sum_(n=2..N) J_n (R/r)^n P_n(z/r)].

    Parameters
    ----------
    r_m : array_like, shape (..., 3)
        Position in a frame whose z is the Earth's rotation axis [m].
    mu : float
        Gravitational parameter [m^3/s^2].
    zonal_degree : {0, 2, 3, 4}, optional
        Highest zonal term (0: point mass only).
    earth_radius_m : float, optional
        Reference radius R of the J_n [m].
    J : sequence of float, optional
        (J2, J3, J4), dimensionless.

    Returns
    -------
    ndarray, shape (...)
        V [J/kg].
    """
    r = np.asarray(r_m, dtype=float)
    rn = np.linalg.norm(r, axis=-1)
    s = r[..., 2] / rn
    q = earth_radius_m / rn
    p = {2: 0.5 * (3 * s**2 - 1), 3: 0.5 * (5 * s**3 - 3 * s),
         4: (35 * s**4 - 30 * s**2 + 3) / 8.0}
    series = sum(J[n - 2] * q**n * p[n] for n in range(2, zonal_degree + 1))
    return -mu / rn * (1.0 - series)


def _check_zonal(zonal_degree, J):
    if zonal_degree not in (0, 2, 3, 4):
        raise ValueError(f"zonal_degree = {zonal_degree!r}: must be 0 (Kepler), 2, 3 or 4")
    if zonal_degree and len(J) < zonal_degree - 1:
        raise ValueError(f"J has {len(J)} terms, zonal_degree {zonal_degree} needs "
                         f"{zonal_degree - 1} (J2..J{zonal_degree})")


def _gravity(x, y, z, mu, deg, R, J2, J3, J4):
    """Point mass plus zonal J2..J4 acceleration [m/s^2] (Vallado 4th ed. sec. 8.6.1)."""
    r2 = x * x + y * y + z * z
    r = math.sqrt(r2)
    g = mu / (r2 * r)
    ax, ay, az = -g * x, -g * y, -g * z
    if deg >= 2:
        s2 = z * z / r2
        q2 = (R * R) / r2
        k = -1.5 * J2 * g * q2
        f = 1.0 - 5.0 * s2
        ax += k * x * f
        ay += k * y * f
        az += k * z * (3.0 - 5.0 * s2)
        if deg >= 3:
            s = z / r
            k = -2.5 * J3 * g * q2 * (R / r)
            f = 3.0 * s - 7.0 * s * s2
            ax += k * x * f
            ay += k * y * f
            az += k * r * (6.0 * s2 - 7.0 * s2 * s2 - 0.6)
            if deg >= 4:
                k = 1.875 * J4 * g * q2 * q2
                f = 1.0 - 14.0 * s2 + 21.0 * s2 * s2
                ax += k * x * f
                ay += k * y * f
                az += k * z * (5.0 - 70.0 / 3.0 * s2 + 21.0 * s2 * s2)
    return ax, ay, az


def zonal_acceleration(r_m, mu, zonal_degree=2, earth_radius_m=EGM2008_RADIUS_M, J=EGM2008_J):
    """Gravitational acceleration, point mass + zonal J2..J_zonal_degree (the gradient of
    `zonal_potential`).

    Parameters
    ----------
    r_m : array_like, shape (..., 3)
        Position in a frame whose z is the Earth's rotation axis [m].
    mu : float
        Gravitational parameter [m^3/s^2].
    zonal_degree : {0, 2, 3, 4}, optional
        Highest zonal term (0: point mass only).
    earth_radius_m : float, optional
        Reference radius R of the J_n [m].
    J : sequence of float, optional
        (J2, J3, J4), dimensionless.

    Returns
    -------
    ndarray, shape (..., 3)
        Acceleration [m/s^2].
    """
    _check_zonal(zonal_degree, J)
    r = np.asarray(r_m, dtype=float)
    JJ = tuple(J) + (0.0,) * 3
    flat = r.reshape(-1, 3)
    out = np.array([_gravity(p[0], p[1], p[2], mu, zonal_degree, earth_radius_m, *JJ[:3])
                    for p in flat])
    return out.reshape(r.shape)


def cannonball_drag(density_kg_m3, cd, area_m2, mass_kg,
                    earth_rotation_rad_s=EARTH_ROTATION_RATE_RAD_S):
    """Drag acceleration callable for `propagate_numerical`.

    a = -1/2 rho Cd A/m |v_rel| v_rel, v_rel = v - w x r (atmosphere co-rotating with the Earth about
    the inertial z axis).

    Parameters
    ----------
    density_kg_m3 : callable (t_s, r_m (3,)) -> float
        Mass density [kg/m^3] at time t_s [s] and inertial position r (the atmosphere model converts
        to Earth-fixed coordinates itself).
    cd : float
        Drag coefficient, > 0.
    area_m2 : float
        Reference area [m^2], > 0.
    mass_kg : float
        Mass [kg], > 0.
    earth_rotation_rad_s : float, optional
        Rotation rate of the atmosphere [rad/s].

    Returns
    -------
    callable (t_s, r, v) -> ndarray, shape (3,)
        The drag acceleration [m/s^2] at time t_s [s], inertial position r [m] and velocity v [m/s].
    """
    if not (cd > 0 and area_m2 > 0 and mass_kg > 0):
        raise ValueError(f"drag: cd, area_m2 and mass_kg must be > 0 (got {cd}, {area_m2}, {mass_kg})")
    k = 0.5 * cd * area_m2 / mass_kg
    w = earth_rotation_rad_s

    def drag(t_s, r, v):
        vr = np.array([v[0] + w * r[1], v[1] - w * r[0], v[2]])
        return -k * density_kg_m3(t_s, r) * math.sqrt(vr @ vr) * vr

    return drag


def propagate_numerical(r0_m, v0_m_s, t_s, mu, zonal_degree=2, earth_radius_m=EGM2008_RADIUS_M,
                        J=EGM2008_J, drag=None, rtol=1e-12, atol_m=1e-6):
    """Propagate an inertial state with point mass + zonal harmonics (+ drag) numerically.

    The zonal field is axisymmetric about the frame's z axis: for the GCRS this takes the
    Earth's rotation axis as GCRS z (the true pole is 0.1-0.5 deg away from it through
    precession-nutation in 2000-2100: a small, slowly varying tilt that leaves the J2 node
    drift's magnitude unchanged to < 1e-5).

    Parameters
    ----------
    r0_m, v0_m_s : (3,) state at t = 0 [m, m/s].
    t_s : (M,) output times [s], non-decreasing, >= 0.
    mu : gravitational parameter [m^3/s^2] (EGM2008_MU_M3_S2 with the default J).
    zonal_degree : 0 (Kepler), 2, 3 or 4 (terms J2..J_zonal_degree).
    earth_radius_m, J : reference radius [m] and (J2, J3, J4) (EGM2008 defaults).
    drag : callable (t_s, r (3,), v (3,)) -> (3,) acceleration [m/s^2], e.g. `cannonball_drag`.
    rtol, atol_m : DOP853 tolerances (atol on positions [m]; velocities get atol_m * 1e-3 /s).

    Returns
    -------
    r_m, v_m_s : ndarray (M, 3) at t_s (DOP853 dense output).
    """
    _check_zonal(zonal_degree, J)
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(np.diff(t) < 0):
        raise ValueError("t_s must be finite, >= 0 and non-decreasing")
    y0 = np.concatenate([np.asarray(r0_m, dtype=float), np.asarray(v0_m_s, dtype=float)])
    if y0.shape != (6,) or not np.all(np.isfinite(y0)):
        raise ValueError("r0_m and v0_m_s must be finite 3-vectors")
    JJ = (tuple(float(j) for j in J) + (0.0, 0.0, 0.0))[:3]
    R = float(earth_radius_m)
    mu = float(mu)

    def rhs(tt, y):
        ax, ay, az = _gravity(y[0], y[1], y[2], mu, zonal_degree, R, *JJ)
        if drag is not None:
            d = drag(tt, y[:3], y[3:])
            ax, ay, az = ax + d[0], ay + d[1], az + d[2]
        return np.array([y[3], y[4], y[5], ax, ay, az])

    if t[-1] == 0.0:
        return np.tile(y0[:3], (len(t), 1)), np.tile(y0[3:], (len(t), 1))
    atol = np.array([atol_m] * 3 + [atol_m * 1e-3] * 3)
    # imported here: scipy.integrate is about 0.4 s of every node's start-up (each node imports
    # this module), and only the numerical propagation needs it
    from scipy.integrate import solve_ivp
    sol = solve_ivp(rhs, (0.0, t[-1]), y0, method="DOP853", t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"orbit propagation failed: {sol.message}")
    return sol.y[:3].T.copy(), sol.y[3:].T.copy()


# ====================================================================== sun-synchronous TLE
def _sun_direction_gcrs(epoch, t_s=0.0):
    """Unit vector Earth -> Sun in GCRS axes from erfa.epv00 (geometric, no light time or
    aberration: < 50 arcsec), (M, 3)."""
    tt1, tt2 = epoch.jd_tt(np.atleast_1d(np.asarray(t_s, dtype=float)))
    pvh, _ = erfa.epv00(tt1, tt2)
    s = -pvh["p"]
    return s / np.linalg.norm(s, axis=-1, keepdims=True)


def sso_inclination_rad(a_m, e=0.0, j2=WGS72_J2, earth_radius_m=WGS72_RADIUS_M,
                        mu=398600.8e9, year_days=TROPICAL_YEAR_DAYS):
    """Sun-synchronous inclination: the first-order J2 node drift dOmega/dt = -3/2 n J2 (R/p)^2 cos i
    equals +360 deg per tropical year.

    Parameters
    ----------
    a_m : float
        Semi-major axis [m].
    e : float, optional
        Eccentricity.
    j2 : float, optional
        J2 (default WGS-72, SGP4's).
    earth_radius_m : float, optional
        Reference radius [m].
    mu : float, optional
        Gravitational parameter [m^3/s^2].
    year_days : float, optional
        Length of the tropical year [days].

    Returns
    -------
    float
        Inclination [rad]; ValueError when no inclination is sun-synchronous at `a_m`.
    """
    n = math.sqrt(mu / a_m**3)
    p = a_m * (1.0 - e * e)
    rate = 2.0 * math.pi / (year_days * SECONDS_PER_DAY)
    c = -rate / (1.5 * n * j2 * (earth_radius_m / p) ** 2)
    if not -1.0 <= c <= 1.0:
        raise ValueError(f"no sun-synchronous inclination for a = {a_m:.0f} m")
    return math.acos(c)


def make_sso_tle(epoch, altitude_m, ltan_hours, e=0.001, argp_deg=90.0, bstar=1.0e-5,
                 satnum=99999, intldesg=""):
    """A syntactically valid TLE (checksums) of a sun-synchronous orbit.

    The mean semi-major axis (SGP4's Brouwer a) is WGS72_RADIUS_M + altitude_m; the
    inclination solves the first-order J2 sun-synchronous condition with SGP4's constants; the
    node's RAAN (TEME) puts the ascending node at ltan_hours of local true solar time at the
    epoch: RAAN = RA_Sun + 15 deg/h (ltan_hours - 12), with the Sun from erfa.epv00 rotated to
    TEME; the satellite is at the ascending node at the epoch (mean anomaly = -argp).

    Parameters
    ----------
    epoch : Epoch or str
        TLE epoch (rounded to the 1e-8 day the TLE format holds).
    altitude_m : float
        Mean altitude above the equatorial radius [m] (665 km: the papers' 7043 km radius).
    ltan_hours : float
        Local time of the ascending node [h], 0..24.
    e, argp_deg, bstar : float
        Mean eccentricity, argument of perigee [deg] and B* [1/earth radii].
    satnum : int
        Catalogue number of the TLE.
    intldesg : str
        International designator (may be empty).

    Returns
    -------
    Tle
        The element set (parsed back, checksums valid).
    """
    ep = epoch if isinstance(epoch, Epoch) else Epoch.from_iso(epoch)
    if not (100e3 <= altitude_m <= 5000e3):
        raise ValueError(f"altitude {altitude_m} m outside 100 km..5000 km")
    if not (0.0 <= ltan_hours < 24.0):
        raise ValueError(f"ltan_hours {ltan_hours} outside [0, 24)")
    # epoch in days since 1949 Dec 31 00:00 UT, to the TLE's 1e-8 day
    days = round((ep.jd_utc1 - 2433281.5) + ep.jd_utc2, 8)
    ep = Epoch.from_jd_utc(2433281.5 + math.floor(days), days - math.floor(days))
    with _Quiet():
        m_teme = teme_to_gcrs_matrix(ep, 0.0)[0]
    s = m_teme.T @ _sun_direction_gcrs(ep)[0]
    raan = (math.atan2(s[1], s[0]) + math.radians(15.0 * (ltan_hours - 12.0))) % (2 * math.pi)
    a_target = WGS72_RADIUS_M + altitude_m
    argp = math.radians(argp_deg) % (2 * math.pi)
    mo = (-argp) % (2 * math.pi)
    ke = 60.0 / math.sqrt(WGS72_RADIUS_M**3 / 398600.8e9)     # SGP4's xke [1/min]
    no_kozai = ke * (a_target / WGS72_RADIUS_M) ** -1.5           # rad/min, first guess
    inc = sso_inclination_rad(a_target, e)
    rate = 2.0 * math.pi / (TROPICAL_YEAR_DAYS * 1440.0)             # node rate [rad/min]
    for _ in range(30):
        sat = Satrec()
        sat.sgp4init(WGS72, "i", satnum, days, bstar, 0.0, 0.0, e, argp, inc, mo, no_kozai, raan)
        a_sat = sat.a * WGS72_RADIUS_M
        if abs(a_sat - a_target) < 1e-3 and abs(sat.nodedot / rate - 1.0) < 1e-9:
            break
        # SGP4's own secular node rate (J2, J2^2, J4) is made sun-synchronous
        no_kozai *= (a_sat / a_target) ** 1.5
        inc = math.acos(max(-1.0, min(1.0, math.cos(inc) * rate / sat.nodedot)))
    else:
        raise RuntimeError("make_sso_tle: the mean-element iteration did not converge")
    sat.intldesg = intldesg
    line1, line2 = export_tle(sat)
    return Tle.parse(line1, line2)
