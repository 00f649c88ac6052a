"""Geomagnetic main field: spherical-harmonic synthesis of IGRF-14 and WMM-2025 (issue 14, item 3).

The real-world field models, beside the papers' centred dipole (`kernels.dipole_field`, which
stays untouched). Both models describe the internal field as the gradient of a scalar potential

    V(r, theta, phi) = a sum_{n=1}^{N} (a/r)^{n+1} sum_{m=0}^{n}
                       (g_n^m cos m phi + h_n^m sin m phi) P_n^m(cos theta),      B = -grad V

with a = 6371.2 km the reference radius, (r, theta, phi) geocentric spherical coordinates in the
Earth-fixed frame (theta the colatitude, phi the east longitude) and P_n^m the Schmidt
semi-normalised associated Legendre functions (no Condon-Shortley phase). The Gauss coefficients
(g, h) come from the coefficient files the models' publishers release (IAGA for IGRF, NOAA/BGS
for WMM), shipped in `sat_dynamics/data/` (provenance in docs/environment_models.md):

- ``igrf14``: IGRF-14, degree 13 (degree 10 before 2000), 5-year epochs 1900-2025 and the
  predictive secular variation 2025-2030 (the 2030 column of the .shc file is 2025 + 5 SV).
  Between epochs the coefficients are interpolated linearly in decimal year, as the IAGA
  reference code ``igrf14syn`` does.
- ``wmm2025``: WMM-2025, degree 12, epoch 2025.0 with its secular variation, valid 2025.0-2030.0.

Time is a decimal year: year + (time since 1 January 0h UTC) / (length of that year), the
convention of ppigrf and astropy's ``decimalyear`` (`decimal_year_from_jd_utc`). The synthesis
kernel (`field_point_T`) takes the Earth-fixed Cartesian position, so the caller does the frame
rotation (Earth rotation angle or the full ITRS transform) and the geodetic/geocentric question
does not arise: the position is geocentric by construction.

The kernel runs the Legendre recursion column by column (order m outer, degree n inner), with no
array allocated and no trigonometric call (cos/sin of theta and phi come from the Cartesian
components, cos/sin m phi by angle addition). P_n^m / sin(theta) is carried for m >= 1 so the
east component is finite at the poles (the rotation axis itself is taken at longitude 0).
"""
from dataclasses import dataclass
from importlib import resources

import erfa
import numpy as np
from numba import njit

from .kernels import JIT

REFERENCE_RADIUS_M = 6371.2e3
"""Reference radius a of IGRF and WMM [m]."""

NMAX_SUPPORTED = 13
"""Highest degree the kernel's recursion tables cover (IGRF-14's)."""

MODELS = ("igrf14", "wmm2025")


def _recursion_tables(nmax):
    """Constant factors of the Schmidt semi-normalised recursion.

    P_n^m = A[n, m] cos(theta) P_{n-1}^m - B[n, m] P_{n-2}^m  (n > m), with
    A = (2n - 1) / sqrt(n^2 - m^2), B = sqrt((n - 1)^2 - m^2) / sqrt(n^2 - m^2), and the sectoral
    seeds P_m^m = D[m] sin(theta) P_{m-1}^{m-1}, D[1] = 1, D[m] = sqrt((2m - 1) / (2m)) (m >= 2).
    """
    A = np.zeros((nmax + 1, nmax + 1))
    B = np.zeros((nmax + 1, nmax + 1))
    D = np.zeros(nmax + 1)
    for m in range(nmax + 1):
        D[m] = 1.0 if m <= 1 else np.sqrt((2.0 * m - 1.0) / (2.0 * m))
        for n in range(m + 1, nmax + 1):
            A[n, m] = (2.0 * n - 1.0) / np.sqrt(n * n - m * m)
            B[n, m] = np.sqrt(max((n - 1.0) ** 2 - m * m, 0.0)) / np.sqrt(n * n - m * m)
    return A, B, D


_REC_A, _REC_B, _REC_D = _recursion_tables(NMAX_SUPPORTED)


@njit(**JIT)
def field_point_T(x_m, y_m, z_m, g_T, h_T, nmax, r_ref_m):
    """Main-field vector at one Earth-fixed point, B = -grad V, in Earth-fixed Cartesian axes.

    Parameters
    ----------
    x_m, y_m, z_m : float
        Geocentric Earth-fixed position [m] (must not be the origin).
    g_T, h_T : ndarray, shape (>= nmax+1, >= nmax+1)
        Schmidt semi-normalised Gauss coefficients g[n, m], h[n, m] [T].
    nmax : int
        Highest degree summed (<= NMAX_SUPPORTED and <= the coefficients' degree).
    r_ref_m : float
        Reference radius a of the coefficients [m].

    Returns
    -------
    (bx, by, bz) : tuple of float
        Field [T] in the Earth-fixed frame of the position.
    """
    rho2 = x_m * x_m + y_m * y_m
    r = np.sqrt(rho2 + z_m * z_m)
    rho = np.sqrt(rho2)
    ct = z_m / r                      # cos(colatitude)
    st = rho / r                      # sin(colatitude) >= 0
    if rho > 0.0:
        cp = x_m / rho
        sp = y_m / rho
    else:                             # on the axis: any longitude; phi = 0 consistently
        cp = 1.0
        sp = 0.0
    ar = r_ref_m / r
    br = 0.0                          # radial (outward)
    bt = 0.0                          # theta (southward)
    bp = 0.0                          # phi (eastward)
    # One recursion per order m on Q_n^m = P_n^m / sf_m, with sf_0 = 1 and sf_m = sin(theta)
    # for m >= 1 (Q is then P / sin, finite at the poles, and what B_phi needs), and one on
    # dP_n^m / dtheta. The degree recursion is linear, so Q obeys P's.
    cm = 1.0                          # cos(m phi)
    sm = 0.0                          # sin(m phi)
    qmm = 1.0                         # Q_m^m
    dpmm = 0.0                        # dP_m^m / dtheta
    arm = ar * ar                     # (a/r)^(m+2)
    for m in range(nmax + 1):
        if m == 0:
            sf = 1.0
            # start at n = 1: (Q, dP) at n = 1 and n = 0
            q1 = ct
            dp1 = -st
            q2 = 1.0
            dp2 = 0.0
            n0 = 1
            arn = arm * ar
        else:
            if m == 1:
                qmm = 1.0             # P_1^1 = sin(theta)
                dpmm = ct
            else:
                d = _REC_D[m]
                dpmm = d * (ct * st * qmm + st * dpmm)
                qmm = d * st * qmm
            sf = st
            q1 = qmm
            dp1 = dpmm
            q2 = 0.0
            dp2 = 0.0
            n0 = m
            arn = arm
        for n in range(n0, nmax + 1):
            g = g_T[n, m]
            h = h_T[n, m]
            gc = g * cm + h * sm
            aq = arn * q1
            br += (n + 1.0) * gc * sf * aq
            bt -= arn * gc * dp1
            bp -= m * (h * cm - g * sm) * aq
            if n < nmax:               # step to degree n + 1
                a_nm = _REC_A[n + 1, m]
                b_nm = _REC_B[n + 1, m]
                q0 = a_nm * ct * q1 - b_nm * q2
                dp0 = a_nm * (ct * dp1 - st * sf * q1) - b_nm * dp2
                q2 = q1
                dp2 = dp1
                q1 = q0
                dp1 = dp0
                arn *= ar
        # advance to order m + 1
        cm, sm = cm * cp - sm * sp, sm * cp + cm * sp
        arm *= ar
    # spherical (r, theta, phi) -> Earth-fixed Cartesian
    bx = (br * st + bt * ct) * cp - bp * sp
    by = (br * st + bt * ct) * sp + bp * cp
    bz = br * ct - bt * st
    return bx, by, bz


@njit(**JIT)
def _field_batch(r_m, g_T, h_T, nmax, r_ref_m, out):
    for i in range(r_m.shape[0]):
        bx, by, bz = field_point_T(r_m[i, 0], r_m[i, 1], r_m[i, 2], g_T, h_T, nmax, r_ref_m)
        out[i, 0] = bx
        out[i, 1] = by
        out[i, 2] = bz


@njit(**JIT)
def _field_batch_timed(r_m, year, epochs, G_T, H_T, nmax, r_ref_m, out):
    """Per-point coefficients interpolated linearly between the model's epochs (the last
    segment carries the secular variation); consecutive equal times reuse the coefficients."""
    k = G_T.shape[1]
    g = np.empty((k, k))
    h = np.empty((k, k))
    last = np.nan
    ne = epochs.shape[0]
    for i in range(r_m.shape[0]):
        t = year[i]
        if t != last:
            j = 0
            while j < ne - 2 and t >= epochs[j + 1]:
                j += 1
            w = (t - epochs[j]) / (epochs[j + 1] - epochs[j])
            for n in range(k):
                for m in range(k):
                    g[n, m] = G_T[j, n, m] + w * (G_T[j + 1, n, m] - G_T[j, n, m])
                    h[n, m] = H_T[j, n, m] + w * (H_T[j + 1, n, m] - H_T[j, n, m])
            last = t
        bx, by, bz = field_point_T(r_m[i, 0], r_m[i, 1], r_m[i, 2], g, h, nmax, r_ref_m)
        out[i, 0] = bx
        out[i, 1] = by
        out[i, 2] = bz


@dataclass(frozen=True)
class GaussCoefficients:
    """Schmidt semi-normalised Gauss coefficients of one model at one epoch.

    Parameters
    ----------
    model : str
        "igrf14" or "wmm2025".
    decimal_year : float
        Epoch the coefficients are evaluated at.
    g_T, h_T : ndarray, shape (nmax+1, nmax+1)
        g[n, m], h[n, m] [T] (h[n, 0] = 0; entries with m > n are 0).
    nmax : int
        The model's degree.
    reference_radius_m : float
        Reference radius a [m] (6371.2 km for both models).
    """

    model: str
    decimal_year: float
    g_T: np.ndarray
    h_T: np.ndarray
    nmax: int
    reference_radius_m: float = REFERENCE_RADIUS_M

    @property
    def g_nT(self):
        return self.g_T * 1e9

    @property
    def h_nT(self):
        return self.h_T * 1e9


@dataclass(frozen=True)
class _ModelTable:
    """A model as piecewise-linear coefficients: epochs (K,), G, H (K, nmax+1, nmax+1) [T]."""

    name: str
    epochs: np.ndarray
    G_T: np.ndarray
    H_T: np.ndarray
    nmax: int
    valid_from: float
    valid_to: float


def _data_text(filename):
    return resources.files("sat_dynamics").joinpath("data", filename).read_text()


def _parse_shc(text, name):
    """IGRF .shc file: header 'nmin nmax ntimes order steps start end', a line of epochs, then
    rows 'n m c_1 .. c_K' with m < 0 meaning h_n^|m|; values in nT."""
    rows = [ln.split() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    head = rows[0]
    nmax, ntimes = int(head[1]), int(head[2])
    epochs = np.array([float(v) for v in rows[1]])
    if epochs.size != ntimes:
        raise ValueError(f"{name}: header says {ntimes} epochs, line has {epochs.size}")
    G = np.zeros((ntimes, nmax + 1, nmax + 1))
    H = np.zeros((ntimes, nmax + 1, nmax + 1))
    for row in rows[2:]:
        n, m = int(row[0]), int(row[1])
        vals = np.array([float(v) for v in row[2:]]) * 1e-9
        if m >= 0:
            G[:, n, m] = vals
        else:
            H[:, n, -m] = vals
    return _ModelTable(name, epochs, G, H, nmax, float(epochs[0]), float(epochs[-1]))


def _parse_cof(text, name):
    """WMM .COF file: header 'epoch model date', rows 'n m g h g_dot h_dot' [nT, nT/yr], ended by
    a line of 9s. Stored as two epochs, epoch and epoch + 5 yr, so the interpolation is the SV."""
    lines = [ln.split() for ln in text.splitlines() if ln.strip()]
    epoch = float(lines[0][0])
    data = [r for r in lines[1:] if not r[0].startswith("9999")]
    nmax = max(int(r[0]) for r in data)
    g0 = np.zeros((nmax + 1, nmax + 1))
    h0 = np.zeros_like(g0)
    gd = np.zeros_like(g0)
    hd = np.zeros_like(g0)
    for r in data:
        n, m = int(r[0]), int(r[1])
        g0[n, m], h0[n, m], gd[n, m], hd[n, m] = (float(v) * 1e-9 for v in r[2:6])
    span = 5.0
    G = np.stack([g0, g0 + span * gd])
    H = np.stack([h0, h0 + span * hd])
    return _ModelTable(name, np.array([epoch, epoch + span]), G, H, nmax, epoch, epoch + span)


_TABLES = {}


def _table(model):
    if model not in MODELS:
        raise ValueError(f"unknown geomagnetic model {model!r} (choose one of {', '.join(MODELS)})")
    if model not in _TABLES:
        if model == "igrf14":
            _TABLES[model] = _parse_shc(_data_text("IGRF14.shc"), model)
        else:
            _TABLES[model] = _parse_cof(_data_text("WMM2025.COF"), model)
    return _TABLES[model]


def _fmt_year(y):
    return np.format_float_positional(float(y), precision=4, trim="-") if np.isfinite(y) else str(y)


def _check_years(table, years):
    years = np.asarray(years, dtype=float)
    bad = ~((years >= table.valid_from) & (years <= table.valid_to))
    if np.any(bad):
        y = years[bad].flat[0]
        raise ValueError(f"epoch {_fmt_year(y)} is outside the validity of {table.name} "
                         f"({table.valid_from:.1f}-{table.valid_to:.1f})")


def model_validity(model):
    """Validity interval of a geomagnetic model.

    Parameters
    ----------
    model : {"igrf14", "wmm2025"}
        Model name.

    Returns
    -------
    tuple of float
        (first, last) decimal year: igrf14 (1900.0, 2030.0), wmm2025 (2025.0, 2030.0).
    """
    t = _table(model)
    return t.valid_from, t.valid_to


def gauss_coefficients(model, decimal_year):
    """Gauss coefficients of `model` at `decimal_year` (linear in time between the model's
    epochs; after the last main-field epoch the secular variation).

    Parameters
    ----------
    model : {"igrf14", "wmm2025"}
    decimal_year : float
        Epoch (see `decimal_year_from_jd_utc`).

    Returns
    -------
    GaussCoefficients

    Raises
    ------
    ValueError
        One line, for an unknown model or an epoch outside the model's validity, e.g.
        "epoch 2035.2 is outside the validity of wmm2025 (2025.0-2030.0)".
    """
    t = _table(model)
    y = float(decimal_year)
    _check_years(t, y)
    j = int(np.clip(np.searchsorted(t.epochs, y, side="right") - 1, 0, t.epochs.size - 2))
    w = (y - t.epochs[j]) / (t.epochs[j + 1] - t.epochs[j])
    g = t.G_T[j] + w * (t.G_T[j + 1] - t.G_T[j])
    h = t.H_T[j] + w * (t.H_T[j + 1] - t.H_T[j])
    return GaussCoefficients(model, y, g, h, t.nmax)


def _degree(degree, nmax):
    if degree is None:
        return nmax
    d = int(degree)
    if d != degree or not 1 <= d <= nmax:
        raise ValueError(f"field degree {degree!r} must be an integer from 1 to {nmax}")
    return d


def field_earth_fixed_T(r_ecef_m, decimal_year=None, model="igrf14", degree=None):
    """Main geomagnetic field at Earth-fixed positions, in Earth-fixed Cartesian axes [T].

    Parameters
    ----------
    r_ecef_m : array_like, shape (M, 3) or (3,)
        Geocentric positions in the Earth-fixed frame [m] (e.g. ITRS, or the inertial position
        rotated by the Earth rotation angle).
    decimal_year : float or array_like, shape (M,)
        Epoch of each point (ignored, and may be None, when `model` is a GaussCoefficients).
    model : {"igrf14", "wmm2025"} or GaussCoefficients
        A model name (coefficients interpolated per point), or a precomputed coefficient set
        (`gauss_coefficients`) used for every point: the fast path for a short run.
    degree : int, optional
        Truncation degree (default: the model's, 13 for IGRF-14, 12 for WMM-2025); 1 gives the
        centred dipole of the model's degree-1 coefficients.

    Returns
    -------
    ndarray, shape (M, 3) (or (3,) for one point)
        B [T] in the Earth-fixed frame.

    Raises
    ------
    ValueError
        One line: unknown model, epoch outside the model's validity, bad degree, bad shape.
    """
    r = np.asarray(r_ecef_m, dtype=float)
    single = r.ndim == 1
    r2 = np.ascontiguousarray(np.atleast_2d(r))
    if r2.ndim != 2 or r2.shape[1] != 3:
        raise ValueError(f"positions must have shape (M, 3), got {r.shape}")
    if np.any(np.einsum("ij,ij->i", r2, r2) == 0.0) or not np.all(np.isfinite(r2)):
        raise ValueError("positions must be finite and not at the Earth's centre")
    out = np.empty_like(r2)
    if isinstance(model, GaussCoefficients):
        nmax = _degree(degree, model.nmax)
        _field_batch(r2, model.g_T, model.h_T, nmax, model.reference_radius_m, out)
    else:
        t = _table(model)
        nmax = _degree(degree, t.nmax)
        if decimal_year is None:
            raise ValueError(f"a decimal year is needed to evaluate {model}")
        y = np.asarray(decimal_year, dtype=float)
        if y.ndim > 1 or (y.ndim == 1 and y.shape[0] not in (1, r2.shape[0])):
            raise ValueError(f"decimal_year must be a scalar or have shape ({r2.shape[0]},), "
                             f"got {y.shape}")
        years = np.ascontiguousarray(np.broadcast_to(y, (r2.shape[0],)))
        _check_years(t, years)
        _field_batch_timed(r2, years, t.epochs, t.G_T, t.H_T, nmax, REFERENCE_RADIUS_M, out)
    return out[0] if single else out


def decimal_year_from_jd_utc(jd_utc1, jd_utc2=0.0):
    """Decimal year of a UTC Julian date (two-part, erfa convention: jd = jd_utc1 + jd_utc2).

    year + (JD - JD(1 January 0h of that year)) / (days in that year, 365 or 366): the convention
    of ppigrf (`yearfrac_to_datetime`) and of astropy's ``decimalyear`` format (to within the leap
    second of a year that has one, < 4e-8 yr). pygeomag truncates to the day, which for WMM's
    secular variation (<= ~100 nT/yr) is at most ~0.3 nT apart.

    Parameters
    ----------
    jd_utc1, jd_utc2 : float or array_like
        Julian date in UTC, split in two parts for precision (e.g. 2451545.0, 0.25).

    Returns
    -------
    float or ndarray
        Decimal year.
    """
    j1 = np.asarray(jd_utc1, dtype=float)
    j2 = np.asarray(jd_utc2, dtype=float)
    year, _, _, _ = erfa.jd2cal(j1, j2)
    s0, f0 = erfa.cal2jd(year, 1, 1)
    s1, f1 = erfa.cal2jd(year + 1, 1, 1)
    frac = ((j1 - s0) + (j2 - f0)) / ((s1 - s0) + (f1 - f0))
    out = year + frac
    return float(out) if np.ndim(out) == 0 else out
