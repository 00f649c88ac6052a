import numpy as np

from satsim_testing import scenario_params
from sat_common.random_streams import bounded_draw, stream_rng
from sat_dynamics.attitude import quat_from_rotvec
from sat_sensors.models import SensorSuite, orbit_knowledge


def test_draws_are_reproducible_per_seed_and_within_bounds():
    p = scenario_params("default")
    a = SensorSuite.from_parameters(p, [5, 6])
    b = SensorSuite.from_parameters(p, [6])
    assert np.array_equal(a.mag_scale[1], b.mag_scale[0])        # a run's draws do not depend on batching
    assert np.all(np.abs(a.mag_scale) <= 0.1) and np.all(np.abs(a.gyro_bias) <= np.radians(0.001))
    assert not np.array_equal(a.mag_scale[0], a.mag_scale[1])


def test_streams_are_independent():
    x = stream_rng(1, "sensors.bias").uniform(size=4)
    y = stream_rng(1, "sensors.noise").uniform(size=4)
    assert not np.allclose(x, y)
    assert np.all(bounded_draw(stream_rng(1, "sensors.bias"), 2.0, 1000, "gaussian") <= 2.0)


def test_orbit_knowledge_errors():
    r = np.array([[7.0e6, 0.0, 0.0]])
    v = np.array([[0.0, -1000.0, 7400.0]])
    r_est, v_est = orbit_knowledge(r, v, [5000.0], [np.radians(1.0)])
    assert abs(np.linalg.norm(r_est) - 7.005e6) < 1e-6
    h0 = np.cross(r, v)[0]
    h1 = np.cross(r_est, v_est)[0]
    i0 = np.degrees(np.arccos(h0[2] / np.linalg.norm(h0)))
    i1 = np.degrees(np.arccos(h1[2] / np.linalg.norm(h1)))
    assert abs(abs(i1 - i0) - 1.0) < 1e-9


def test_attitude_error_is_applied_in_body_axes():
    p = scenario_params("default", [("sensors:attitude.error_distribution", "max"),
                                    ("sensors:attitude.noise_std_deg", 0.0)])
    s = SensorSuite.from_parameters(p, [1])
    assert np.allclose(np.degrees(s.att_error), 0.1)
    q = quat_from_rotvec(np.radians([[0.1, 0.1, 0.1]]))
    assert abs(np.linalg.norm(q) - 1.0) < 1e-15
