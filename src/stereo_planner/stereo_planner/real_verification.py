"""Independent ray-cast verification of a real-geometry plan on the WGS-84 ellipsoid (issue 17,
item 5).

Nothing of the planner's construction (`real_planner.line_attitude_frames`: look vectors from the
interpolated Earth-fixed ephemeris to known ground points, axes built from them) is used. At the
planned time of every line this module:

1. propagates the orbit source itself (`OrbitSource.state_gcrs`: SGP4 -> GCRS, or the numerical
   J2 propagation, at exactly those times; no ephemeris interpolation);
2. builds the orbital frame from the inertial r, v (X0 along-track, Y0 = r x v, Z0 zenith) and
   the body axes from the planned (pitch, roll, yaw) with scipy ``Rotation.from_euler("YXZ")``
   (the paper's sequence, B-4);
3. turns the body -z boresight and the position into the ITRS with the epoch's full GCRS -> ITRS
   rotation (`Epoch.gcrs_to_itrs`, ERFA, at each time; the epoch and DUT1 can be overridden, a
   negative control);
4. intersects the ray with the ellipsoid surface at the strip's height in the Earth-fixed frame
   (`ellipsoid.ray_ellipsoid_intersection`, a quadric root), and measures the distance from the
   hit to the line centre.

The line centres default to the plan's own strip; the tests pass centres built by pyproj's
geodesic instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .ellipsoid import ray_ellipsoid_intersection

__all__ = ["RealMissReport", "ray_cast_boresight", "ray_cast_gcrs", "real_boresight_miss"]


@dataclass(frozen=True, eq=False)
class RealMissReport:
    """Distance [m] between the boresight hit and the line centre, per line of both images.

    Parameters
    ----------
    miss_m : tuple of ndarray, shape (m,) each
        Per image, the miss distance of every line [m] (inf where the boresight misses the
        Earth).
    hits_itrs_m : tuple of ndarray, shape (m, 3) each
        Per image, the boresight's ground hits, ITRS [m] (NaN where it misses the Earth).
    """

    miss_m: tuple
    hits_itrs_m: tuple

    @property
    def max_m(self) -> float:
        return float(max(np.max(np.where(np.isfinite(m), m, np.inf)) for m in self.miss_m))

    @property
    def mean_m(self) -> float:
        return float(np.mean(np.concatenate(self.miss_m)))


def ray_cast_boresight(source, t_s, angles_rad, height_m=0.0, epoch=None, dut1_s=None,
                       earth_model="wgs84"):
    """Earth-fixed ground points of the body -z boresight for planned angles (steps 1-4 above).

    Parameters
    ----------
    source : OrbitSource
        The orbit source and its epoch.
    t_s : array_like, shape (K,)
        Times [s after the epoch of `source`].
    angles_rad : array_like, shape (K, 3)
        Planned (pitch, roll, yaw) of body -> orbital frame [rad].
    height_m : float, optional
        Ellipsoidal height of the surface hit [m].
    epoch : Epoch, optional
        Epoch of the Earth rotation (default the source's; a different one is a negative control).
    dut1_s : float, optional
        UT1 - UTC [s] of the Earth rotation (default the source's).
    earth_model : {"wgs84", "sphere"}, optional
        Surface intersected.

    Returns
    -------
    ndarray, shape (K, 3)
        ITRS points [m] (NaN where the ray misses the Earth).
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    r, v = source.state_gcrs(t)
    z0 = r / np.linalg.norm(r, axis=-1, keepdims=True)
    y0 = np.cross(r, v)
    y0 /= np.linalg.norm(y0, axis=-1, keepdims=True)
    x0 = np.cross(y0, z0)
    b_o = Rotation.from_euler("YXZ", np.reshape(angles_rad, (-1, 3))).apply([0.0, 0.0, -1.0])
    b_g = b_o[:, :1] * x0 + b_o[:, 1:2] * y0 + b_o[:, 2:] * z0
    ep = source.epoch if epoch is None else epoch
    return ray_cast_gcrs(ep, t, r, b_g, height_m, source.dut1_s if dut1_s is None else dut1_s,
                         earth_model)


def ray_cast_gcrs(epoch, t_s, r_gcrs_m, boresight_gcrs, height_m=0.0, dut1_s=0.0,
                  earth_model="wgs84"):
    """Earth-fixed ground points of rays given in the GCRS (steps 3-4 above): position and
    direction turned into the ITRS with the epoch's full GCRS -> ITRS rotation at each time, then
    intersected with the ellipsoid at `height_m`. Serves the plan's verification and the closed
    loop's footprint check (`sat_sim.stereo_analysis`: the recorded truth position and attitude).

    Parameters
    ----------
    epoch : Epoch
        Epoch of t = 0 and of the Earth rotation.
    t_s : array_like, shape (K,)
        Times [s after the epoch].
    r_gcrs_m : array_like, shape (K, 3)
        Ray origins (the spacecraft), GCRS [m].
    boresight_gcrs : array_like, shape (K, 3)
        Ray directions, GCRS (unit or not).
    height_m : float, optional
        Ellipsoidal height of the surface hit [m].
    dut1_s : float, optional
        UT1 - UTC [s].
    earth_model : {"wgs84", "sphere"}, optional
        Surface intersected.

    Returns
    -------
    ndarray, shape (K, 3)
        ITRS points [m] (NaN where the ray misses the Earth).
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    c = np.reshape(epoch.gcrs_to_itrs(t, dut1_s), (-1, 3, 3))
    r_i = np.einsum("kij,kj->ki", c, np.reshape(r_gcrs_m, (-1, 3)))
    b_i = np.einsum("kij,kj->ki", c, np.reshape(boresight_gcrs, (-1, 3)))
    return ray_ellipsoid_intersection(r_i, b_i, height_m, earth_model)


def real_boresight_miss(plan, line_centres_itrs_m=None, epoch=None, dut1_s=None,
                        earth_model="wgs84", angle_offset_rad=(0.0, 0.0, 0.0),
                        source=None) -> RealMissReport:
    """Miss of every line of both images of a real plan (module docstring).

    Parameters
    ----------
    plan : RealStereoPlan
        A plan with images.
    line_centres_itrs_m : array_like, shape (m, 3), optional
        Line centres in the plan's imaging order (default: the plan's own).
    epoch, dut1_s, earth_model
        Overrides of the Earth rotation and surface (negative controls), see `ray_cast_boresight`.
    angle_offset_rad : array_like, shape (3,), optional
        Added to the planned (pitch, roll, yaw) (a shifted attitude, negative control).
    source : OrbitSource, optional
        Orbit flown (default the plan's; the same orbit from another epoch is a negative control).

    Returns
    -------
    RealMissReport
    """
    if plan.images is None:
        raise ValueError("plan has no images")
    src = plan.ephemeris.source if source is None else source
    misses, hits = [], []
    for im in plan.images:
        g = im.ground_itrs_m if line_centres_itrs_m is None else np.asarray(line_centres_itrs_m)
        hit = ray_cast_boresight(src, im.t_s, im.angles_rad + np.asarray(angle_offset_rad),
                                 plan.strip.height_m, epoch, dut1_s, earth_model)
        d = np.linalg.norm(hit - g, axis=-1)
        misses.append(np.where(np.isnan(d), np.inf, d))
        hits.append(hit)
    return RealMissReport(tuple(misses), tuple(hits))
