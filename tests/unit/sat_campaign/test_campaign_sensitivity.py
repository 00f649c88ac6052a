"""Sensitivities (issue 16 item 3): the regression on constructed data against hand-computed
coefficients, the sweep slopes and the regression on a synthetic linear model whose answer is
known by construction, the ranked effects and the meaningless-xi flag, and the CLI smoke run."""
import csv
import json
import os

import numpy as np
import pytest

from sat_campaign import sensitivity as S
from sat_campaign.cli import main
from sat_campaign.factors import Factor
from sat_campaign.models import budget_specs, mc_specs
from sat_common.random_streams import bounded_draw, stream_rng


def test_regression_on_a_full_factorial_by_hand():
    # x1, x2 = +-1 full factorial; y = 1 + 3 x1 + 4 x2: std(x) = 1, std(y) = 5 -> beta 0.6, 0.8
    x1 = np.array([-1.0, 1.0, -1.0, 1.0])
    x2 = np.array([-1.0, -1.0, 1.0, 1.0])
    X = np.column_stack([x1, x2])
    g = S.regression(X, 1 + 3 * x1 + 4 * x2, ["a", "b"])
    assert g["R2"] == pytest.approx(1.0, abs=1e-12) and g["intercept"] == pytest.approx(1.0)
    assert [r["b_per_bound"] for r in g["rows"]] == pytest.approx([3.0, 4.0])
    assert [r["beta"] for r in g["rows"]] == pytest.approx([0.6, 0.8])
    assert [r["rank"] for r in g["rows"]] == [2, 1]
    # + the interaction x1 x2 (orthogonal to both): b unchanged, SS_res = 4, SS_tot = 100 + 4
    g = S.regression(X, 1 + 3 * x1 + 4 * x2 + x1 * x2, ["a", "b"])
    assert [r["b_per_bound"] for r in g["rows"]] == pytest.approx([3.0, 4.0])
    assert g["R2"] == pytest.approx(100.0 / 104.0)
    assert g["R2_adjusted"] == pytest.approx(1.0 - (4.0 / 104.0) * 3.0 / 1.0)     # n = 4, p = 2
    assert g["rows"][0]["beta"] == pytest.approx(3.0 / np.sqrt(26.0))
    with pytest.raises(ValueError, match="more runs than factors"):
        S.regression(X[:3], np.ones(3), ["a", "b"])


class LinearModel:
    """D = c0 + sum a_i delta_i / bound_i + (on 'lin_rate') a tiny constant: known by construction."""
    name = "linear"
    channels = ("angle", "rate")
    units = ("deg", "deg/s")
    A = {"angle": (0.3, -0.1, 0.02), "rate": (2e-6, 1e-6, 0.0)}
    C0 = {"angle": 1.0, "rate": 5e-6}
    factors = (Factor("fa", 1, 2.0, "rel", "a"), Factor("fb", 2, 0.5, "m", "b"), Factor("fc", 3, 10.0, "deg", "c"))

    def config(self):
        return {"model": self.name}

    def budget_specs(self, seed=0):
        return budget_specs([f.name for f in self.factors], seed)

    def mc_specs(self, n, seed0):
        return mc_specs(n, seed0)

    def columns(self):
        return [f"{ch}_max_abs" for ch in self.channels] + [f"delta_{f.name}" for f in self.factors]

    def deltas(self, s):
        d = np.zeros(len(self.factors))
        if s["kind"] in ("budget", "sweep"):
            i = [f.name for f in self.factors].index(s["factor"])
            d[i] = s["sign"] * self.factors[i].bound
        elif s["kind"] == "mc":
            d = bounded_draw(stream_rng(s["seed"], "campaign.pitch"), [f.bound for f in self.factors], 3, "uniform")
        return d

    def run(self, specs):
        out = []
        for s in specs:
            d = self.deltas(s)
            x = d / np.array([f.bound for f in self.factors])
            row = {f"{ch}_max_abs": self.C0[ch] + float(np.dot(self.A[ch], x)) for ch in self.channels}
            row.update({f"delta_{f.name}": float(v) for f, v in zip(self.factors, d)})
            out.append(row)
        return out


def test_sweep_slopes_and_regression_agree_on_a_linear_model(tmp_path):
    from sat_campaign.budget import budget_table
    from sat_campaign.distributed import execute
    m = LinearModel()
    out = str(tmp_path)
    rows, _ = execute(m, m.budget_specs() + m.mc_specs(40, 7), out, workers=0, progress=False)
    brows = [r for r in rows if r["kind"] != "mc"]
    tab, summ = budget_table(brows, m)
    X, names = S.draws_matrix(rows, m), [f.name for f in m.factors]
    assert np.all(np.abs(X) <= 1.0) and X.shape == (40, 3)
    res = S.analyse(m, out, brows, tab, summ, [r for r in rows if r["kind"] == "mc"], X, None,
                    (-2.0, -1.0, -0.5, 0.5, 1.0, 2.0), plots=False, draw_names=names, workers=0, progress=False)
    for s in res["slopes"]:
        i = names.index(s["factor"])
        for ch in m.channels:
            assert s[f"{ch}_slope"] == pytest.approx(m.A[ch][i], rel=1e-9, abs=1e-15)
            assert s[f"{ch}_central"] == pytest.approx(m.A[ch][i], rel=1e-9, abs=1e-15)
            g = next(r for r in res["regression"] if r["channel"] == ch and r["factor"] == s["factor"])
            assert g["b_per_bound"] == pytest.approx(s[f"{ch}_slope"], rel=1e-7, abs=1e-13)
    assert res["regression_R2"]["angle"] == pytest.approx(1.0, abs=1e-12)
    # the sweep table holds D(k) = c0 + a k at every multiple, k = 0 the nominal; sign read back as float
    sw = {(r["factor"], r["multiple"]): r for r in res["sweep"]}
    assert sw[("fb", -0.5)]["angle"] == pytest.approx(1.0 + 0.05)
    assert sw[("fa", 0.0)]["angle"] == 1.0 and sw[("fa", 2.0)]["angle_change"] == pytest.approx(0.6)
    with open(os.path.join(out, "sweep.csv"), encoding="utf-8") as f:
        assert {r["sign"] for r in csv.DictReader(f)} == {"-2.0", "-1.0", "-0.5", "0.5", "1.0", "2.0"}
    again, info = S.run_sweep(m, out, ["fa"], (-0.5, 2.0), nominal_row=brows[0], workers=0, progress=False)
    assert info["computed"] == 0 and [r["sign"] for r in again[1:]] == [-0.5, 2.0]   # resumed, bit-exact
    # ranked effects: |a| of the angle at +-bound = 0.3, 0.1, 0.02 (fractions of R1 = 5 deg)
    rk = res["ranked"]["angle"]
    assert [r["factor"] for r in rk] == ["fa", "fb", "fc"]
    assert rk[0]["plus_bound_change"] == pytest.approx(0.3) and rk[0]["minus_bound_change"] == pytest.approx(-0.3)
    assert rk[1]["of_requirement"] == pytest.approx(0.1 / 5.0)
    # the rate nominal 5e-6 deg/s is 0.05 % of R2: its xi (40 %) are flagged, the angle's are not;
    # 40 runs for 3 factors (more than 10 per factor): no regression warning
    assert len(res["warnings"]) == 1 and res["warnings"][0].startswith("warning: rate:")
    ab = {r["factor"]: r for r in res["absolute"]}
    assert ab["fa"]["rate_abs"] == pytest.approx(2e-6) and ab["fa"]["rate_xi"] == pytest.approx(40.0)
    assert ab["fa"]["rate_xi_meaningful"] is False and ab["fa"]["angle_xi_meaningful"] is True
    assert ab["fa"]["rate_of_requirement"] == pytest.approx(2e-4)


def test_xi_meaningful_threshold():
    assert S.xi_meaningful(0.05, 5.0) and not S.xi_meaningful(0.0499, 5.0)
    assert S.xi_meaningful(1e-4, 0.01) and not S.xi_meaningful(5.3e-6, 0.01)
    assert not S.xi_meaningful(float("nan"), 5.0)


def test_sweep_rejects_unknown_factor():
    with pytest.raises(ValueError, match="unknown factor"):
        S.sweep_specs(LinearModel(), ["nope"])


def test_cli_sensitivity_smoke(tmp_path, capsys):
    out = str(tmp_path / "s")
    assert main(["sensitivity", "-n", "16", "--factors", "dtheta,domega", "--multiples=-1,0.5,1",
                 "--orbits", "0.3", "--window-start-s", "900", "--workers", "0", "--no-progress",
                 "--out", out]) == 0
    cap = capsys.readouterr()
    assert "largest effects" in cap.out
    with open(os.path.join(out, "sensitivity.json"), encoding="utf-8") as f:
        res = json.load(f)
    assert res["sweep_factors"] == ["dtheta", "domega"] and len(res["sweep"]) == 2 * 4
    assert {r["channel"] for r in res["regression"]} == {"pitch", "pitch_rate"}
    assert any("16 Monte Carlo runs for 12 factors" in w for w in res["warnings"])
    assert "16 Monte Carlo runs for 12 factors" in cap.err
    for name in ("sensitivity_tornado.png", "sensitivity_sweep.png", "sensitivity_regression.csv"):
        assert os.path.exists(os.path.join(out, name))


def test_cli_sensitivity_bad_input_is_one_line(tmp_path, capsys):
    for extra in (["--multiples", "a,b"], ["--factors", "nope"]):
        assert main(["sensitivity", "-n", "0", "--orbits", "0.05", "--window-start-s", "60", "--workers", "0",
                     "--no-progress", "--out", str(tmp_path / "b")] + extra) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "error" in err[0]
