"""Sensor messages carry the covariance of the noise model (issue 15 item 6): the magnetometer's
magnetic_field_covariance and the gyro's angular_velocity_covariance are diag(std^2) of the
white noise (sat_sensors.models.SensorSuite.noise_covariances), row-major, values by hand."""
import math

import numpy as np

from satsim_testing import scenario_params
from sat_common.codecs import gyro_msg, magnetic_field_msg
from sat_sensors.models import SensorSuite


def test_noise_covariances_by_hand():
    p = scenario_params("default", [("magnetometer.noise_std_T", 3e-7), ("gyro.noise_std_deg_s", 0.002)])
    cov = SensorSuite.from_parameters(p, [7]).noise_covariances
    assert np.array_equal(cov["magnetometer"], np.diag([9e-14] * 3))
    w = math.radians(0.002) ** 2
    assert np.allclose(cov["gyro"], np.diag([w] * 3), rtol=1e-15, atol=0)
    assert cov["gyro"][0, 1] == 0.0


def test_messages_carry_the_covariance_row_major():
    c = np.arange(9.0).reshape(3, 3) * 1e-14
    m = magnetic_field_msg(5, "body", [1e-5, 2e-5, 3e-5], c)
    assert list(m.magnetic_field_covariance) == [k * 1e-14 for k in range(9)]
    g = gyro_msg(5, [0.1, 0.2, 0.3], c * 1e6)
    assert list(g.angular_velocity_covariance) == [float(x) for x in np.ravel(c * 1e6)]
    assert g.orientation_covariance[0] == -1.0 and g.linear_acceleration_covariance[0] == -1.0
    # without one: zeros (REP 145: unknown), as the true field's message
    assert list(magnetic_field_msg(5, "body", [0.0, 0.0, 1.0]).magnetic_field_covariance) == [0.0] * 9
