"""Soak run: a long run over DDS with every process's memory sampled against sim progress, and
published == recorded checked per topic (issue 6 item 5)."""
import os

import psutil

from .launcher import run_graph, summarize
from .scenario import resolve_scenario


def soak(scenario_path, run_dir, orbits, overrides=(), sample_every_ticks=200):
    """Run `orbits` orbits over DDS with each node's memory sampled.

    Parameters
    ----------
    scenario_path : str
        Scenario YAML.
    run_dir : str
        Directory of the run files and the bag.
    orbits : float
        Run length [orbits].
    overrides : sequence of (str, object), optional
        Parameter overrides (sat_sim.scenario.resolve_scenario).
    sample_every_ticks : int, optional
        Ticks between RSS samples.

    Returns
    -------
    dict
        The run summary (sat_sim.launcher.summarize) plus "rss_samples" {node: [(orbit,
        rss_MB)]} (with the node's children) and "orbital_period_s".
    """
    resolved = resolve_scenario(scenario_path, list(overrides) + [("run.orbits", float(orbits)),
                                                                 ("run.duration_s", 0.0)])
    from sat_dynamics.plant import build_plant
    period = build_plant(resolved["dynamics"], [0]).orbital_period_s
    tick_s = resolved["dynamics"]["time.control_period_s"]
    samples = {}
    last = {"tick": -sample_every_ticks}

    def monitor(pids, tick):
        if tick < 0 or tick - last["tick"] < sample_every_ticks:
            return
        last["tick"] = tick
        for name, pid in pids.items():
            try:
                proc = psutil.Process(pid)
                rss = proc.memory_info().rss + sum(c.memory_info().rss for c in proc.children(recursive=True))
            except psutil.Error:
                continue
            samples.setdefault(name, []).append((tick * tick_s / period, rss / 2 ** 20))

    os.makedirs(run_dir, exist_ok=True)
    result = run_graph(resolved, run_dir, os.path.splitext(os.path.basename(scenario_path))[0], monitor=monitor)
    summary = summarize(result, "soak")
    summary["rss_samples"] = samples
    summary["orbital_period_s"] = period
    return summary


def rss_growth(samples, start_orbit, end_orbit):
    """RSS at the end minus RSS at the start of [start_orbit, end_orbit] (MB; the mean of the
    samples within 0.25 orbit of each end, to smooth allocator noise).

    Parameters
    ----------
    samples : sequence of (float, float)
        (orbit, rss_MB) of one node.
    start_orbit, end_orbit : float
        The interval [orbits].

    Returns
    -------
    float or None
        Growth [MB], None when either end has no sample.
    """
    def near(o):
        vals = [r for x, r in samples if abs(x - o) <= 0.25]
        return sum(vals) / len(vals) if vals else None
    a, b = near(start_orbit), near(end_orbit)
    return None if a is None or b is None else b - a
