"""Sun position (sat_dynamics.sun.sun_position_gcrs_m) against astropy, and the conical shadow
with penumbra (illuminated_fraction) against independent geometry: disc sampling with ray-sphere
intersection, and eclipse contact times solved with brentq on the test's own angles."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from astropy.utils import iers

iers.conf.auto_download = False                      # never download at test time
from astropy.coordinates import get_body, get_sun   # noqa: E402
from astropy.time import Time                        # noqa: E402

from sat_dynamics.sun import (illuminated_fraction, sun_position_gcrs_m,  # noqa: E402
                              sun_position_gcrs_m_interpolated)

# astropy converts to UTC internally; past the leap-second table erfa warns "dubious year"
pytestmark = pytest.mark.filterwarnings("ignore::erfa.ErfaWarning")

R_E = 6378137.0
R_S = 696000e3
AU = 149597870700.0


def _angle_deg(a, b):
    """Angle between rows of a and b, by atan2 (arccos loses precision near 0)."""
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1)))


@pytest.fixture(scope="module")
def epochs_tt():
    rng = np.random.default_rng(2035)
    jd = 2458849.5 + rng.uniform(0.0, 15 * 365.25, 200)        # 2020-01-01 .. 2035
    j1 = np.floor(jd)
    return j1, jd - j1


def test_sun_direction_agrees_with_astropy_get_sun(epochs_tt):
    j1, j2 = epochs_tt
    ref = get_sun(Time(j1, j2, format="jd", scale="tt")).cartesian.xyz.to_value("m").T
    s = sun_position_gcrs_m(j1, j2)
    assert s.shape == (200, 3)
    assert np.max(_angle_deg(s, ref)) <= 0.01
    # TT for TDB is the only approximation left (|TDB - TT| < 2 ms): 1e-7 deg
    assert np.max(_angle_deg(s, ref)) <= 1e-7
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), np.linalg.norm(ref, axis=1), rtol=1e-9)


def test_sun_direction_agrees_with_astropy_apparent_place(epochs_tt):
    # get_body goes through astropy's ICRS -> GCRS machinery (light time, aberration, deflection)
    j1, j2 = epochs_tt
    ref = get_body("sun", Time(j1, j2, format="jd", scale="tt")).cartesian.xyz.to_value("m").T
    s = sun_position_gcrs_m(j1, j2)
    assert np.max(_angle_deg(s, ref)) <= 0.01
    # distance: geometric against astropy's light-time distance, < 20 km of 1 au
    assert np.max(np.abs(np.linalg.norm(s, axis=1) - np.linalg.norm(ref, axis=1))) < 20e3


def test_annual_aberration_is_included(epochs_tt):
    # geometric against apparent: the constant of aberration, 20.5 arcsec (v/c, e = 0.0167)
    j1, j2 = epochs_tt
    d = _angle_deg(sun_position_gcrs_m(j1, j2), sun_position_gcrs_m(j1, j2, aberration=False)) * 3600
    assert 20.1 < d.min() and d.max() < 20.9


def test_the_interpolated_sun_agrees_with_astropy_and_with_erfa_direct(epochs_tt):
    j1, j2 = epochs_tt
    ref = get_sun(Time(j1, j2, format="jd", scale="tt")).cartesian.xyz.to_value("m").T
    s = sun_position_gcrs_m_interpolated(j1, j2)
    assert np.max(_angle_deg(s, ref)) <= 1e-7
    # against the direct ERFA evaluation, over ten years of random times and two days of 7 s
    # steps (a trajectory table's spacing): within 1 m of 1 au
    rng = np.random.default_rng(14)
    t2 = np.concatenate([rng.uniform(0.0, 3653.0, 5000), 4000.25 + np.arange(0.0, 2 * 86400, 7.0) / 86400])
    d = sun_position_gcrs_m(2458849.5, t2)
    i = sun_position_gcrs_m_interpolated(np.full(t2.size, 2458849.5), t2)
    assert np.max(np.linalg.norm(i - d, axis=1)) < 1.0
    assert np.max(np.linalg.norm(i - d, axis=1)) > 0.0            # it does interpolate
    geo = sun_position_gcrs_m_interpolated(2458849.5, t2[:50], aberration=False)
    assert np.max(np.linalg.norm(geo - sun_position_gcrs_m(2458849.5, t2[:50], aberration=False), axis=1)) < 1.0


def test_the_interpolated_sun_is_erfa_at_whole_hours_and_ignores_the_other_times():
    # at the nodes it is ERFA's value (to ERFA's own rounding with another split of the date)
    hours = 2461119.5 + np.arange(0, 48) / 24.0
    np.testing.assert_allclose(sun_position_gcrs_m_interpolated(hours, 0.0),
                               sun_position_gcrs_m(hours, np.zeros(48)), rtol=0, atol=1e-2)
    # the same time asked alone, with neighbours, or split differently into the two parts
    t = 2461119.5 + 0.123456
    alone = sun_position_gcrs_m_interpolated(t, 0.0)
    among = sun_position_gcrs_m_interpolated(np.array([t - 3.0, t, t + 0.5]), 0.0)[1]
    split = sun_position_gcrs_m_interpolated(2461119.5, 0.123456)
    np.testing.assert_allclose(among, alone, rtol=0, atol=1e-4)
    # (a one-part JD near 2.46e6 carries the time to ~40 us: 1.2 m of the Earth's orbital motion)
    np.testing.assert_allclose(split, alone, rtol=0, atol=2.0)
    assert alone.shape == (3,)


def test_sun_scalar_time_and_j2000():
    # at J2000.0 TT the Sun is near RA 281.3 deg, Dec -23.0 deg (Astronomical Almanac 2000)
    s = sun_position_gcrs_m(2451545.0, 0.0)
    assert s.shape == (3,)
    ra = math.degrees(math.atan2(s[1], s[0])) % 360.0
    dec = math.degrees(math.asin(s[2] / np.linalg.norm(s)))
    assert ra == pytest.approx(281.29, abs=0.02) and dec == pytest.approx(-23.03, abs=0.02)
    assert np.linalg.norm(s) / AU == pytest.approx(0.98333, abs=1e-4)


# ---------------------------------------------------------------- shadow ---------------------------

SUN = np.array([AU, 0.0, 0.0])


def _sampled_fraction(r_sat, r_sun, n=600):
    """Independent estimate: sample the solar disc (plane through the Sun's centre normal to the
    line of sight) on an n x n grid and count the rays from the satellite that miss the Earth."""
    los = r_sun - r_sat
    d = np.linalg.norm(los)
    w = los / d
    u = np.cross(w, [0.0, 0.0, 1.0] if abs(w[2]) < 0.9 else [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(w, u)
    g = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    gx, gy = np.meshgrid(g, g)
    inside = gx ** 2 + gy ** 2 <= 1.0
    pts = r_sun + R_S * (gx[inside, None] * u + gy[inside, None] * v)
    dirs = pts - r_sat
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    # ray r_sat + t dir hits the sphere |x| = R_E for some t > 0 ?
    bq = dirs @ r_sat
    disc = bq ** 2 - (r_sat @ r_sat - R_E ** 2)
    hit = (disc >= 0.0) & (-bq - np.sqrt(np.maximum(disc, 0.0)) > 0.0)
    return 1.0 - hit.mean()


def test_full_sun_and_umbra():
    r = np.array([[7000e3, 0.0, 0.0],                 # sub-solar side
                  [0.0, 7000e3, 0.0],                 # terminator, far out of the shadow
                  [-7000e3, 0.0, 0.0],                # behind the Earth on the axis
                  [-7000e3, 0.0, 7000e3]])            # behind, but above the shadow (z > R_E)
    nu = illuminated_fraction(r, SUN)
    np.testing.assert_array_equal(nu, [1.0, 1.0, 0.0, 1.0])
    assert illuminated_fraction(r[2], SUN) == 0.0


def test_annular_beyond_the_umbra_tip():
    # umbra cone length R_E d / (R_S - R_E) ~ 1.38e6 km: at 3e6 km behind the Earth only a ring
    r = np.array([-3e9, 0.0, 0.0])
    nu = illuminated_fraction(r, SUN)
    a = math.asin(R_S / (AU + 3e9))
    b = math.asin(R_E / 3e9)
    assert 0.0 < nu < 1.0
    assert nu == pytest.approx(1.0 - b * b / (a * a), abs=1e-12)
    assert nu == pytest.approx(_sampled_fraction(r, SUN), abs=3e-3)


@pytest.mark.parametrize("z_km", [6366.0, 6372.0, 6378.0, 6384.0, 6390.0])
def test_penumbra_fraction_against_disc_sampling(z_km):
    # 7000 km from the centre, ~2900 km behind the Earth: the penumbra band is z = 6365-6393 km
    # (Sun angular radius 0.27 deg x 2900 km = 13.5 km either side of R_E)
    r = np.array([-math.sqrt(7000e3 ** 2 - (z_km * 1e3) ** 2), 0.0, z_km * 1e3])
    nu = illuminated_fraction(r, SUN)
    assert 0.0 < nu < 1.0
    assert nu == pytest.approx(_sampled_fraction(r, SUN), abs=3e-3)


def test_bad_positions_are_one_line_errors():
    with pytest.raises(ValueError, match="inside the Earth"):
        illuminated_fraction(np.array([1e6, 0.0, 0.0]), SUN)
    with pytest.raises(ValueError, match="do not broadcast"):
        illuminated_fraction(np.zeros((4, 3)) + 7e6, np.zeros((3, 3)) + AU)


def _contacts(radius_m, beta_deg, sun):
    """Penumbra entry, umbra entry, umbra exit, penumbra exit [s] on a circular orbit, from the
    test's own geometry: at the satellite, the angle c between the Earth's centre and the Sun
    against the apparent radii rho_E = asin(R_E/r), rho_S = asin(R_S/|s - r|); contacts at
    c = rho_E + rho_S (outer) and c = rho_E - rho_S (inner)."""
    mu = 3.986004418e14
    n = math.sqrt(mu / radius_m ** 3)
    period = 2.0 * math.pi / n
    beta = math.radians(beta_deg)
    # orbit plane containing z' and tilted so the Sun (along +x) is beta out of it
    p_hat = np.array([math.cos(beta), 0.0, -math.sin(beta)])   # in-plane, nearest the Sun
    q_hat = np.array([0.0, 1.0, 0.0])

    def pos(t):
        return radius_m * (math.cos(n * t) * p_hat + math.sin(n * t) * q_hat)

    def g(t, outer):
        r = pos(t)
        to_sun = sun - r
        c = math.acos(np.dot(-r, to_sun) / (np.linalg.norm(r) * np.linalg.norm(to_sun)))
        rho_e = math.asin(R_E / np.linalg.norm(r))
        rho_s = math.asin(R_S / np.linalg.norm(to_sun))
        return c - (rho_e + rho_s if outer else rho_e - rho_s)

    half = period / 2.0                                  # shadow centred at t = T/2
    brackets = [(0.0, half, True), (0.0, half, False), (half, period, False), (half, period, True)]
    times = [brentq(g, lo, hi, args=(outer,), xtol=1e-6) for lo, hi, outer in brackets]
    return times, pos, period


@pytest.mark.parametrize("beta_deg", [0.0, 35.0])
def test_eclipse_contact_times_against_independent_geometry(beta_deg):
    radius = 6378137.0 + 600e3
    (t1, t2, t3, t4), pos, period = _contacts(radius, beta_deg, SUN)
    dt = 0.05
    t = np.arange(0.0, period, dt)
    r = np.array([pos(x) for x in t])
    nu = illuminated_fraction(r, SUN)
    partial = np.flatnonzero(nu < 1.0)
    umbra = np.flatnonzero(nu == 0.0)
    got = (t[partial[0]], t[umbra[0]], t[umbra[-1]], t[partial[-1]])
    for g, ref in zip(got, (t1, t2, t3, t4)):
        assert abs(g - ref) <= 2 * dt                    # << 1 s
    # penumbra durations (entry and exit) as the geometry says
    assert abs((got[1] - got[0]) - (t2 - t1)) <= 2 * dt
    assert abs((got[3] - got[2]) - (t4 - t3)) <= 2 * dt
    assert 5.0 < t2 - t1 < 30.0                          # ~9 s at beta 0 for 600 km
    # monotone through the entry penumbra
    seg = nu[partial[0]:umbra[0] + 1]
    assert np.all(np.diff(seg) <= 0.0)
