"""The run's plots (sat_sim.analysis._plots) and the requirement Monte Carlo's histograms
(sat_campaign.plots), drawn from synthetic data whose content is known: titles name the run,
the torque plot has gaps (not a 1e-12 floor) where a torque is zero and its legend beside the
axes, the mode axis in the order the run entered the modes, the acquisition histogram holds
every acquired run."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from sat_campaign import plots as campaign_plots  # noqa: E402
from sat_sim import analysis  # noqa: E402


@pytest.fixture
def figures(monkeypatch):
    """Keep the figures _plots closes, by file name."""
    kept = {}
    real_savefig = matplotlib.figure.Figure.savefig

    def savefig(fig, path, *a, **k):
        kept[str(path).rsplit("/", 1)[-1]] = fig
        return real_savefig(fig, path, *a, **k)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
    monkeypatch.setattr(plt, "close", lambda fig=None: None)
    yield kept
    for f in kept.values():
        plt.close(f)


def synthetic_run():
    t = np.arange(0.0, 600.0, 1.0)
    solar = np.zeros((t.size, 3))
    solar[:300, 0] = 1e-7                       # sunlit, then eclipse: exactly zero
    modes = ["hold" if k >= 400 else "acquire" if k >= 100 else "detumble" for k in range(t.size)]
    d = {"t_s": t, "dipole": (t, np.ones((t.size, 3))), "mode": modes, "label": "scenario default, seed 7",
         "/environment/torque/solar_pressure": (t, solar),
         "/environment/torque/gravity_gradient": (t, np.full((t.size, 3), 1e-6))}
    s = {"requirement": {"angle_deg": 5.0, "rate_deg_s": 0.01, "acquisition_s": 15000.0}}
    return d, np.zeros((t.size, 3)), np.zeros((t.size, 3)), s


def test_titles_torque_gaps_legend_beside_and_mode_order(tmp_path, figures, monkeypatch):
    monkeypatch.setattr(analysis, "TORQUES", ["/environment/torque/gravity_gradient",
                                              "/environment/torque/solar_pressure"])
    d, angles, rates, s = synthetic_run()
    analysis._plots(str(tmp_path), d, angles, rates, s)
    assert set(figures) >= {"analysis_angles.png", "analysis_torques.png", "analysis_mode.png", "analysis_dipole.png"}
    for name, fig in figures.items():
        assert "scenario default, seed 7" in fig.axes[0].get_title(), name
    ax = figures["analysis_torques.png"].axes[0]
    solar = [ln for ln in ax.get_lines() if ln.get_label() == "solar_pressure"][0]
    y = np.asarray(solar.get_ydata(), dtype=float)
    assert np.all(y[:300] == pytest.approx(np.sqrt(1e-14) * 1.0))   # |(1e-7, 0, 0)|
    assert np.all(np.isnan(y[300:]))                                # eclipse: a gap, no floor
    fig = figures["analysis_torques.png"]
    fig.canvas.draw()
    legend_box = ax.get_legend().get_window_extent()
    assert legend_box.x0 >= ax.get_window_extent().x1               # beside the axes, not over the curves
    mode_ax = figures["analysis_mode.png"].axes[0]
    assert [t.get_text() for t in mode_ax.get_yticklabels()] == ["detumble", "acquire", "hold"]
    line = mode_ax.get_lines()[0]
    assert list(np.asarray(line.get_ydata())[[0, 150, 500]]) == [0, 1, 2]


def test_modes_in_the_order_the_run_entered_them():
    assert analysis.modes_in_order(["detumble", "align", "detumble", "acquire", "hold", "acquire"]) == \
        ["detumble", "align", "acquire", "hold"]


def summary(runs):
    return {"passed": sum(r["passed"] for r in runs), "runs": len(runs),
            "config": {"disturbance": "constant", "scenario": "default", "seeds": [7, 7 + len(runs) - 1]}}


def run_row(acq_s):
    return {"acquisition_time_s": acq_s, "passed": acq_s is not None,
            "angle_deg": {"max_abs": [1.0, 2.0, 3.0]}, "rate_deg_s": {"max_abs": [1e-3, 2e-3, 3e-3]}}


@pytest.mark.parametrize("acq", [[3000.0] * 5 + [None], [3000.0, 3000.0 + 1e-6], [1200.0, 9000.0, None]])
def test_the_acquisition_histogram_holds_every_acquired_run(tmp_path, figures, acq):
    runs = [run_row(a) for a in acq]
    campaign_plots.requirement_histograms(runs, summary(runs), str(tmp_path / "montecarlo.png"))
    fig = figures["montecarlo.png"]
    bars = fig.axes[0].patches
    n = sum(a is not None for a in acq)
    assert sum(b.get_height() for b in bars) == n
    lo, hi = fig.axes[0].get_xlim()
    assert all(lo <= a / 60 <= hi for a in acq if a is not None)
    assert "scenario default, seeds 7.." in fig._suptitle.get_text()


def test_acquisition_bins_by_hand():
    assert campaign_plots.acquisition_bins(np.array([50.0, 50.0]), n=2).tolist() == [49.5, 50.0, 50.5]
    assert campaign_plots.acquisition_bins(np.array([10.0, 40.0]), n=3).tolist() == [10.0, 20.0, 30.0, 40.0]
    assert campaign_plots.acquisition_bins(np.array([]), n=2).tolist() == [0.0, 125.0, 250.0]
