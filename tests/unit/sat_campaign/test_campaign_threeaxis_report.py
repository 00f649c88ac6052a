"""The three-axis design-review budget (issue 16 item 6): the Monte Carlo draws re-drawn from the
seed streams (against the streams drawn by hand and the budget cases' known +-bound), the
knowledge errors of the index runs (the attitude-determination and gyro biases by construction),
and a short smoke run of `report --model threeaxis`."""
import csv
import json
import os

import numpy as np
import pytest

from sat_campaign.cli import main
from sat_campaign.factors import SIM_FACTORS, sim_factor_overrides, sim_montecarlo_overrides
from sat_campaign.models import ThreeAxisModel, resolve_threeaxis
from sat_campaign.threeaxis import index_runs, sim_draws
from sat_common.random_streams import bounded_draw, stream_rng

SHORT = [("run.duration_s", 30.0)]
NAMES = [f.name for f in SIM_FACTORS]


@pytest.fixture(scope="module")
def params():
    return resolve_threeaxis("default", SHORT)[0]


def test_sim_draws_are_the_streams_drawn_by_hand(params):
    p = {**params, **sim_montecarlo_overrides(params)}
    X = sim_draws(p, [5, 9])
    for i, seed in enumerate((5, 9)):
        g = stream_rng(seed, "sensors.bias")        # the sensors' order: mag, gyro, att, dr, di
        mag, gyro, att = (g.uniform(-1.0, 1.0, 3) for _ in range(3))
        dr, di = g.uniform(-1.0, 1.0, 1)[0], g.uniform(-1.0, 1.0, 1)[0]
        e = stream_rng(seed, "environment.plant")
        aero, solar = e.uniform(-1.0, 1.0, 3), e.uniform(-1.0, 1.0, 3)
        inertia = stream_rng(seed, "dynamics.plant").uniform(-1.0, 1.0, 3)
        want = np.concatenate([[dr, di], att, gyro, mag, inertia, aero, solar])
        assert X[i] == pytest.approx(want, rel=1e-12, abs=1e-15)
    # the uniform draw is bounded_draw's: check one against it directly
    assert X[0, NAMES.index("dMa_x")] * 0.2 == pytest.approx(
        bounded_draw(stream_rng(5, "environment.plant"), 0.2, 3, "uniform")[0], rel=1e-12)


@pytest.mark.parametrize("name,sign", [("dI_y", 1), ("dgyro_z", -1), ("dr", 1), ("datt_roll", -1)])
def test_sim_draws_of_a_budget_case_are_the_signed_unit_vector(params, name, sign):
    f = next(x for x in SIM_FACTORS if x.name == name)
    X = sim_draws({**params, **sim_factor_overrides(params, f, sign)}, [3])
    want = np.zeros(len(SIM_FACTORS))
    want[NAMES.index(name)] = sign
    assert X[0] == pytest.approx(want, abs=1e-12)


def test_index_runs_knowledge_error_is_the_sensor_bias(params):
    model = ThreeAxisModel(params, window_start_s=0.0)
    rows = {r["run_id"]: r for r in index_runs(model, ["datt_pitch", "dgyro_z"], rpe_window_s=10.0)}
    assert set(rows) == {"nominal", "datt_pitch+", "datt_pitch-", "dgyro_z+", "dgyro_z-"}
    # noise off (campaign defaults): the nominal knows its attitude and rate exactly
    for ch in ("roll", "pitch", "yaw", "rate_x", "rate_y", "rate_z"):
        assert rows["nominal"][f"knowledge_{ch}"] == pytest.approx(0.0, abs=1e-9)
    # 0.1 deg attitude-determination error about body y: the rotation from the true to the
    # determined frame is 0.1 deg about y at every tick, nothing about x and z
    assert rows["datt_pitch+"]["knowledge_pitch_mean"] == pytest.approx(0.1, rel=1e-9)
    assert rows["datt_pitch-"]["knowledge_pitch"] == pytest.approx(0.1, rel=1e-9)
    assert rows["datt_pitch-"]["knowledge_pitch_mean"] == pytest.approx(-0.1, rel=1e-9)
    assert rows["datt_pitch+"]["knowledge_roll"] == pytest.approx(0.0, abs=1e-9)
    # gyro bias 0.001 deg/s on z: gyro - truth = the bias, every tick
    assert rows["dgyro_z+"]["knowledge_rate_z"] == pytest.approx(0.001, rel=1e-9)
    assert rows["dgyro_z-"]["knowledge_rate_z_mean"] == pytest.approx(-0.001, rel=1e-9)
    assert rows["dgyro_z+"]["knowledge_rate_x"] == pytest.approx(0.0, abs=1e-12)
    n = rows["nominal"]
    assert n["roll_max_abs"] >= n["roll_ape_q9973"] >= 0 and n["roll_ptp"] >= n["roll_amp"] > 0


def test_report_threeaxis_smoke(tmp_path, capsys):
    out = str(tmp_path / "t")
    assert main(["report", "--model", "threeaxis", "--budget-factors", "datt_roll,dgyro_x", "-n", "3",
                 "--factors", "dgyro_x", "--multiples=-1,2", "--set", "run.duration_s=40", "--orbits", "0.01",
                 "--window-start-s", "0", "--rpe-window-s", "10", "--workers", "0", "--no-progress",
                 "--out", out]) == 0
    text = capsys.readouterr().out
    assert "rate_z" in text and "Monte Carlo q99.73" in text
    with open(os.path.join(out, "report.html"), encoding="utf-8") as f:
        page = f.read()
    for needle in ("Three-axis hold accuracy budget", "per axis", "+-5 deg", "+-0.01 deg/s", "250 min",
                   "Budget factors: 2 of 20", "random", "knowledge", "Sensitivities", "Paper A budgets the pitch",
                   "data:image/png;base64,"):
        assert needle in page, needle
    with open(os.path.join(out, "totals.csv"), encoding="utf-8", newline="") as f:
        totals = list(csv.DictReader(f))
    assert {t["channel"] for t in totals} == {"roll", "pitch", "yaw", "rate_x", "rate_y", "rate_z"}
    for t in totals:
        req = 5.0 if t["unit"] == "deg" else 0.01
        assert float(t["margin"]) == pytest.approx(req - float(t["value"]), rel=1e-12, abs=1e-15)
    with open(os.path.join(out, "indices.csv"), encoding="utf-8", newline="") as f:
        idx = list(csv.DictReader(f))
    assert len(idx) == 5 * 6 and {"ape", "rpe", "mpe", "knowledge_max", "margin", "passed"} <= set(idx[0])
    with open(os.path.join(out, "sensitivity.json"), encoding="utf-8") as f:
        sens = json.load(f)
    assert sens["sweep_factors"] == ["dgyro_x"] and len(sens["sweep"]) == 3


def test_realistic_budget_cases_merge_and_equal_separate_drivers():
    # the realistic scenario's frozen facet geometry used to make merge_drivers raise
    # FrozenInstanceError (budget --model threeaxis --scenario realistic crashed)
    from sat_campaign.batch import run_threeaxis
    params = resolve_threeaxis("realistic", [("run.duration_s", 20.0)])[0]
    model = ThreeAxisModel(params, "realistic", window_start_s=0.0)
    specs = [s for s in model.budget_specs() if s["run_id"] in ("nominal", "dI_x+", "dMa_y-")]
    ps = [model.run_params(s) for s in specs]
    merged = run_threeaxis(ps, [1, 1, 1], 0.0, merge=True)
    apart = run_threeaxis(ps, [1, 1, 1], 0.0, merge=False)
    for k in ("pitch_max_abs", "roll_3rms", "rate_z_max_abs"):
        assert np.array_equal(merged[k], apart[k]), k
    assert merged["roll_max_abs"][0] != merged["roll_max_abs"][1]     # the factor acts
