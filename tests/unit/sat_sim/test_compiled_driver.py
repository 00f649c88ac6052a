"""The compiled tick loop (sat_sim.compiled_driver) gives the Python tick loop's results bit for
bit: reference_bdot with every sensor error and white noise switched on, two runs at once."""
import numpy as np
import pytest

from satsim_testing import scenario_params
from sat_sim.driver import InProcessDriver

NOISY = [("run.duration_s", 2500.0),
         ("magnetometer.noise_std_T", 2.0e-7), ("magnetometer.scale_error_distribution", "uniform"),
         ("gyro.noise_std_deg_s", 0.01), ("gyro.bias_distribution", "uniform"),
         ("attitude.noise_std_deg", 0.05), ("attitude.error_distribution", "uniform"),
         ("orbit_knowledge.error_distribution", "uniform"),
         ("aerodynamic.enabled", True), ("solar.enabled", True)]
SEEDS = [3, 11]


def _pair(overrides, **run_kw):
    p = scenario_params("reference_bdot", overrides)
    py, cc = InProcessDriver(p, SEEDS), InProcessDriver(p, SEEDS)
    return py, py.run(compiled=False, **run_kw), cc, cc.run(compiled=True, **run_kw)


@pytest.mark.parametrize("every", [1, 7])
def test_compiled_loop_equals_python_loop_bit_for_bit(every):
    py, a, cc, b = _pair(NOISY, record_every=every)
    assert set(a) == set(b)
    assert a["q"].shape == (2, 2500 // every + 1, 4)
    assert np.abs(a["magnetometer"][:, 1:] - a["field_body"][:, 1:]).max() > 1e-8   # noise on
    assert np.abs(a["held"]).max() > 0                       # constant aero + solar torques act
    for key in a:
        assert a[key].dtype == b[key].dtype, key
        assert np.array_equal(a[key], b[key]), key
    # the state left behind: attitude, rate, the B-dot memory and the noise streams
    assert np.array_equal(py.q, cc.q) and np.array_equal(py.w, cc.w)
    assert np.array_equal(py.controller._prev, cc.controller._prev)
    for g, h in zip(py.sensors.noise_rngs, cc.sensors.noise_rngs):
        assert g.standard_normal() == h.standard_normal()


def test_compiled_loop_without_record_and_with_scale_saturation():
    py, a, cc, b = _pair(NOISY + [("saturation", "scale")], record=False)
    assert a is None and b is None
    assert np.array_equal(py.q, cc.q) and np.array_equal(py.w, cc.w)


def test_reference_bdot_chooses_the_compiled_loop_and_default_keeps_python():
    from sat_sim.compiled_driver import unsupported_reason
    assert unsupported_reason(InProcessDriver(scenario_params("reference_bdot"), [0])) is None
    d = InProcessDriver(scenario_params("default", [("run.orbits", 0.01)]), [0])
    assert "Python-only" in unsupported_reason(d)
    with pytest.raises(ValueError, match="does not support"):
        d.run(compiled=True)


def test_campaign_metrics_on_the_compiled_loop_equal_the_per_tick_observer():
    from sat_campaign import batch
    p = scenario_params("reference_bdot", NOISY[1:] + [("run.duration_s", 5200.0)])
    a = batch.run_driver(InProcessDriver(p, SEEDS), 2600.0, final_state=True, compiled=False)
    b = batch.run_driver(InProcessDriver(p, SEEDS), 2600.0, final_state=True)
    assert set(a) == set(b)
    assert np.all(np.isfinite(a["detumble_s"])) and np.all(a["n_window"] == 2601)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


# ---- the real-world models (issue 14): `realistic` with a B-dot controller -----------------------
# SGP4 orbit, IGRF-14, NRLMSIS, ERFA Sun and conical shadow from the trajectory tables, facet aero
# and SRP with the Table 2 spreads, body magnetism, every sensor error of the scenario. 2000 s
# take the orbit into the Earth's shadow (entry near t = 1863 s, through the penumbra).
REAL = [("mode", "bdot"), ("run.duration_s", 2000.0)]


def _real_pair(overrides, seeds=SEEDS, run_parameters=None, **run_kw):
    p = scenario_params("realistic", overrides)
    py = InProcessDriver(p, seeds, run_parameters=run_parameters)
    cc = InProcessDriver(p, seeds, run_parameters=run_parameters)
    return py, py.run(compiled=False, **run_kw), cc, cc.run(compiled=True, **run_kw)


def test_realistic_bdot_on_the_compiled_loop_equals_python_loop_bit_for_bit():
    from sat_sim.compiled_driver import unsupported_reason
    p = scenario_params("realistic", REAL)
    assert unsupported_reason(InProcessDriver(p, SEEDS)) is None
    py, a, cc, b = _real_pair(REAL, record_every=3)
    assert set(a) == set(b)
    solar = np.linalg.norm(a["solar_pressure"], axis=-1)
    assert solar[:, 0].min() > 0 and solar[:, -1].max() == 0          # lit, then in the umbra
    drop = np.divide(solar[:, 1:], solar[:, :-1], out=np.ones_like(solar[:, 1:]),
                     where=solar[:, :-1] > 0)
    assert np.any((drop > 0) & (drop < 0.9))                           # through the penumbra
    for key in ("aerodynamic", "body_magnetism"):
        assert np.all(np.abs(a[key]).max(axis=(1, 2)) > 0), key        # tick-dependent torques act
    assert np.unique(a["aerodynamic"][0, :, 0]).size > 100
    assert np.abs(a["magnetometer"][:, 1:] - a["field_body"][:, 1:]).max() > 1e-9   # noise on
    for key in a:
        assert a[key].dtype == b[key].dtype, key
        assert np.array_equal(a[key], b[key]), key
    assert np.array_equal(py.q, cc.q) and np.array_equal(py.w, cc.w)
    assert np.array_equal(py.controller._prev, cc.controller._prev)
    assert np.array_equal(py.dipole_saturations, cc.dipole_saturations)
    for g, h in zip(py.sensors.noise_rngs, cc.sensors.noise_rngs):
        assert g.standard_normal() == h.standard_normal()


def test_realistic_per_run_epochs_campaign_metrics_on_the_compiled_loop_equal_the_observer():
    """Runs with their own epochs and TLE rows (the requirement Monte Carlo's real-world form,
    driver.build_plant_per_run), clip saturation, metrics per block against the per-tick observer."""
    from sat_campaign import batch
    from sat_controller.onboard import parameters_at_epoch
    over = [("mode", "bdot"), ("run.duration_s", 1200.0), ("saturation", "clip")]
    p = scenario_params("realistic", over)
    rp = [parameters_at_epoch(p, e) for e in ("2026-03-20T12:00:00Z", "2026-07-01T03:20:00Z")]
    a = batch.run_driver(InProcessDriver(p, SEEDS, run_parameters=rp), 600.0, final_state=True,
                         compiled=False)
    b = batch.run_driver(InProcessDriver(p, SEEDS, run_parameters=rp), 600.0, final_state=True)
    assert set(a) == set(b) and np.all(a["n_window"] == 601)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


@pytest.mark.parametrize("over, reason", [
    ([], "Python-only"),                                                   # the auto controller
    ([("mode", "bdot"), ("solar.model", "physical")], "physical solar torque"),
    ([("mode", "bdot"), ("aerodynamic.model", "physical")], "physical aerodynamic torque"),
    ([("mode", "bdot"), ("eclipse.model", "cylindrical")], "shadow model 'cylindrical'"),
    ([("mode", "bdot"), ("orbit_knowledge.model", "sgp4")], "orbit knowledge sgp4"),
])
def test_realistic_runs_the_compiled_loop_declines_say_why(over, reason):
    d = InProcessDriver(scenario_params("realistic", over + [("run.duration_s", 20.0)]), [0])
    with pytest.raises(ValueError, match="does not support this run: .*" + reason):
        d.run(compiled=True)


def test_facets_without_tables_keep_the_python_loop():
    from sat_sim.compiled_driver import unsupported_reason
    d = InProcessDriver(scenario_params("reference_bdot", [("aerodynamic.enabled", True),
                                                           ("aerodynamic.model", "facets")]), [0])
    assert "facet torques in trajectory.mode analytic" in unsupported_reason(d)
