"""Physical aero/solar models: maxima along the orbit in the hold equal Table 1 (by calibration),
eclipse zero, ephemeris at the March equinox, constant models unchanged."""
import numpy as np
import pytest

from satsim_testing import scenario_params
from sat_dynamics.attitude import orbital_frame, quat_from_matrix
from sat_dynamics.environment import EnvironmentModel, orbit_state, sun_direction_eci, sunlit
from sat_dynamics.parameters import TABLE1_AERO_NM, TABLE1_SOLAR_NM
from sat_dynamics.plant import build_plant


def test_sun_at_equinox_and_solstice():
    s = sun_direction_eci("2026-03-20T14:46:00Z", 0.0)     # March equinox 2026 ~14:46 UTC
    assert np.degrees(np.arctan2(s[1], s[0])) % 360 == pytest.approx(0.0, abs=0.05) or \
        np.degrees(np.arctan2(s[1], s[0])) % 360 == pytest.approx(360.0, abs=0.05)
    s = sun_direction_eci("2026-06-21T08:24:00Z", 0.0)
    assert np.degrees(np.arcsin(s[2])) == pytest.approx(23.44, abs=0.02)


def test_cylindrical_shadow():
    s = np.array([[1.0, 0.0, 0.0]])
    assert sunlit(np.array([[-7e6, 0.0, 0.0]]), s)[0] == 0.0
    assert sunlit(np.array([[-7e6, 6.5e6, 0.0]]), s)[0] == 1.0
    assert sunlit(np.array([[7e6, 0.0, 0.0]]), s)[0] == 1.0


def test_physical_maxima_equal_table1_in_hold():
    p = scenario_params("default", [("aerodynamic.model", "physical"), ("solar.model", "physical"),
                                    ("aerodynamic.spread_distribution", "none"),
                                    ("solar.spread_distribution", "none"), ("orbit.raan_deg", 337.5)])
    plant = build_plant(p, [1])
    env = EnvironmentModel.from_parameters(p, plant, [1])
    T = plant.orbital_period_s
    pa, ps, dark = np.zeros(3), np.zeros(3), 0
    for t in np.linspace(0, T, 1441)[:-1]:
        r, v = orbit_state(plant, t)
        q = quat_from_matrix(np.transpose(orbital_frame(r, v), (0, 2, 1)))
        e = env.evaluate(t, r, q)
        pa = np.maximum(pa, np.abs(e["aerodynamic"][0]))
        ps = np.maximum(ps, np.abs(e["solar_pressure"][0]))
        dark += np.all(e["solar_pressure"][0] == 0)
    assert pa == pytest.approx(TABLE1_AERO_NM, rel=2e-3)
    assert ps == pytest.approx(TABLE1_SOLAR_NM, rel=2e-3)
    assert dark > 100          # an eclipse along a 10:30 sun-synchronous orbit
    # aero is nearly constant in body axes during the hold (only the diurnal density varies)
    assert pa[0] > 0 and pa[2] > 0
