"""Batch driver: one run of a batch equals the single-run InProcessDriver to 1e-12 relative;
results do not depend on the split into batches, chunks or serial/Dask execution."""
import numpy as np

from satsim_testing import scenario_params
from sat_campaign import batch, factors as F
from sat_campaign.distributed import execute
from sat_campaign.models import PitchModel, ThreeAxisModel
from sat_campaign.pitch_model import PitchOptions
from sat_sim.driver import InProcessDriver

QUIET = [("magnetometer.noise_std_T", 0.0), ("gyro.noise_std_deg_s", 0.0), ("attitude.noise_std_deg", 0.0)]


def _close(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.all(np.abs(a - b) <= 1e-12 * np.maximum(np.abs(b), 1e-300)) or np.array_equal(a, b)


def test_merged_budget_cases_equal_single_run_driver():
    p0 = scenario_params("default", [("run.duration_s", 200.0)] + QUIET)
    cases = [(F.SIM_FACTORS[0], 1), (F.SIM_FACTORS[8], -1), (F.SIM_FACTORS[11], -1), (F.SIM_FACTORS[14], 1),
             (F.SIM_FACTORS[17], -1)]
    ps = []
    for f, s in cases:
        p = dict(p0)
        p.update(F.sim_factor_overrides(p0, f, s))
        ps.append(p)
    merged = batch.merge_drivers([InProcessDriver(p, [0]) for p in ps])
    assert len(merged.seeds) == len(ps)
    res = batch.run_driver(merged, 100.0, final_state=True)
    for i, p in enumerate(ps):
        rec = InProcessDriver(p, [0]).run(record=True)
        assert _close(res["q_end"][i], rec["q"][0, -1])
        assert _close(res["omega_end"][i], rec["omega"][0, -1])
        one = batch.run_driver(InProcessDriver(p, [0]), 100.0)
        for k in ("rate_x_max_abs", "pitch_3rms", "yaw_mean3std"):
            assert _close(res[k][i], one[k][0])
    # the cases really differ (the factors reach the plant / sensors)
    assert len({float(x) for x in res["omega_end"][:, 0]}) == len(ps)


def test_seed_batch_equals_single_runs_and_any_split():
    p = scenario_params("default", [("run.duration_s", 120.0)] + QUIET)
    p.update(F.sim_montecarlo_overrides(p))
    seeds = [3, 4, 5, 6]
    whole = batch.run_threeaxis([p] * 4, seeds, 60.0, final_state=True)
    split = [batch.run_threeaxis([p] * 2, seeds[:2], 60.0, final_state=True),
             batch.run_threeaxis([p] * 2, seeds[2:], 60.0, final_state=True)]
    for i, s in enumerate(seeds):
        rec = InProcessDriver(p, [s]).run(record=True)
        assert _close(whole["omega_end"][i], rec["omega"][0, -1])
        part = split[i // 2]
        assert _close(whole["roll_max_abs"][i], part["roll_max_abs"][i % 2])


def test_campaign_rows_independent_of_chunks_and_workers(tmp_path):
    model = PitchModel(PitchOptions(orbits=0.2, window_start_s=600.0))
    specs = model.budget_specs() + model.mc_specs(9, 100)
    a, _ = execute(model, specs, str(tmp_path / "a"), chunk_size=1, workers=0, progress=False)
    b, _ = execute(model, specs, str(tmp_path / "b"), chunk_size=7, workers=0, progress=False)
    c, _ = execute(model, specs, str(tmp_path / "c"), chunk_size=4, workers=2, progress=False)
    assert a == b == c
    assert len({r["pitch_max_abs"] for r in a if r["kind"] == "mc"}) == 9   # runs differ


def test_threeaxis_model_budget_specs_cover_every_factor_and_sign():
    p = scenario_params("default", QUIET)
    m = ThreeAxisModel(p)
    specs = m.budget_specs()
    assert len(specs) == 1 + 2 * len(F.SIM_FACTORS) == 41
    s = next(x for x in specs if x["run_id"] == "dB_y-")
    assert s["overrides"]["magnetometer.scale_error_bound"] == [0.0, -0.1, 0.0]
    assert s["overrides"]["magnetometer.scale_error_distribution"] == "max"
    assert s["overrides"]["plant.inertia_spread_distribution"] == "none"
    s = next(x for x in specs if x["run_id"] == "di+")
    assert s["overrides"]["orbit_knowledge.radius_error_bound_m"] == 0.0
    assert s["overrides"]["orbit_knowledge.inclination_error_bound_deg"] == 1.0
