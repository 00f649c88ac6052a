"""What a viewer (Foxglove's 3D and Plot panels) needs from a run, computed from its truth: the
frame tree, the attitude relative to the orbital frame with the requirement margins, and the
geometry of the scene's markers. ROS-agnostic (numpy only): the recorder turns these arrays into
messages (`sat_sim.viewer_stream`), a test or a later tool calls the same functions.

Frames (the contract's `sat_common.interface.FRAMES`; parent -> child, "pose of the child in the
parent": v_parent = q v_child q* + t):

- ``eci`` the root, the inertial frame of the truth;
- ``eci -> ecef``: rotation about z by the Earth rotation angle theta(t) = theta_0 + omega_E t of
  the run (`earth.rotation_angle_at_epoch_deg`, omega_E = 7.2921159e-5 rad/s with
  `earth.rotation`, 0 without: the rotation the analytic field model uses,
  sat_dynamics.analytic_models.field_model; the real-world models' ITRS differs from it by
  precession-nutation, < 0.5 deg, which a view does not show);
- ``eci -> orbital``: translation r (ECI), axes X0 = Y0 x Z0, Y0 along r x v, Z0 along r (A-2);
- ``orbital -> body``: the attitude body -> orbital (A-2) of the truth, no translation; so the
  chain body -> orbital -> eci composes to the truth quaternion body -> ECI of /truth/odom;
- ``body -> magnetometer``, ``body -> gyro`` (mounted along the body axes at the centre of mass,
  as the sensor models measure in body axes) and ``body -> camera`` (the imager of paper B:
  boresight = camera +z = body -z, camera x = body x, camera y = body -y, at the centre of the
  box's -z face of `default_papers_geometry`): static mounts (/tf_static).
"""
import numpy as np

from sat_common.requirement import REQUIREMENT
from sat_dynamics.attitude import attitude_to_orbital, orbital_frame, quat_from_matrix, quat_rotate
from sat_dynamics.constants import EARTH_ROTATION_RAD_S, R_EARTH_M
from sat_dynamics.environment import sun_direction_eci, sunlit
from sat_dynamics.geometry import default_papers_geometry

from .analysis import attitude_errors

ROOT_FRAME = "eci"
GRATICULE_LIFT = 1.005
BOX_COLOR = (0.75, 0.75, 0.78, 1.0)
WING_COLOR = (0.10, 0.20, 0.55, 1.0)


def earth_rotation(p):
    """The Earth rotation angle theta(t) = theta_0 + omega_E t of the analytic models.

    Parameters
    ----------
    p : dict
        A run's resolved parameters (`earth.rotation`, `earth.rotation_angle_at_epoch_deg`).

    Returns
    -------
    theta0_rad : float
        Angle at the epoch [rad].
    earth_rate_rad_s : float
        omega_E [rad/s] (0 without `earth.rotation`).
    """
    rate = EARTH_ROTATION_RAD_S if p["earth.rotation"] else 0.0
    return float(np.radians(p["earth.rotation_angle_at_epoch_deg"])), rate


def quat_about_z(angle_rad):
    """Quaternions of rotations about z.

    Parameters
    ----------
    angle_rad : array_like, shape (K,)
        Rotation angles [rad].

    Returns
    -------
    ndarray, shape (K, 4)
        Quaternions (x, y, z, w).
    """
    a = 0.5 * np.asarray(angle_rad, dtype=float).reshape(-1)
    z = np.zeros_like(a)
    return np.stack([z, z, np.sin(a), np.cos(a)], -1)


def frame_transforms(t_s, r_eci, v_eci, q_body_to_eci, theta0_rad, earth_rate_rad_s):
    """The time-varying frames of the tree at K truth samples.

    Parameters
    ----------
    t_s : array_like, shape (K,)
        Sim time [s since the epoch].
    r_eci, v_eci : array_like, shape (K, 3)
        Truth position [m] and velocity [m/s] in ECI.
    q_body_to_eci : array_like, shape (K, 4)
        Truth attitude body -> ECI (x, y, z, w).
    theta0_rad, earth_rate_rad_s : float
        Earth rotation angle at the epoch [rad] and rate [rad/s] (`earth_rotation`).

    Returns
    -------
    list of (parent, child, translation (K, 3) [m], rotation (K, 4) x, y, z, w)
        eci -> ecef, eci -> orbital, orbital -> body (module docstring).
    """
    t = np.asarray(t_s, dtype=float).reshape(-1)
    r = np.asarray(r_eci, dtype=float).reshape(-1, 3)
    v = np.asarray(v_eci, dtype=float).reshape(-1, 3)
    q = np.asarray(q_body_to_eci, dtype=float).reshape(-1, 4)
    zero = np.zeros_like(r)
    q_ecef = quat_about_z(theta0_rad + earth_rate_rad_s * t)
    # orbital_frame's rows are X0, Y0, Z0 in ECI: its transpose maps orbital to ECI components
    q_orbital = quat_from_matrix(np.transpose(orbital_frame(r, v), (0, 2, 1)))
    q_body = attitude_to_orbital(q, r, v)
    return [(ROOT_FRAME, "ecef", zero, q_ecef), (ROOT_FRAME, "orbital", r, q_orbital),
            ("orbital", "body", zero, q_body)]


def camera_mount(geometry=None):
    """The mount body -> camera: at the centre of the box's -z face of the faceted geometry,
    rotated by pi about body x so that the camera's +z (the optical axis) is the body -z
    boresight of paper B (B-4).

    Parameters
    ----------
    geometry : tuple, optional
        `default_papers_geometry(details=True)` (its default when None).

    Returns
    -------
    translation : ndarray, shape (3,)
        Camera origin in body axes [m].
    rotation : ndarray, shape (4,)
        Quaternion body <- camera (x, y, z, w).
    """
    _, d = geometry or default_papers_geometry(details=True)
    c = d["box_edges_m"][2]
    return np.array([0.0, 0.0, -c / 2.0]) - np.asarray(d["cm_offset_m"]), np.array([1.0, 0.0, 0.0, 0.0])


def static_mounts(geometry=None):
    """The body-fixed mounts (/tf_static).

    Parameters
    ----------
    geometry : tuple, optional
        `default_papers_geometry(details=True)` (its default when None).

    Returns
    -------
    list of (parent, child, translation (3,) [m], rotation (4,) x, y, z, w)
        body -> magnetometer, gyro, camera.
    """
    ident = np.array([0.0, 0.0, 0.0, 1.0])
    t_cam, q_cam = camera_mount(geometry)
    return [("body", "magnetometer", np.zeros(3), ident), ("body", "gyro", np.zeros(3), ident),
            ("body", "camera", t_cam, q_cam)]


def requirement_margins(angles_deg, rates_deg_s, req=REQUIREMENT):
    """Instantaneous margins of R1 and R2 [A, sec. 2] per axis: 1 - |x| / limit (1 on the
    reference, 0 on the limit, negative beyond it); their minimum over the steady-state window
    is the margin `sat_sim.analysis.evaluate` reports.

    Parameters
    ----------
    angles_deg : array_like, shape (K, 3)
        Roll, pitch, yaw relative to the orbital frame [deg].
    rates_deg_s : array_like, shape (K, 3)
        Body rates relative to the orbital frame [deg/s].
    req : dict, optional
        The requirement (`sat_common.requirement.REQUIREMENT`).

    Returns
    -------
    angle_margin, rate_margin : ndarray, shape (K, 3)
        Dimensionless.
    """
    return (1.0 - np.abs(angles_deg) / req["angle_deg"], 1.0 - np.abs(rates_deg_s) / req["rate_deg_s"])


def attitude_series(r_eci, q_body_to_eci, omega_body, v_body, req=REQUIREMENT):
    """Attitude relative to the orbital frame and its margins at K truth samples (the offline
    analysis' own `attitude_errors`, so the topics and analysis.json agree).

    Parameters
    ----------
    r_eci : array_like, shape (K, 3)
        Truth position [m].
    q_body_to_eci : array_like, shape (K, 4)
        Truth attitude body -> ECI.
    omega_body : array_like, shape (K, 3)
        Truth inertial body rate, body axes [rad/s].
    v_body : array_like, shape (K, 3)
        Truth orbital velocity in body axes [m/s] (as /truth/odom carries it).
    req : dict, optional
        The requirement.

    Returns
    -------
    dict of ndarray, shape (K, 3)
        angles_deg (roll, pitch, yaw), rates_deg_s (body axes), angle_margin, rate_margin.
    """
    angles, rates = attitude_errors(r_eci, q_body_to_eci, omega_body, v_body)
    am, rm = requirement_margins(angles, rates, req)
    return {"angles_deg": angles, "rates_deg_s": rates, "angle_margin": am, "rate_margin": rm}


# --- marker geometry --------------------------------------------------------------------------
def box_triangles(center, half):
    """Triangle list of an axis-aligned box: 6 faces, 2 triangles each, wound counter-clockwise
    seen from outside.

    Parameters
    ----------
    center : array_like, shape (3,)
        Box centre [m].
    half : array_like, shape (3,)
        Half edges along x, y, z [m].

    Returns
    -------
    ndarray, shape (36, 3)
        Triangle corners [m].
    """
    c, h = np.asarray(center, dtype=float), np.asarray(half, dtype=float)
    tris = []
    for axis in range(3):
        u, w = (axis + 1) % 3, (axis + 2) % 3
        for sign in (1.0, -1.0):
            corners = []
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[w] = sign, a, b
                corners.append(c + p * h)
            quad = corners if sign > 0 else corners[::-1]
            tris += [quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]
    return np.array(tris)


def body_shape(geometry=None, wing_thickness_m=0.01):
    """The spacecraft body for a TRIANGLE_LIST marker in the body frame: the box and the two solar
    wings of the faceted geometry (default `default_papers_geometry`: the box of the paper's
    inertia and ram area, wings along +-y hinged at the top edges), centred on the box centre
    minus the centre-of-mass offset.

    Parameters
    ----------
    geometry : tuple, optional
        `default_papers_geometry(details=True)` (its default when None).
    wing_thickness_m : float, optional
        Drawn thickness of the wings [m] (the facets are flat).

    Returns
    -------
    vertices : ndarray, shape (M, 3)
        Triangle corners, body axes [m] (M a multiple of 3).
    colors : ndarray, shape (M, 4)
        RGBA per vertex (box grey, wings dark blue).
    """
    _, d = geometry or default_papers_geometry(details=True)
    a, b, c = d["box_edges_m"]
    off = np.asarray(d["cm_offset_m"], dtype=float)
    span = d["wing_span_m"]
    parts = [(box_triangles(-off, (a / 2, b / 2, c / 2)), BOX_COLOR)]
    for side in (1.0, -1.0):
        ctr = np.array([0.0, side * (b / 2 + span / 2), c / 2]) - off
        parts.append((box_triangles(ctr, (a / 2, span / 2, wing_thickness_m / 2)), WING_COLOR))
    verts = np.concatenate([p for p, _ in parts])
    cols = np.concatenate([np.tile(col, (len(p), 1)) for p, col in parts])
    return verts, cols


def graticule(radius_m=R_EARTH_M, step_deg=30.0, n_points=72):
    """Meridians and parallels on a sphere, as LINE_LIST segments, lifted GRATICULE_LIFT (0.5 %,
    32 km on the Earth) above the sphere so a depth buffer tells them from it seen from orbit
    (the prime meridian included).

    Parameters
    ----------
    radius_m : float, optional
        Sphere radius [m] (A-8).
    step_deg : float, optional
        Spacing of meridians and parallels [deg].
    n_points : int, optional
        Segments per circle.

    Returns
    -------
    ndarray, shape (2 S, 3)
        Segment end points in the Earth-fixed frame [m].
    """
    r = GRATICULE_LIFT * radius_m
    s = np.linspace(0.0, 2 * np.pi, n_points + 1)
    segs = []
    for lon in np.radians(np.arange(0.0, 180.0, step_deg)):    # great circles through the poles
        p = r * np.stack([np.cos(s) * np.cos(lon), np.cos(s) * np.sin(lon), np.sin(s)], -1)
        segs.append(np.stack([p[:-1], p[1:]], 1))
    for lat in np.radians(np.arange(-90.0 + step_deg, 90.0, step_deg)):
        p = r * np.stack([np.cos(lat) * np.cos(s), np.cos(lat) * np.sin(s), np.full_like(s, np.sin(lat))], -1)
        segs.append(np.stack([p[:-1], p[1:]], 1))
    return np.concatenate(segs).reshape(-1, 3)


def osculating_orbit(r_eci, v_eci, mu_m3_s2, n_points=181):
    """Points of the osculating Keplerian orbit through one state, ECI [m] (n_points, 3), closed
    (first point = last point). An elliptic orbit; for e -> 0 the circle of radius a.

    r(nu) = p / (1 + e cos nu) along P cos nu + Q sin nu, with the eccentricity vector
    e = ((|v|^2 - mu/|r|) r - (r . v) v) / mu, P = e / |e| (or r / |r| for a circle), Q = h x P / |h|.

    Parameters
    ----------
    r_eci, v_eci : array_like, shape (3,)
        Position [m] and velocity [m/s].
    mu_m3_s2 : float
        Gravitational parameter [m^3/s^2].
    n_points : int, optional
        Points along the orbit.

    Returns
    -------
    ndarray, shape (n_points, 3)
        Orbit points, the frame of r and v [m].
    """
    r = np.asarray(r_eci, dtype=float)
    v = np.asarray(v_eci, dtype=float)
    h = np.cross(r, v)
    rn = np.linalg.norm(r)
    e_vec = ((v @ v - mu_m3_s2 / rn) * r - (r @ v) * v) / mu_m3_s2
    e = np.linalg.norm(e_vec)
    P = e_vec / e if e > 1e-9 else r / rn
    Q = np.cross(h, P) / np.linalg.norm(h)
    p = (h @ h) / mu_m3_s2
    nu = np.linspace(0.0, 2 * np.pi, n_points)
    rad = p / (1.0 + e * np.cos(nu))
    return rad[:, None] * (np.cos(nu)[:, None] * P + np.sin(nu)[:, None] * Q)


def boresight_range(r_eci, boresight_eci, radius_m=R_EARTH_M):
    """Distance [m] from the spacecraft along a unit boresight to the near intersection with the
    Earth's sphere (A-8), NaN where the ray misses: the same ray cast as the planner's
    verification (`stereo_planner.verification.ground_points_from_state`).

    Parameters
    ----------
    r_eci, boresight_eci : array_like, shape (K, 3)
        Spacecraft position [m] and unit boresight, the same (any) frame.
    radius_m : float, optional
        Sphere radius [m].

    Returns
    -------
    ndarray, shape (K,)
    """
    r = np.asarray(r_eci, dtype=float).reshape(-1, 3)
    b = np.asarray(boresight_eci, dtype=float).reshape(-1, 3)
    pb = np.sum(r * b, -1)
    disc = pb ** 2 - (np.sum(r * r, -1) - radius_m ** 2)
    with np.errstate(invalid="ignore"):
        lam = -pb - np.sqrt(disc)
    return np.where((disc >= 0) & (lam > 0), lam, np.nan)


def scene_vectors(t_s, r_eci, v_eci, q_body_to_eci, field_body_T, dipole_body_Am2, epoch_utc):
    """The vectors the view draws at the spacecraft, in the orbital frame (they turn slowly
    there, so a low marker rate suffices): the geomagnetic field, the Sun and the commanded
    dipole; and the camera boresight's slant range to the Earth.

    Parameters
    ----------
    t_s : array_like, shape (K,)
        Sim time [s].
    r_eci, v_eci : array_like, shape (K, 3)
        Truth position [m] and velocity [m/s], ECI.
    q_body_to_eci : array_like, shape (K, 4)
        Truth attitude body -> ECI.
    field_body_T, dipole_body_Am2 : array_like, shape (K, 3)
        True field [T] and dipole command [A m^2], body axes.
    epoch_utc : str
        Epoch of t = 0 (the analytic Sun of the environment, `sun_direction_eci`).

    Returns
    -------
    dict of ndarray
        field_orbital (K, 3) unit, field_T (K,) magnitude, sun_orbital (K, 3) unit, sunlit (K,)
        bool (cylindrical shadow), dipole_orbital (K, 3) [A m^2], boresight_range_m (K,) (NaN:
        the body -z boresight misses the Earth).
    """
    t = np.asarray(t_s, dtype=float).reshape(-1)
    r = np.asarray(r_eci, dtype=float).reshape(-1, 3)
    v = np.asarray(v_eci, dtype=float).reshape(-1, 3)
    q = np.asarray(q_body_to_eci, dtype=float).reshape(-1, 4)
    C = orbital_frame(r, v)                                   # ECI -> orbital components

    def to_orbital(vec_eci):
        return np.einsum("kij,kj->ki", C, vec_eci)

    b_eci = quat_rotate(q, np.asarray(field_body_T, dtype=float).reshape(-1, 3)).reshape(-1, 3)
    m_eci = quat_rotate(q, np.asarray(dipole_body_Am2, dtype=float).reshape(-1, 3)).reshape(-1, 3)
    sun = np.asarray(sun_direction_eci(epoch_utc, t)).reshape(-1, 3)
    bn = np.linalg.norm(b_eci, axis=1)
    bore = quat_rotate(q, np.tile([0.0, 0.0, -1.0], (len(t), 1))).reshape(-1, 3)
    return {"field_orbital": to_orbital(b_eci / np.where(bn > 0, bn, 1.0)[:, None]), "field_T": bn,
            "sun_orbital": to_orbital(sun), "sunlit": np.asarray(sunlit(r, sun), dtype=bool).reshape(-1),
            "dipole_orbital": to_orbital(m_eci), "boresight_range_m": boresight_range(r, bore)}
