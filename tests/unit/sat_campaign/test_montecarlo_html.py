"""sat_campaign.report.write_montecarlo_html (issue 15 item 5): the requirement Monte Carlo's
self-contained page, from a report dict whose figures are written by hand."""
import re

from browser_support import self_contained
from sat_campaign.report import montecarlo_requirement_rows, write_montecarlo_html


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
