"""Acceptance 4: conservation laws of the integrator and dissipation of B-dot."""
import numpy as np

from satsim_testing import scenario_params
from sat_controller.bdot import BdotController
from sat_dynamics.attitude import quat_rotate, quat_rotate_inverse
from sat_dynamics.environment import magnetic_field_eci, orbit_state
from sat_dynamics.plant import build_plant, initial_state, n_ticks
from sat_dynamics.rigid_body import propagate

FULL_TENSOR = [14.151, 0.5, -0.3, 0.5, 15.2, 0.2, -0.3, 0.2, 12.454]


def torque_free(orbits=3.0):
    p = scenario_params("reference_bdot", [("field.model", "frozen_eci"), ("field.frozen_eci_T", [0.0, 0.0, 0.0]),
                                           ("gravity_gradient", False), ("plant.inertia_kg_m2", FULL_TENSOR),
                                           ("run.duration_s", 0.0), ("run.orbits", orbits)])
    plant = build_plant(p, [0], gravity_gradient=False)
    q, w = initial_state(p, plant)
    return p, plant, q, w


def test_torque_free_conserves_momentum_and_energy():
    p, plant, q, w = torque_free()
    J = plant.inertia[0]
    H0 = quat_rotate(q, (J @ w[0])[None])[0]
    E0 = 0.5 * w[0] @ J @ w[0]
    S = plant.steps_per_tick
    norms = []
    for k in range(n_ticks(p, plant)):
        propagate(q, w, k * S, S, plant, np.zeros((1, 3)), np.zeros((1, 3)))
        if k % 500 == 0:
            norms.append(np.linalg.norm(q))
    H1 = quat_rotate(q, (J @ w[0])[None])[0]
    E1 = 0.5 * w[0] @ J @ w[0]
    assert plant.steps_per_tick * n_ticks(p, plant) > 176000       # 3 orbits at 0.1 s
    assert np.linalg.norm(H1 - H0) / np.linalg.norm(H0) < 1e-9    # inertial vector, not only |H|
    assert abs(E1 - E0) / E0 < 1e-9
    assert np.max(np.abs(np.array(norms) - 1.0)) < 1e-12


def test_bdot_never_increases_kinetic_energy_with_frozen_field():
    p = scenario_params("reference_bdot", [("field.model", "frozen_eci"), ("field.frozen_eci_T", [2e-5, -1e-5, 3e-5]),
                                           ("gravity_gradient", False)])
    plant = build_plant(p, [0], gravity_gradient=False)
    q, w = initial_state(p, plant)
    ctrl = BdotController.from_parameters(p, 1)
    J = plant.inertia[0]
    S = plant.steps_per_tick
    energy = [0.5 * w[0] @ J @ w[0]]
    for k in range(3000):
        r, _ = orbit_state(plant, k * plant.tick_ns / 1e9)
        B_body = quat_rotate_inverse(q, magnetic_field_eci(plant, 0.0, r))
        m = ctrl.step(B_body)
        propagate(q, w, k * S, S, plant, m, np.zeros((1, 3)))
        energy.append(0.5 * w[0] @ J @ w[0])
    dE = np.diff(energy)
    assert np.all(dE <= 1e-12 * energy[0])
    assert energy[-1] < 0.5 * energy[0]          # and it does dissipate
