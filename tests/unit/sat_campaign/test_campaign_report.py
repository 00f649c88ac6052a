"""accuracy_campaign.py report (the design-review HTML) and apply-budget (eq. (12) and the
summation rules on a user's error table): outputs, margins, hand-computed totals, bad input."""
import csv
import json
import math
import os
import statistics

import pytest

from sat_campaign.cli import main

SHORT = ["--orbits", "0.3", "--window-start-s", "900", "--workers", "0", "--no-progress"]
# [A, Table 3] as a user's table (issue 16): nominal 0.476 deg and the 12 cases' accuracies
PAPER_CSV = "factor,D_pert\nnominal,0.476\n" + "\n".join(
    f"{n},{d}" for n, d in (("dIx", 0.478), ("dIy", 0.478), ("dIz", 0.478), ("dMa", 0.504), ("dMc", 0.536),
                            ("dBx", 0.491), ("dBy", 0.477), ("dBz", 0.561), ("dr", 0.478), ("di", 0.479),
                            ("dtheta", 0.575), ("domega", 0.679))) + "\n"
DIFFS = [0.002, 0.002, 0.002, 0.028, 0.060, 0.015, 0.001, 0.085, 0.002, 0.003, 0.099, 0.203]   # by hand


def _csv(path):
    with open(path, encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def test_report_writes_one_html_with_margins(tmp_path, capsys):
    out = str(tmp_path / "r")
    assert main(["report", "-n", "12", "--paper-readings", "supported", "--out", out] + SHORT) == 0
    text = capsys.readouterr().out
    assert "Monte Carlo q99.73" in text and "margin" in text
    with open(os.path.join(out, "report.html"), encoding="utf-8") as f:
        page = f.read()
    for needle in ("Paper A side by side", "0.6948", "+-5 deg", "+-0.01 deg/s", "250 min",
                   "data:image/png;base64,", "ECSS |sum mu| + 3 sigma + A", "git commit", "Error classes"):
        assert needle in page, needle
    totals = _csv(os.path.join(out, "totals.csv"))
    assert {t["rule"] for t in totals} >= {"eq. (12) D_lim", "worst-case sum", "RSS", "Monte Carlo q99.73"}
    for t in totals:
        req = 5.0 if t["channel"] == "pitch" else 0.01
        assert float(t["requirement"]) == req
        assert float(t["margin"]) == pytest.approx(req - float(t["value"]), rel=1e-12, abs=1e-15)
        assert t["passed"] == ("pass" if float(t["value"]) <= req else "FAIL")
    bm = _csv(os.path.join(out, "budget_margins.csv"))
    assert bm[0]["factor"] == "nominal" and bm[0]["R1 pass"] in ("pass", "FAIL") and "R2 margin" in bm[0]
    idx = _csv(os.path.join(out, "indices.csv"))
    assert len(idx) == 2 * 25 and {"ape", "rpe", "mpe", "ptp", "knowledge", "margin"} <= set(idx[0])
    assert "Sensitivities" in page and "below 1% of the requirement" in page   # the rate's xi flagged
    sens = _csv(os.path.join(out, "sensitivity_ranked.csv"))
    assert {r["channel"] for r in sens} == {"pitch", "pitch_rate"} and len(sens) == 24
    summ = _csv(os.path.join(out, "paper_summary.csv"))
    assert summ[0]["reading"] == "paper [A]" and len(summ) == 13


def test_report_threeaxis_unknown_budget_factor_is_one_line_exit_2(tmp_path, capsys):
    assert main(["report", "--model", "threeaxis", "--budget-factors", "dI_x,nope", "--out", str(tmp_path / "x"),
                 "--workers", "0", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--budget-factors: unknown factor(s) nope" in err[0]


def test_apply_budget_on_the_papers_table(tmp_path, capsys):
    p = tmp_path / "t.csv"
    p.write_text(PAPER_CSV)
    assert main(["apply-budget", str(p), "--json", "--out", str(tmp_path / "o")]) == 0
    got = json.loads(capsys.readouterr().out)
    tot = {t["rule"]: t for t in got["totals"]}
    xi = [100 * d / 0.476 for d in DIFFS]
    m, s = statistics.fmean(xi), statistics.pstdev(xi)
    assert tot["eq. (12) D_lim"]["value"] == pytest.approx(0.476 * (1 + (m + 3 * s) / 100), rel=1e-9)
    assert tot["eq. (12) D_lim"]["M_percent"] == pytest.approx(100 * 0.502 / (12 * 0.476), rel=1e-9)
    assert tot["worst-case sum"]["value"] == pytest.approx(0.476 + 0.502, rel=1e-9)       # 0.978
    assert tot["RSS"]["value"] == pytest.approx(0.476 + math.sqrt(math.fsum(d * d for d in DIFFS)), rel=1e-9)
    for t in got["totals"]:
        assert t["requirement"] == 5.0 and t["margin"] == pytest.approx(5.0 - t["value"]) and t["passed"] == "pass"
    assert "ECSS |sum mean| + 3 sigma + amplitude" not in tot                        # no such columns
    assert len(_csv(tmp_path / "o" / "applied_budget.csv")) == 12


def test_apply_budget_ecss_columns_and_requirement(tmp_path, capsys):
    p = tmp_path / "t.csv"
    p.write_text("factor,D_pert,class,mean,sigma,amplitude\nnominal,0.3,,,,\na,0.4,bias,-0.1,0.05,\n"
                 "b,0.32,periodic,,,0.02\nc,0.31,random,,0.03,\n")
    assert main(["apply-budget", str(p), "--json", "--requirement", "0.25"]) == 0
    tot = {t["rule"]: t for t in json.loads(capsys.readouterr().out)["totals"]}
    ecss = tot["ECSS |sum mean| + 3 sigma + amplitude"]
    assert ecss["value"] == pytest.approx(0.1 + 3 * math.hypot(0.05, 0.03) + 0.02, rel=1e-12)
    assert ecss["passed"] == "FAIL" and ecss["margin"] == pytest.approx(0.25 - ecss["value"])   # 0.295 > 0.25
    assert tot["worst-case sum"]["value"] == pytest.approx(0.3 + 0.1 + 0.02 + 0.01)


@pytest.mark.parametrize("text,extra,needle", [
    ("name,D\nx,1\n", [], "needs the columns"),
    ("factor,D_pert\nnominal,0.4\na,abc\n", [], "not a number"),
    ("factor,D_pert\nnominal,0.4\na,-1\n", [], ">= 0"),
    ("factor,D_pert,class\nnominal,0.4,\na,0.5,sinusoid\n", [], "class"),
    ("factor,D_pert\na,0.5\n", [], "nominal"),
    ("factor,D_pert\nnominal,0.4\na,0.5\na,0.6\n", [], "repeats"),
    ("factor,D_pert\nnominal,0.4\n", [], "no factor rows"),
    ("factor,D_pert\na,0.5\n", ["--d-nom", "0"], "--d-nom"),
    (None, [], "cannot read"),
])
def test_apply_budget_bad_input_one_line_exit_2(tmp_path, capsys, text, extra, needle):
    p = tmp_path / "t.csv"
    if text is not None:
        p.write_text(text)
    assert main(["apply-budget", str(p)] + extra) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("accuracy_campaign: error:") and needle in err[0], err


def test_plot_margin_text_names_the_requirement():
    from sat_campaign.plots import _margin_text, requirement_of
    assert requirement_of("deg") == 5.0 and requirement_of("deg/s") == 0.01 and requirement_of("min") is None
    assert _margin_text(0.4787, "deg") == "; requirement +-5 deg, margin 4.52 (pass)"
    assert _margin_text(0.02, "deg/s") == "; requirement +-0.01 deg/s, margin -0.01 (FAIL)"
    assert _margin_text(float("nan"), "deg") == ""
