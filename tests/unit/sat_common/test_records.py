"""The typed tick records (sat_common.records): attribute access, and the by-name access the
consumers of today's dicts use (controllers' step_measurements): an absent (None) field is a
missing key, values are the arrays themselves (no copies: the drivers' bits are the cores')."""
import numpy as np
import pytest

from sat_common.records import Command, Environment, Measurements


def test_measurements_read_by_name_as_the_controllers_read_them():
    B = np.array([[1e-5, -2e-5, 3e-5]])
    m = Measurements(magnetometer=B, gyro=np.zeros((1, 3)), t_s=12.5)
    assert m["magnetometer"] is B and m.magnetometer is B
    assert m.get("t_s", 0.0) == 12.5
    assert "gyro" in m and "wheel_momentum" not in m and 3 not in m
    assert m.get("wheel_momentum") is None and m.get("attitude", "absent") == "absent"
    with pytest.raises(KeyError):
        m["wheel_speed"]
    with pytest.raises(KeyError):
        m["no_such_field"]
    assert m.keys() == ["magnetometer", "gyro", "t_s"]
    d = m.as_dict()
    assert list(d) == ["magnetometer", "gyro", "t_s"] and d["magnetometer"] is B and d["t_s"] == 12.5


def test_replace_adds_fields_without_touching_the_original():
    m = Measurements(magnetometer=np.ones((2, 3)))
    h = np.full((2, 4), 0.25)
    m2 = m.replace(wheel_momentum=h)
    assert "wheel_momentum" not in m and m2["wheel_momentum"] is h
    assert m2.magnetometer is m.magnetometer


def test_environment_and_command_fields():
    z = np.zeros((1, 3))
    env = Environment(field_eci=z, field_body=z + 1, gravity_gradient=z + 2, body_magnetism=z + 3,
                      aerodynamic=z + 4, solar_pressure=z + 5, held=z + 6, total=z + 8)
    assert [float(env[k][0, 0]) for k in ("field_body", "held", "total")] == [1.0, 6.0, 8.0]
    assert len(env.keys()) == 8
    c = Command(dipole=np.array([[1.0, 2.0, 3.0]]))
    assert c.wheel_torque is None and "mode" not in c and c["dipole"].tolist() == [[1.0, 2.0, 3.0]]
