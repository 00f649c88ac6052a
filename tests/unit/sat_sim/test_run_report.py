"""sat_sim.run_report (issue 15 item 5): the run's analysis.html from a summary whose figures are
written by hand (the known answer of test_analysis.py's synthetic run: roll 2, pitch -3, yaw 4.5
deg, yaw rate 0.008 deg/s, acquired at 6,000 s), and the page analyse_bag writes beside the
other outputs."""
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sat_common.requirement import REQUIREMENT  # noqa: E402
from sat_sim.run_report import requirement_margin_rows, write_run_html  # noqa: E402
from browser_support import self_contained  # noqa: E402


def summary(acquired_s=6000.0, window=True):
    s = {"requirement": dict(REQUIREMENT), "detumble_time_s": 1200.0, "acquisition_time_s": acquired_s,
         "duration_s": 20000.0, "window": [15000.0, 20000.0], "passed": window and acquired_s is not None,
         "reason": "pass", "bag": "/runs/default-seed1/bag"}
    if window:
        s["angle_deg"] = {"max_abs": [2.0, 3.0, 4.5], "mean": [0.0, -3.0, 4.5], "std": [1.41, 0.0, 0.0],
                          "three_sigma": [4.24, 3.0, 4.5]}
        s["rate_deg_s"] = {"max_abs": [0.0, 0.0, 0.008], "mean": [0.0, 0.0, 0.008], "std": [0.0, 0.0, 0.0],
                           "three_sigma": [0.0, 0.0, 0.008]}
        s["margin_angle"], s["margin_rate"] = [0.6, 0.4, 0.1], [1.0, 1.0, 0.2]
    return s


def test_requirement_rows_hold_the_margins_by_hand():
    rows = requirement_margin_rows(summary())
    got = [(r["id"], r["margin"], r["pass"]) for r in rows]
    assert got == [("R1", "+60%", "pass"), ("R1", "+40%", "pass"), ("R1", "+10%", "pass"),
                   ("R2", "+100%", "pass"), ("R2", "+100%", "pass"), ("R2", "+20%", "pass"),
                   ("R3", "+60%", "pass")]                  # 6000 s = 100 min of 250 min
    assert rows[-1]["value"] == 100.0 and rows[2]["limit"] == "+-5" and rows[5]["limit"] == "+-0.01"


def test_a_run_never_acquired_and_ending_before_the_window_fails_every_row():
    rows = requirement_margin_rows(summary(acquired_s=None, window=False))
    assert [r["pass"] for r in rows] == ["FAIL"] * 7 and all(r["value"] is None for r in rows)


def test_page_is_self_contained_with_summary_table_and_every_plot(tmp_path):
    plots = []
    for name in ("a", "b"):
        fig, ax = plt.subplots(figsize=(2, 1))
        ax.plot([0, 1], [0, 1])
        plots.append(str(tmp_path / f"analysis_{name}.png"))
        fig.savefig(plots[-1])
        plt.close(fig)
    path = write_run_html(summary(), str(tmp_path), plots + [str(tmp_path / "missing.png")])
    assert path == str(tmp_path / "analysis.html")
    page = open(path, encoding="utf-8").read()
    assert self_contained(page)
    assert len(re.findall(r'<img [^>]*src="data:image/png;base64,', page)) == 2
    assert "<title>satsim run default-seed1</title>" in page and "<b>PASS</b>" in page
    for needle in ("+-5 deg", "+-0.01 deg/s", "250 min", "<td>+10%</td>", "<td>+20%</td>", "acquisition time [min]",
                   "steady state from 15000 s"):
        assert needle in page, needle


def test_analyse_bag_writes_the_page_beside_the_other_outputs(tmp_path):
    from test_analysis import write_bag

    import numpy as np
    from sat_sim.analysis import analyse_bag
    t = np.arange(0, 1000.0 + 1, 10.0)
    write_bag(str(tmp_path / "bag"), t, np.zeros((len(t), 3)), np.zeros((len(t), 3)))
    s = analyse_bag(str(tmp_path / "bag"))
    assert s["outputs"]["html"] == str(tmp_path / "analysis.html")
    page = open(s["outputs"]["html"], encoding="utf-8").read()
    n_png = len([f for f in os.listdir(tmp_path) if f.endswith(".png")])
    assert n_png >= 2 and len(re.findall(r'src="data:image/png;base64,', page)) == n_png
    assert "run ends before the steady-state window" in page and "<b>FAIL</b>" in page
