"""Acceptance 3: environment magnitudes (gravity gradient, Table 1 body magnetism and control
capacity), and the field models against paper A's closed forms."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from satsim_testing import scenario_params
from sat_dynamics.attitude import orbital_frame
from sat_dynamics.constants import KGF_N, MU0_N_A2, R_EARTH_M
from sat_dynamics.environment import (EnvironmentModel, body_magnetism_torque, gravity_gradient_torque,
                                      magnetic_field_eci, orbit_state)
from sat_dynamics.plant import build_plant

J_DIAG = np.array([14.151, 15.200, 12.454])


def paper_orbit(n_samples=3600):
    """Paper A's orbit (A-10: i = 98 deg, r from omega0 = 0.0612 deg/s), one revolution."""
    p = scenario_params("default", [("field.model", "paper_dipole"), ("earth.rotation", False),
                                    ("plant.inertia_spread_distribution", "none"),
                                    ("aerodynamic.spread_distribution", "none"),
                                    ("solar.spread_distribution", "none"),
                                    # the paper's constant models (the default scenario flies
                                    # the physical ones at the 10:30 node)
                                    ("aerodynamic.model", "constant"), ("solar.model", "constant"),
                                    ("orbit.raan_deg", 0.0)])
    plant = build_plant(p, [0])
    ts = np.linspace(0.0, plant.orbital_period_s, n_samples, endpoint=False)
    r, v, B_orb = [], [], []
    for t in ts:
        ri, vi = orbit_state(plant, t)
        C = orbital_frame(ri, vi)[0]
        r.append(ri[0])
        v.append(vi[0])
        B_orb.append(C @ magnetic_field_eci(plant, t, ri)[0])
    return p, plant, ts, np.array(r), np.array(v), np.array(B_orb)


def test_gravity_gradient_maxima_over_attitude_sweep():
    p, plant, *_ = paper_orbit(4)
    n = plant.orbit[0, 1]
    r = np.array([plant.orbit[0, 0], 0.0, 0.0])
    angles = np.radians(np.arange(0.0, 360.0, 0.5))
    maxima = np.zeros(3)
    for axis in range(3):
        rotvec = np.zeros((len(angles), 3))
        rotvec[:, axis] = angles
        # the body turned about one axis at a time: r sweeps the plane of the other two
        r_body = Rotation.from_rotvec(rotvec).inv().apply(np.roll(r, axis + 1))
        tq = gravity_gradient_torque(r_body, np.diag(J_DIAG), plant.mu)
        maxima[axis] = np.abs(tq[:, axis]).max()
    expected = 1.5 * n ** 2 * np.abs([J_DIAG[1] - J_DIAG[2], J_DIAG[2] - J_DIAG[0], J_DIAG[0] - J_DIAG[1]])
    assert maxima == pytest.approx(expected, rel=0.005)


def test_paper_field_matches_equation_10_and_dipole_identity():
    p, plant, ts, r, v, B_orb = paper_orbit(720)
    a, n, i = plant.orbit[0, 0], plant.orbit[0, 1], plant.orbit[0, 2]
    u = n * ts
    H = 0.3 * 79.6 * (R_EARTH_M / a) ** 3
    eq10 = MU0_N_A2 * H * np.c_[np.sin(i) * np.cos(u), np.full_like(u, np.cos(i)), -2 * np.sin(i) * np.sin(u)]
    assert np.allclose(B_orb, eq10, rtol=0, atol=1e-12)
    sin_phi = np.sin(i) * np.sin(u)
    assert np.allclose(np.linalg.norm(B_orb, axis=1), MU0_N_A2 * H * np.sqrt(1 + 3 * sin_phi ** 2), rtol=1e-12)


def test_table1_body_magnetism_and_control_capacity_in_orbital_hold():
    p, plant, ts, r, v, B = paper_orbit()
    env = EnvironmentModel.from_parameters(p, plant, [0])   # m = +0.3, K = 7000 / 700 (Table 1 assumptions)
    tq = body_magnetism_torque(env.residual_dipole[0], env.induced[0], B)
    table1_bm = np.array([1.6e-6, 1.6e-6, 0.8e-6]) * KGF_N
    assert np.abs(tq).max(axis=0) == pytest.approx(table1_bm, rel=0.05)
    # |P_i| <= 10 A m^2: max |(P x B)_x| = 10 (|B_y| + |B_z|), etc.
    cap = 10.0 * np.c_[np.abs(B[:, 1]) + np.abs(B[:, 2]), np.abs(B[:, 0]) + np.abs(B[:, 2]),
                       np.abs(B[:, 0]) + np.abs(B[:, 1])].max(axis=0)
    table1_ctrl = np.array([4.8e-5, 4.9e-5, 2.6e-5]) * KGF_N
    assert cap == pytest.approx(table1_ctrl, rel=0.05)


def test_aero_and_solar_are_calibrated_to_table1():
    """Not a check of physics: the paper gives no coefficients, so they are calibrated."""
    p, plant, *_ = paper_orbit(4)
    env = EnvironmentModel.from_parameters(p, plant, [0])
    out = env.evaluate(0.0, *[orbit_state(plant, 0.0)[0]], np.array([[0.0, 0.0, 0.0, 1.0]]))
    assert np.abs(out["aerodynamic"][0]) == pytest.approx(np.array([2.3e-7, 2.4e-7, 1.9e-8]) * KGF_N, rel=1e-9)
    assert np.abs(out["solar_pressure"][0]) == pytest.approx(np.array([5.1e-7, 5.2e-7, 3.5e-8]) * KGF_N, rel=1e-9)
    assert np.allclose(out["held"], out["body_magnetism"] + out["aerodynamic"] + out["solar_pressure"])


def test_gravity_gradient_maxima_along_reference_run():
    """Along the tumbling reference run (1 s ticks) the maxima reach 1.5 n^2 |J_j - J_k|."""
    from sat_sim.driver import InProcessDriver
    run = InProcessDriver(scenario_params("reference_bdot"), [0]).run()
    tq = run["gravity_gradient"][0]
    n = math.radians(0.0612)
    expected = 1.5 * n ** 2 * np.abs([J_DIAG[1] - J_DIAG[2], J_DIAG[2] - J_DIAG[0], J_DIAG[0] - J_DIAG[1]])
    assert np.abs(tq).max(axis=0) == pytest.approx(expected, rel=0.005)
