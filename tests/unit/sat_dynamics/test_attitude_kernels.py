"""The numba row kernels behind quat_from_rotvec, orbital_frame and the sensors' orbit_knowledge
are bit-identical to the vectorised numpy forms they replaced (written out here as the
reference), over random inputs, at N = 1 (a node's tick) and N = 5000 (a campaign), and at the
edges: a zero rotation vector, the small-angle series, a node line along Z, NaN, a zero radius."""
import numpy as np
import pytest

from sat_dynamics.attitude import cross, orbital_frame, quat_from_rotvec, quat_rotate
from sat_sensors.models import orbit_knowledge


def numpy_quat_from_rotvec(v):
    v = np.atleast_2d(np.asarray(v, dtype=np.float64))
    ang = np.sqrt(np.sum(v * v, axis=-1))
    small = ang < 1e-8
    k = np.where(small, 0.5 - ang * ang / 48.0, np.sin(0.5 * ang) / np.where(small, 1.0, ang))
    return np.concatenate([v * k[:, None], np.cos(0.5 * ang)[:, None]], axis=1)


def numpy_orbital_frame(r_eci, v_eci):
    r = np.atleast_2d(np.asarray(r_eci, dtype=float))
    z = r / np.sqrt(np.sum(r * r, axis=-1))[:, None]
    y = cross(r, v_eci)
    y /= np.sqrt(np.sum(y * y, axis=-1))[:, None]
    x = cross(y, z)
    return np.stack([x, y, z], axis=-2)


def numpy_orbit_knowledge(r_eci, v_eci, dr_m, di_rad):
    r = np.atleast_2d(r_eci)
    v = np.atleast_2d(v_eci)
    node = cross([[0.0, 0.0, 1.0]], cross(r, v))
    nn = np.sqrt(np.sum(node * node, axis=-1))[:, None]
    node = np.where(nn > 0, node / np.where(nn > 0, nn, 1.0), np.array([1.0, 0.0, 0.0]))
    rot = numpy_quat_from_rotvec(node * np.asarray(di_rad).reshape(-1, 1))
    rn = np.sqrt(np.sum(r * r, axis=-1))[:, None]
    scale = (rn + np.asarray(dr_m).reshape(-1, 1)) / rn
    return quat_rotate(rot, r * scale).reshape(-1, 3), quat_rotate(rot, v / np.sqrt(scale)).reshape(-1, 3)


def _orbits(rng, n):
    r = rng.standard_normal((n, 3)) * rng.uniform(6.6e6, 4.2e7, (n, 1))
    v = rng.standard_normal((n, 3)) * rng.uniform(1e3, 8e3, (n, 1))
    return r, v


def _same(a, b):
    np.testing.assert_array_equal(np.asarray(a), np.asarray(b), strict=True)


@pytest.mark.parametrize("n", [1, 5000])
def test_quat_from_rotvec_is_the_numpy_form(n):
    rng = np.random.default_rng(n)
    for scale in (1e-12, 1e-9, 1e-8, 1e-3, 1.0, 10.0):
        v = rng.standard_normal((n, 3)) * scale
        _same(quat_from_rotvec(v), numpy_quat_from_rotvec(v))
    edges = np.array([[0.0, 0.0, 0.0], [-0.0, 0.0, -0.0], [1e-8, 0.0, 0.0], [np.nan, 0.0, 0.0],
                      [np.pi, 0.0, 0.0], [0.0, 2 * np.pi, 0.0], [1e300, 0.0, 0.0]])
    with np.errstate(all="ignore"):
        _same(quat_from_rotvec(edges), numpy_quat_from_rotvec(edges))
    _same(quat_from_rotvec([0.1, -0.2, 0.3]), numpy_quat_from_rotvec([0.1, -0.2, 0.3]))


@pytest.mark.parametrize("n", [1, 5000])
def test_orbital_frame_is_the_numpy_form(n):
    r, v = _orbits(np.random.default_rng(10 + n), n)
    _same(orbital_frame(r, v), numpy_orbital_frame(r, v))
    _same(orbital_frame(r[0], v[0]), numpy_orbital_frame(r[0], v[0]))
    degenerate = np.array([[0.0, 0.0, 0.0], [7e6, 0.0, 0.0]]), np.array([[0.0, 7.5e3, 0.0], [7.5e3, 0.0, 0.0]])
    with np.errstate(all="ignore"):
        _same(orbital_frame(*degenerate), numpy_orbital_frame(*degenerate))


@pytest.mark.parametrize("n", [1, 5000])
def test_orbit_knowledge_is_the_numpy_form(n):
    rng = np.random.default_rng(20 + n)
    r, v = _orbits(rng, n)
    dr, di = rng.normal(0.0, 100.0, n), rng.normal(0.0, 1e-3, n)
    for got, want in zip(orbit_knowledge(r, v, dr, di), numpy_orbit_knowledge(r, v, dr, di)):
        _same(got, want)
    for got, want in zip(orbit_knowledge(r, v, 25.0, 0.0), numpy_orbit_knowledge(r, v, 25.0, 0.0)):
        _same(got, want)


def test_orbit_knowledge_edges_are_the_numpy_form():
    # node line along Z (equatorial r x v: the +X fallback), a zero radius, NaN
    r = np.array([[7e6, 0.0, 0.0], [0.0, 0.0, 0.0], [np.nan, 1.0, 2.0], [0.0, 0.0, 7e6]])
    v = np.array([[0.0, 7.5e3, 0.0], [0.0, 7.5e3, 0.0], [0.0, 7.5e3, 0.0], [7.5e3, 0.0, 0.0]])
    dr, di = np.array([10.0, 10.0, 10.0, -10.0]), np.array([1e-3, 1e-3, 0.0, 2e-3])
    with np.errstate(all="ignore"):
        for got, want in zip(orbit_knowledge(r, v, dr, di), numpy_orbit_knowledge(r, v, dr, di)):
            _same(got, want)
