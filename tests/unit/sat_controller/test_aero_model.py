"""The attitude-aware on-board torque model (hold.model_preview_torques: facets): the unit-density
aerodynamic and the 1 AU solar torques against hand-computed plates, the per-axis fit recovering
known coefficients, the regressors' layout and shadow, and the scenario check that the on-board
plates are the truth's."""
import math

import numpy as np
import pytest

from satsim_testing import SCENARIOS
from sat_common.parameters import ParameterError
from sat_controller.disturbance_model import (AERO_UNIT_SCALE, SOLAR_UNIT_SCALE, FacetModelFit,
                                              aero_unit_torque, facet_regressors, regressors,
                                              solar_unit_torque)
from sat_dynamics.geometry import Facets
from sat_sim.scenario import resolve_scenario

V = 7500.0
R = 7.0e6
ONE_PLATE = Facets.from_lists([1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.5], [0.1], [0.1], [2.0])


def pitch_quat(theta):
    """body -> orbital, a rotation by theta about the common y axis."""
    return np.array([[0.0, math.sin(theta / 2), 0.0, math.cos(theta / 2)]])


def test_unit_torque_of_a_ram_plate_by_hand():
    # r along x, v along y: Z0 = x, Y0 = z, X0 = Y0 x Z0 = y, so the flow is +X0 (along track)
    r, v = np.array([[R, 0.0, 0.0]]), np.array([[0.0, V, 0.0]])
    # hold: plate +x faces the flow head on; F = -1/2 rho V^2 Cd A x; torque = (0, 0, 0.5) x F
    t = aero_unit_torque(ONE_PLATE, None, r, v, 0.0)
    np.testing.assert_allclose(t, [[0.0, 0.5 * -0.5 * V * V * 2.0 * AERO_UNIT_SCALE, 0.0]], rtol=1e-12)
    # pitched by theta: flow in body axes V (cos theta, 0, sin theta) (the body turned by +theta
    # about y sees the flow turned by -theta); F = -1/2 rho V^2 Cd A cos(theta) u
    th = math.radians(20.0)
    tq = aero_unit_torque(ONE_PLATE, pitch_quat(th), r, v, 0.0)
    u = np.array([math.cos(th), 0.0, math.sin(th)])
    F = -0.5 * V * V * 2.0 * math.cos(th) * u
    np.testing.assert_allclose(tq[0], np.cross([0.0, 0.0, 0.5], F) * AERO_UNIT_SCALE, rtol=1e-12)
    # the co-rotating atmosphere: at r along x the air moves along +y at w_E R, the flow slows
    w = 7.292e-5
    tr = aero_unit_torque(ONE_PLATE, None, r, v, w)
    np.testing.assert_allclose(tr[0, 1], 0.5 * -0.5 * (V - w * R) ** 2 * 2.0 * AERO_UNIT_SCALE, rtol=1e-12)


def test_plate_behind_the_flow_gives_nothing():
    back = Facets.from_lists([1.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.5], [0.1], [0.1], [2.0])
    r, v = np.array([[R, 0.0, 0.0]]), np.array([[0.0, V, 0.0]])
    assert np.all(aero_unit_torque(back, None, r, v, 0.0) == 0.0)


def test_solar_unit_torque_of_an_absorbing_plate_by_hand():
    # a black plate (rho_s = rho_d = 0) facing the Sun head on: F = -P A s (pushed away from the
    # Sun), torque = c x F; tilted by theta: F = -P A cos(theta) s
    black = Facets.from_lists([2.0], [1.0, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0], [0.0], [2.2])
    P = 4.56e-6
    g = solar_unit_torque(black, None, np.array([[1.0, 0.0, 0.0]]))
    np.testing.assert_allclose(g[0], np.cross([0.0, 0.3, 0.0], [-P * 2.0, 0.0, 0.0]) * SOLAR_UNIT_SCALE,
                               rtol=1e-12)
    th = math.radians(30.0)
    s = np.array([[math.cos(th), 0.0, math.sin(th)]])
    g = solar_unit_torque(black, None, s)
    np.testing.assert_allclose(g[0], np.cross([0.0, 0.3, 0.0], -P * 2.0 * math.cos(th) * s[0])
                               * SOLAR_UNIT_SCALE, rtol=1e-12)
    # the Sun behind the plate: nothing
    assert np.all(solar_unit_torque(black, None, np.array([[-1.0, 0.0, 0.0]])) == 0.0)


def test_fit_recovers_known_per_axis_coefficients():
    rng = np.random.default_rng(3)
    n, steps = 4, 400
    C_true = rng.normal(size=(n, 3, 4)) * 1e-6
    fit = FacetModelFit(n, 1.0, 1.0, 1e9, ridge=1e-14)     # alpha 1: no low-pass
    for _ in range(steps):
        psi = rng.normal(size=(n, 3, 4))
        psi[..., 0] = 1.0
        d = np.einsum("nik,nik->ni", C_true, psi)
        fit.update(psi, d, np.ones(n, dtype=bool))
    np.testing.assert_allclose(fit.coefficients(), C_true, rtol=1e-6, atol=1e-14)
    assert np.allclose(fit.fitted_s, steps * 1.0)


def test_regressors_layout_and_shadow():
    r, v = np.array([[R, 0.0, 0.0]]), np.array([[0.0, V, 0.0]])
    # the Sun along +X0 (= ECI y here): lit; the Sun behind the Earth (-r): shadow
    for sun, lit in ((np.array([0.0, 1.0, 0.0]), True), (np.array([-1.0, 0.0, 0.0]), False)):
        phi = regressors(r, v, sun)
        psi, a = facet_regressors(ONE_PLATE, phi, None, r, v, 0.0)
        assert psi.shape == (1, 3, 4)
        np.testing.assert_array_equal(psi[0, :, 0], 1.0)
        np.testing.assert_array_equal(psi[0, :, 2], a[0])
        np.testing.assert_array_equal(psi[0, :, 3], phi[0, 1] * a[0])
        np.testing.assert_allclose(a, aero_unit_torque(ONE_PLATE, None, r, v, 0.0))
        expect = solar_unit_torque(ONE_PLATE, None, np.array([[1.0, 0.0, 0.0]]))[0] if lit else 0.0
        np.testing.assert_allclose(psi[0, :, 1], expect)
        assert np.any(psi[0, :, 1] != 0.0) == lit


def test_fit_only_learns_while_active():
    fit = FacetModelFit(2, 1.0, 0.5, 100.0)
    psi = np.ones((2, 3, 4))
    fit.update(psi, np.ones((2, 3)), np.array([True, False]))
    assert fit.fitted_s[0] == 1.0 and fit.fitted_s[1] == 0.0
    assert np.all(fit.info[1] == 0.0) and np.any(fit.info[0] != 0.0)


def test_on_board_plates_must_be_the_truths():
    path = f"{SCENARIOS}/realistic.yaml"
    areas = resolve_scenario(path)["environment"]["geometry.facet_areas_m2"]
    other = [a * 1.1 for a in areas]
    with pytest.raises(ParameterError, match="differs between nodes environment and controller"):
        resolve_scenario(path, [("environment:geometry.facet_areas_m2", other)])
    # set for every node: accepted, and both see it
    r = resolve_scenario(path, [("geometry.facet_areas_m2", other)])
    assert r["controller"]["geometry.facet_areas_m2"] == other == r["environment"]["geometry.facet_areas_m2"]
