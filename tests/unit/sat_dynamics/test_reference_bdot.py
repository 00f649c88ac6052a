"""Acceptance 1 (in-process half): the in-process driver reproduces the Basilisk reference."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from satsim_testing import scenario_params
from sat_sim.driver import InProcessDriver
from sat_sim.launcher import detumble_summary


@pytest.fixture(scope="module")
def run():
    d = InProcessDriver(scenario_params("reference_bdot"), [0])
    return d.run(record_every=1)


def test_reference_samples_agree(run, reference):
    idx = np.rint(reference["t_s"]).astype(int)          # 1 s ticks -> row index
    assert np.allclose(run["t_s"][idx], reference["t_s"], atol=1e-9)
    w = np.degrees(run["omega"][0, idx])
    w_ref = np.c_[reference["wx_dps"], reference["wy_dps"], reference["wz_dps"]]
    assert np.abs(w - w_ref).max() < 0.01
    B = run["field_body"][0, idx]
    B_ref = np.c_[reference["Bx_B_T"], reference["By_B_T"], reference["Bz_B_T"]]
    assert np.abs(B - B_ref).max() < 0.2e-6
    q_ref = Rotation.from_quat(np.c_[reference["q1"], reference["q2"], reference["q3"], reference["q0"]])
    err = np.degrees((q_ref.inv() * Rotation.from_quat(run["q"][0, idx])).magnitude())
    assert err.max() < 2.0
    m_ref = np.c_[reference["mx_Am2"], reference["my_Am2"], reference["mz_Am2"]]
    assert np.abs(run["dipole"][0, idx] - m_ref).max() < 0.05   # same law, same sampling


def test_detumble_time_matches_reference(run):
    s = detumble_summary(run["t_s"], run["omega"][0])
    assert s["detumble_time_s"] == pytest.approx(4944.0, rel=0.01)
    assert s["final_rate_norm_deg_s"] == pytest.approx(0.118, abs=0.002)
