"""The campaigns' self-contained pages (issue 15 item 5): the requirement Monte Carlo's
montecarlo.html (sat_campaign.report.write_montecarlo_html) from a report dict whose figures are
written by hand, and the accuracy campaign's campaign.html of its budget and montecarlo commands
(write_campaign_html) by hand and from tiny runs."""
import os
import re

from browser_support import self_contained
from sat_campaign.cli import main
from sat_campaign.report import (campaign_margin_rows, montecarlo_requirement_rows, write_campaign_html,
                                 write_montecarlo_html)


def report(passed=3, runs=4):
    return {"runs": runs, "passed": passed, "success_rate": passed / runs, "ci95_wilson": [0.3, 0.95],
            "acquisition_time": {"acquired_for_good": 4, "never": 0, "within_250_min": 3},
            "config": {"scenario": "default", "seeds": [7, 10], "orbits": 10.0, "disturbance": "physical",
                       "controller": "auto"},
            "angle_deg": {"per_run_max_abs_p99_73": [2.5, 4.0, 5.5], "pooled_three_sigma": [1.0, 2.0, 3.0]},
            "rate_deg_s": {"per_run_max_abs_p99_73": [0.005, 0.002, 0.009], "pooled_three_sigma": [0.001, 0.001, 0.004]}}


def test_requirement_rows_by_hand():
    rows = montecarlo_requirement_rows(report())
    r1 = [(r["axis"], r["margin"], r["pass"]) for r in rows if r["id"] == "R1"]
    assert r1 == [("roll", "+50%", "pass"), ("pitch", "+20%", "pass"), ("yaw", "-10%", "FAIL"),
                  ("roll", "+80%", "pass"), ("pitch", "+60%", "pass"), ("yaw", "+40%", "pass")]
    r2 = [r["margin"] for r in rows if r["id"] == "R2"]
    assert r2 == ["+50%", "+80%", "+10%", "+90%", "+90%", "+60%"]
    r3 = next(r for r in rows if r["id"] == "R3")
    assert r3["value"] == "3/4" and r3["pass"] == "FAIL"
    total = rows[-1]
    assert total["value"] == "75.0 % [30.0, 95.0]" and total["pass"] == "FAIL"
    assert montecarlo_requirement_rows(report(4, 4))[-1]["pass"] == "pass"


def test_page_is_self_contained_with_the_plot(tmp_path):
    png = tmp_path / "montecarlo.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 64)
    path = write_montecarlo_html(str(tmp_path), report(), [str(png)], text="requirement Monte Carlo: 4 runs")
    page = open(path, encoding="utf-8").read()
    assert path.endswith("montecarlo.html") and self_contained(page)
    assert len(re.findall(r'<img [^>]*src="data:image/png;base64,', page)) == 1
    for needle in ("Requirement Monte Carlo: 4 runs, scenario default", "seeds 7..10", "3/4 runs met R1-R3",
                   "+-5 deg", "+-0.01 deg/s", "250 min", '<td class="fail">FAIL</td>', "<td>-10%</td>",
                   "<pre>requirement Monte Carlo: 4 runs</pre>"):
        assert needle in page, needle


def test_campaign_margin_rows_by_hand():
    budget = {"pitch": {"D_lim": 0.5, "unit": "deg"}, "pitch_rate": {"D_lim": 0.012, "unit": "deg/s"},
              "h_wheel": {"D_lim": 0.3, "unit": "N m s"}, "yaw": {"D_lim": None, "unit": "deg"}}
    mc = {"pitch": {"quantile": 1.0, "unit": "deg"}}
    rows = campaign_margin_rows(budget, mc)
    got = [(r["id"], r["channel"], r["figure"], r["margin"], r["pass"]) for r in rows]
    assert got == [("R1", "pitch", "D_lim, eq. (12)", "+90%", "pass"), ("R2", "pitch_rate", "D_lim, eq. (12)", "-20%", "FAIL"),
                   ("-", "h_wheel", "D_lim, eq. (12)", None, None), ("R1", "yaw", "D_lim, eq. (12)", None, None),
                   ("R1", "pitch", "Monte Carlo q99.73", "+80%", "pass")]


def test_campaign_page_escapes_the_table_and_leaves_out_missing_plots(tmp_path):
    budget = {"pitch": {"D_lim": 0.5, "unit": "deg"}}
    path = write_campaign_html(str(tmp_path), "budget", "pitch", "case <1> & 2", budget, plots=[str(tmp_path / "no.png")])
    page = open(path, encoding="utf-8").read()
    assert path.endswith("campaign.html") and self_contained(page) and "<img" not in page
    assert "<pre>case &lt;1&gt; &amp; 2</pre>" in page and "<td>+90%</td>" in page


def test_budget_and_montecarlo_commands_write_campaign_html(tmp_path, capsys):
    short = ["--model", "pitch", "--orbits", "0.2", "--window-start-s", "600", "--workers", "0", "--no-progress"]
    for cmd, extra in (("budget", []), ("montecarlo", ["-n", "4", "--no-budget"])):
        out = str(tmp_path / cmd)
        assert main([cmd, "--out", out] + extra + short) == 0
        printed = capsys.readouterr().out
        page = open(os.path.join(out, "campaign.html"), encoding="utf-8").read()
        assert self_contained(page) and f"<title>Accuracy campaign: {cmd}, pitch model</title>" in page
        assert len(re.findall(r'<img [^>]*src="data:image/png;base64,', page)) >= 1
        first_line = printed.splitlines()[0]
        assert first_line.split(",")[0] in page                        # the printed table is on the page
        figure = "D_lim, eq. (12)" if cmd == "budget" else "Monte Carlo q99.73"
        assert f"<td>{figure}</td>" in page and "+-5" in page and "+-0.01" in page
