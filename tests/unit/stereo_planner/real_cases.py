"""Shared cases of the real-geometry stereo tests: a sun-synchronous TLE of the papers' epoch, a
state vector propagated with J2, and strips placed near the ground track at a given latitude."""
import math
from functools import lru_cache

import erfa
import numpy as np
from pyproj import Geod
from scipy.optimize import brentq

from sat_dynamics.orbits import make_sso_tle, tle_state_gcrs

from stereo_planner.access import AccessConstraints
from stereo_planner.ellipsoid import GroundStrip, ecef_to_geodetic, enu_basis
from stereo_planner.ephemeris import OrbitEphemeris, OrbitSource
from stereo_planner.real_planner import plan_real_stereo_pair

EPOCH = "2026-03-20T12:00:00Z"
TLE = make_sso_tle(EPOCH, 650e3, 10.5)
#: geometry tests do not need daylight (the descending passes of LTAN 10:30 are at night)
NO_SUN = AccessConstraints(min_sun_elevation_rad=math.radians(-90.0))


def tle_source(epoch=EPOCH, dut1_s=0.0):
    return OrbitSource.from_tle(TLE, None, epoch, dut1_s)


def state_vector_source():
    """The TLE's GCRS state at the epoch, propagated numerically with point mass + J2."""
    src = tle_source()
    r, v = tle_state_gcrs(TLE, src.epoch, [0.0])
    return OrbitSource.from_state_vector(r[0], v[0], EPOCH, zonal_degree=2)


def track_crossing(eph, lat_deg, descending=True, after_s=1800.0):
    """First time after `after_s` the sub-satellite point crosses a geodetic latitude (going
    south if `descending`), its longitude and the ground track's azimuth there [deg]."""
    t = eph.t_nodes_s[eph.t_nodes_s >= after_s]
    lat = np.degrees(ecef_to_geodetic(eph.state_itrs(t)[0])[0])
    f = lat - lat_deg
    sgn = (f[:-1] > 0) & (f[1:] <= 0) if descending else (f[:-1] < 0) & (f[1:] >= 0)
    k = int(np.flatnonzero(sgn)[0])
    tc = brentq(lambda x: math.degrees(ecef_to_geodetic(eph.state_itrs([x])[0])[0][0]) - lat_deg,
                t[k], t[k + 1], xtol=1e-6)
    r, v = eph.state_itrs([tc])
    la, lo, _ = ecef_to_geodetic(r)
    e, n, _ = enu_basis(la, lo)
    az = math.degrees(math.atan2(float(v[0] @ e[0]), float(v[0] @ n[0]))) % 360.0
    return tc, math.degrees(lo[0]), az


def strip_near_track(eph, lat_deg, dlon_deg, az_rel_deg, length_m, descending=True, height_m=0.0):
    """A strip centred `dlon_deg` east of the track's crossing of `lat_deg`, at the track azimuth
    plus `az_rel_deg`; also the crossing time."""
    tc, lon, az = track_crossing(eph, lat_deg, descending)
    return GroundStrip.from_degrees(lat_deg, lon + dlon_deg, az + az_rel_deg, length_m, height_m), tc


def ephemeris_around(source, t_s, half_window_s=1500.0):
    return OrbitEphemeris(source, max(0.0, t_s - half_window_s), t_s + half_window_s)


def pyproj_line_centres(strip, reversed_scan):
    """Line centres by pyproj's WGS-84 geodesic and ERFA's gd2gc (independent of the planner),
    in the plan's imaging order."""
    off = strip.line_offsets_m()
    lon, lat, _ = Geod(ellps="WGS84").fwd(np.full(off.size, math.degrees(strip.longitude_rad)),
                                          np.full(off.size, math.degrees(strip.latitude_rad)),
                                          np.full(off.size, math.degrees(strip.azimuth_rad)), off)
    g = np.array([erfa.gd2gc(1, lo, la, strip.height_m)
                  for lo, la in zip(np.radians(lon), np.radians(lat))])
    return g[::-1] if reversed_scan else g


@lru_cache(maxsize=1)
def one_day():
    """The TLE's orbit over the first day after the epoch."""
    return OrbitEphemeris(tle_source(), 0.0, 86400.0)


@lru_cache(maxsize=1)
def paper_pair():
    """The paper's 550 km strip at 45 deg, along the track, 2 deg east of it, on the real orbit."""
    strip, tc = strip_near_track(one_day(), 45.0, 2.0, 0.0, 550e3)
    return plan_real_stereo_pair(strip, ephemeris_around(tle_source(), tc), constraints=NO_SUN)


def point_in_ring(pt, ring):
    """Point (x, y) in a closed polygon ring by ray crossing (hand-written, independent of the
    GeoJSON writer)."""
    x, y = pt
    inside = False
    for (x1, y1), (x2, y2) in zip(ring[:-1], ring[1:]):
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside
