"""Ground footprints (GeoJSON) and stereo metrics of a real-geometry pair (issue 17, item 4).

Footprint of an image: the camera's field of view, ``cross_fov_rad`` along body y (the detector
line of a push-broom) and ``along_fov_rad`` along body x (0 for a push-broom: one line), has four
corner rays ``(+-tan(along/2), +-tan(cross/2), -1)`` in body axes; the two trailing corners
(-x) at the first line and the two leading ones (+x) at the last line, rotated with the planned
attitude (body -> GCRS quaternions) and cast from the spacecraft to the ellipsoid at the strip's
height (`ellipsoid.ray_ellipsoid_intersection`, Earth-fixed frame), make the image's polygon.
GeoJSON per RFC 7946: longitude, latitude [deg], exterior rings counter-clockwise and closed; a
footprint or strip that crosses the antimeridian is cut in two there (RFC 7946 section 3.1.9:
a MultiPolygon / MultiLineString whose parts each stay on one side of +-180 deg, the cut's
latitude interpolated linearly in longitude: exact for the edges as GeoJSON draws them,
straight in longitude/latitude, RFC 7946 section 3.1.1). A
footprint around a pole is not handled (the look-angle limits keep footprints far smaller).

Stereo metrics at the strip centre (middle line of each image): the base B between the two
spacecraft positions, the height H of the spacecraft above the target (mean of the two images'
ellipsoidal heights minus the target's), B/H, the convergence angle between the two lines of
sight at the target, the look and incidence angles (incidence: from the local ellipsoid normal),
the ground sample distance ``range * pixel_pitch / focal_length`` perpendicular to the line of
sight and its largest ground value (divided by cos(incidence), in the look plane), and the Sun's
elevation and azimuth at the target at the time of closest approach.
"""
from __future__ import annotations

import json
import math

import numpy as np
from scipy.spatial.transform import Rotation

from .ellipsoid import ecef_to_geodetic, enu_basis, ray_ellipsoid_intersection
from .errors import StereoInputError

__all__ = ["image_footprints_itrs", "footprints_geojson", "stereo_metrics", "split_at_antimeridian"]


def _positive(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise StereoInputError(f"{name} must be a number (got {value!r})") from None
    if not (math.isfinite(v) and v > 0.0):
        raise StereoInputError(f"{name} must be > 0 (got {value!r})")
    return v


def image_footprints_itrs(plan, cross_fov_rad, along_fov_rad=0.0):
    """Corner points of each image's footprint, Earth-fixed.

    Parameters
    ----------
    plan : RealStereoPlan
        A plan with images.
    cross_fov_rad : float
        Full field of view across the detector line (body y) [rad], in (0, 60 deg].
    along_fov_rad : float, optional
        Full field of view along body x [rad] (0: push-broom), in [0, 60 deg].

    Returns
    -------
    list of ndarray, shape (4, 3)
        Per image: first line -y, first line +y, last line +y, last line -y corners, ITRS [m]
        (NaN where a corner ray misses the Earth).
    """
    cf = _positive("cross_fov_rad", cross_fov_rad)
    af = float(along_fov_rad)
    if not (cf <= math.radians(60.0) and math.isfinite(af) and 0.0 <= af <= math.radians(60.0)):
        raise StereoInputError("fields of view must be in (0, 60] deg (cross) and [0, 60] deg (along)")
    if plan.images is None:
        raise StereoInputError("plan has no images: no footprints")
    tc, ta = math.tan(cf / 2.0), math.tan(af / 2.0)
    body = np.array([[-ta, -tc, -1.0], [-ta, tc, -1.0], [ta, tc, -1.0], [ta, -tc, -1.0]])
    eph = plan.ephemeris
    out = []
    for im in plan.images:
        t = np.array([im.t_s[0], im.t_s[0], im.t_s[-1], im.t_s[-1]])
        q = np.stack([im.q_body_to_gcrs[0]] * 2 + [im.q_body_to_gcrs[-1]] * 2)
        d_g = Rotation.from_quat(q).apply(body)
        r_g, _ = eph.state_gcrs(t)
        c = eph.gcrs_to_itrs(t)
        r_i = np.einsum("kij,kj->ki", c, r_g)
        d_i = np.einsum("kij,kj->ki", c, d_g)
        out.append(ray_ellipsoid_intersection(r_i, d_i, plan.strip.height_m,
                                              plan.options.earth_model))
    return out


def _closed_ccw(ring):
    """[[lon, lat], ...] closed and counter-clockwise (RFC 7946) from an open (n, 2) ring."""
    x, y = ring[:, 0], ring[:, 1]
    if 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) < 0.0:   # clockwise -> reverse
        ring = ring[::-1]
    return [[float(a), float(b)] for a, b in ring] + [[float(ring[0, 0]), float(ring[0, 1])]]


def _crosses_antimeridian(lon_deg):
    return bool(np.any(np.abs(np.diff(lon_deg)) > 180.0))


def _clip_east_of(ring, lon_cut_deg, keep_west):
    """Sutherland-Hodgman clip of an open (n, 2) ring [lon, lat] by the meridian lon_cut:
    the part west (keep_west) or east of it; a crossing's latitude is interpolated linearly."""
    inside = (ring[:, 0] <= lon_cut_deg) if keep_west else (ring[:, 0] >= lon_cut_deg)
    out = []
    for k in range(len(ring)):
        a, b = ring[k - 1], ring[k]
        ia, ib = inside[k - 1], inside[k]
        if ia != ib:
            f = (lon_cut_deg - a[0]) / (b[0] - a[0])
            out.append([lon_cut_deg, a[1] + f * (b[1] - a[1])])
        if ib:
            out.append([b[0], b[1]])
    return np.array(out).reshape(-1, 2)


def split_at_antimeridian(ring_deg):
    """An open ring of [longitude, latitude] [deg] as the rings that stay on one side of the
    antimeridian (RFC 7946 section 3.1.9): itself if it does not cross +-180 deg, else its
    western part (ending at +180) and its eastern part (starting at -180).

    Parameters
    ----------
    ring_deg : array_like, shape (n, 2)
        Open ring (the first point not repeated), longitudes in [-180, 180] [deg].

    Returns
    -------
    list of list
        One or two closed counter-clockwise rings, [[lon, lat], ...] [deg].
    """
    ring = np.asarray(ring_deg, dtype=float)
    if not _crosses_antimeridian(np.append(ring[:, 0], ring[0, 0])):
        return [_closed_ccw(ring)]
    unwrapped = ring.copy()
    unwrapped[:, 0] = np.where(ring[:, 0] < 0.0, ring[:, 0] + 360.0, ring[:, 0])
    west = _clip_east_of(unwrapped, 180.0, keep_west=True)
    east = _clip_east_of(unwrapped, 180.0, keep_west=False)
    east[:, 0] -= 360.0
    return [_closed_ccw(part) for part in (west, east) if len(part) >= 3]


def _polygon(points_itrs):
    """GeoJSON geometry of a footprint (Polygon, or MultiPolygon if cut at the antimeridian)."""
    lat, lon, _ = ecef_to_geodetic(points_itrs)
    rings = split_at_antimeridian(np.stack([np.degrees(lon), np.degrees(lat)], -1))
    if len(rings) == 1:
        return {"type": "Polygon", "coordinates": rings}
    return {"type": "MultiPolygon", "coordinates": [[r] for r in rings]}


def _line(lon_deg, lat_deg):
    """GeoJSON geometry of a two-point line (LineString, or MultiLineString cut at +-180 deg)."""
    pts = [[float(a), float(b)] for a, b in zip(lon_deg, lat_deg)]
    if not _crosses_antimeridian(np.asarray(lon_deg)):
        return {"type": "LineString", "coordinates": pts}
    (x0, y0), (x1, y1) = pts
    x1u = x1 + 360.0 if x1 < x0 else x1 - 360.0          # the short way round
    cut = 180.0 if x1u > x0 else -180.0
    y_cut = y0 + (cut - x0) / (x1u - x0) * (y1 - y0)
    return {"type": "MultiLineString", "coordinates": [[[x0, y0], [cut, y_cut]], [[-cut, y_cut], [x1, y1]]]}


def footprints_geojson(plan, cross_fov_rad, along_fov_rad=0.0, indent=None) -> str:
    """GeoJSON FeatureCollection: one Polygon per image and the strip's LineString (cut into a
    MultiPolygon / MultiLineString where they cross the antimeridian, `split_at_antimeridian`).

    Parameters
    ----------
    plan : RealStereoPlan
        A plan with images.
    cross_fov_rad, along_fov_rad : float
        Camera fields of view [rad] (see `image_footprints_itrs`).
    indent : int, optional
        JSON indentation.

    Returns
    -------
    str
        The GeoJSON text.
    """
    ep = plan.ephemeris.epoch
    feats = []
    for j, (im, pts) in enumerate(zip(plan.images, image_footprints_itrs(plan, cross_fov_rad,
                                                                          along_fov_rad))):
        if not np.all(np.isfinite(pts)):
            raise StereoInputError(f"image {j + 1}: a field-of-view corner misses the Earth")
        feats.append({"type": "Feature", "geometry": _polygon(pts),
                      "properties": {"name": plan.strip.name, "image": j + 1,
                                     "start_utc": str(ep.datetime64_utc(im.t_s[0])) + "Z",
                                     "end_utc": str(ep.datetime64_utc(im.t_s[-1])) + "Z",
                                     "max_look_angle_deg": math.degrees(float(im.off_nadir_rad.max()))}})
    lat, lon, _ = ecef_to_geodetic(plan.images[0].ground_itrs_m)
    feats.append({"type": "Feature",
                  "geometry": _line(np.degrees(lon[[0, -1]]), np.degrees(lat[[0, -1]])),
                  "properties": {"name": plan.strip.name, "role": "strip",
                                 "length_m": plan.strip.length_m}})
    return json.dumps({"type": "FeatureCollection", "features": feats}, indent=indent)


def stereo_metrics(plan, focal_length_m, pixel_pitch_m, views=(0, 1)) -> dict:
    """Stereo metrics of a pair at the strip centre (module docstring); SI units and degrees.

    Parameters
    ----------
    plan : RealStereoPlan
        A plan with images.
    focal_length_m : float
        Camera focal length [m].
    pixel_pitch_m : float
        Detector pixel pitch [m].
    views : tuple of int, optional
        The two images of the plan compared (0-based; a tri-stereo triplet's pairs,
        `tri_stereo.triplet_metrics`); default the pair's (0, 1).

    Returns
    -------
    dict
        ``base_m``, ``height_m``, ``base_to_height``, ``convergence_angle_deg``, per image
        ``look_angle_deg``, ``incidence_angle_deg``, ``slant_range_m``, ``gsd_los_m``,
        ``gsd_ground_max_m``; ``sun_elevation_deg``, ``sun_azimuth_deg``.
    """
    f = _positive("focal_length_m", focal_length_m)
    p = _positive("pixel_pitch_m", pixel_pitch_m)
    if plan.images is None:
        raise StereoInputError("plan has no images: no stereo metrics")
    eph = plan.ephemeris
    k = plan.images[0].t_s.size // 2
    g = plan.images[0].ground_itrs_m[k]
    lat, lon, _ = ecef_to_geodetic(g[None])
    _, _, up = enu_basis(lat, lon)
    from .products import pair_metrics       # the one two-view geometry (products imports no footprints)
    ims = [plan.images[v] for v in views]
    pos = [eph.state_itrs(np.array([im.t_s[k]]))[0][0] for im in ims]
    pm = pair_metrics(pos[0], pos[1], g, up[0], f, p)
    per = [{"look_angle_deg": math.degrees(float(im.off_nadir_rad[k])),
            "incidence_angle_deg": pm[f"incidence_{j}_deg"], "slant_range_m": pm[f"slant_range_{j}_m"],
            "gsd_los_m": pm[f"gsd_{j}_m"], "gsd_ground_max_m": pm[f"gsd_ground_{j}_m"],
            "time_utc": str(eph.epoch.datetime64_utc(im.t_s[k])) + "Z"}
           for j, im in ((1, ims[0]), (2, ims[1]))]
    h = float(np.mean(ecef_to_geodetic(np.stack(pos))[2])) - plan.strip.height_m
    base = pm["base_m"]
    return {"base_m": base, "height_m": h, "base_to_height": base / h,
            "convergence_angle_deg": pm["convergence_angle_deg"], "images": per,
            "sun_elevation_deg": math.degrees(plan.sun_elevation_rad),
            "sun_azimuth_deg": math.degrees(plan.sun_azimuth_rad),
            "focal_length_m": f, "pixel_pitch_m": p}
