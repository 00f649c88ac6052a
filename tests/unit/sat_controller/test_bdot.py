import numpy as np
import pytest

from sat_controller.bdot import BdotController, bdot_dipole, saturate_dipole


def test_bdot_opposes_field_change():
    m = bdot_dipole([1e-6, 0.0, 0.0], [0.0, 0.0, 0.0], 1.0, 1e7)
    assert np.allclose(m, [-10.0, 0.0, 0.0])


def test_clip_is_per_axis_and_scale_keeps_direction():
    m = np.array([[30.0, -5.0, 2.0]])
    assert np.allclose(saturate_dipole(m, 10.0, "clip"), [[10.0, -5.0, 2.0]])
    s = saturate_dipole(m, 10.0, "scale")
    assert np.allclose(s, m / 3.0)
    assert np.allclose(np.cross(s, m), 0.0)
    with pytest.raises(ValueError):
        saturate_dipole(m, 10.0, "nope")


def test_first_sample_gives_zero_then_difference():
    c = BdotController(2, 1.0, 1e7, 10.0)
    assert np.all(c.step([[1e-5, 0, 0], [0, 1e-5, 0]]) == 0.0)
    m = c.step([[1e-5 + 2e-7, 0, 0], [0, 1e-5, -3e-6]])
    assert np.allclose(m, [[-2.0, 0, 0], [0, 0, 10.0]])
