"""The two campaign models behind one interface: a run is a spec (run_id, kind, factor, sign,
seed, and for the three-axis model the parameter overrides of its case); `run_chunk(model, specs)`
computes the result rows of a chunk of specs (a Dask task; picklable, module-level).

- `PitchModel`: the linearised pitch model [A, eqs. (13)-(18)] (`pitch_model`), channels pitch
  [deg] and pitch_rate = thetadot [deg/s]; budget = the 12 cases of spec sec. 11.1 at +-bound;
  Monte Carlo = all 12 drawn per run seed from stream 'campaign.pitch'.
- `ThreeAxisModel`: the full simulation through `sat_sim.driver.InProcessDriver` (`batch`), over
  whatever controller the scenario flies; channels roll, pitch, yaw [deg] relative to the orbital
  frame and the body rates relative to it, rate_x, rate_y, rate_z [deg/s]; budget = the 20
  factors of `factors.SIM_FACTORS` at +-bound; Monte Carlo = all of them drawn per run seed.
"""
from dataclasses import asdict
import hashlib
import json
import math
import os

import numpy as np

from sat_common.random_streams import bounded_draw, stream_rng
from sat_common.requirement import REQUIREMENT

from . import factors as F
from . import pitch_model as pm
from .batch import CHANNELS as SIM_CHANNELS, UNITS as SIM_UNITS
from .statistics import metric_from_moments

STATS = ("max_abs", "3rms", "mean3std")
DEG = math.pi / 180.0


def spec(run_id, kind, factor="", sign=0, seed=0, overrides=None):
    """One run spec: what `run_chunk` computes and the results table keys its row by.

    Parameters
    ----------
    run_id : str
        Unique name of the run ('nominal', '<factor>+', '<factor>@<k>', 'mc0000007').
    kind : {'nominal', 'budget', 'sweep', 'mc'}
        What the run is for.
    factor : str, optional
        The factor set off its nominal (budget, sweep).
    sign : float, optional
        +-1 for the budget, the multiple k of the bound for a sweep.
    seed : int, optional
        The run's seed.
    overrides : dict, optional
        Parameter overrides of the run's case (three-axis model).

    Returns
    -------
    dict
        run_id, kind, factor, sign, seed, overrides.
    """
    return {"run_id": run_id, "kind": kind, "factor": factor, "sign": sign, "seed": int(seed),
            "overrides": overrides or {}}


def budget_specs(factor_names, seed=0, overrides_of=None):
    """The budget's runs: the nominal, then every factor at +bound and at -bound.

    Parameters
    ----------
    factor_names : sequence of str
        The factors.
    seed : int, optional
        The seed of every run (the budget's errors are the bounds, not draws).
    overrides_of : callable, optional
        (factor name or None, sign) -> the case's overrides (three-axis model).

    Returns
    -------
    list of dict
        The run specs (`spec`).
    """
    out = [spec("nominal", "nominal", seed=seed, overrides=overrides_of(None, 0) if overrides_of else None)]
    for name in factor_names:
        for sgn, tag in ((1, "+"), (-1, "-")):
            out.append(spec(f"{name}{tag}", "budget", name, sgn, seed,
                            overrides_of(name, sgn) if overrides_of else None))
    return out


def mc_specs(n, seed0, overrides=None):
    """The Monte Carlo's runs: seeds seed0 .. seed0 + n - 1, every factor drawn per seed.

    Parameters
    ----------
    n : int
        Number of runs.
    seed0 : int
        Seed of the first run.
    overrides : dict, optional
        Overrides of every run (three-axis: the Monte Carlo case).

    Returns
    -------
    list of dict
        The run specs (`spec`).
    """
    return [spec(f"mc{seed0 + k:07d}", "mc", seed=seed0 + k, overrides=overrides) for k in range(n)]


class PitchModel:
    """The linearised pitch model as a campaign model (module docstring): channels pitch [deg] and
    pitch_rate [deg/s], the 12 `factors.PITCH_FACTORS`.

    Parameters
    ----------
    options : pitch_model.PitchOptions, optional
        Simulation options (checked).
    data : pitch_model.PitchData, optional
        The spacecraft and orbit data.
    distribution : {'uniform', 'gaussian'}, optional
        Monte Carlo draws: uniform in +-bound, or Gaussian with bound = 3 sigma.
    """
    name = "pitch"
    channels = ("pitch", "pitch_rate")
    units = ("deg", "deg/s")

    def __init__(self, options=pm.PitchOptions(), data=pm.PitchData(), distribution="uniform"):
        self.options = options.check()
        self.data = data
        if distribution not in ("uniform", "gaussian"):
            raise ValueError(f"Monte Carlo distribution {distribution!r}: choose uniform or gaussian")
        self.distribution = distribution
        self.factors = F.PITCH_FACTORS

    def config(self):
        """The model's configuration, as the reports record it.

        Returns
        -------
        dict
            model, options, data, distribution, factors.
        """
        return {"model": self.name, "options": self.options.as_dict(), "data": asdict(self.data),
                "distribution": self.distribution,
                "factors": [f.name for f in self.factors]}

    def budget_specs(self, seed=0):
        """The budget's runs of the model's factors (`budget_specs`).

        Parameters
        ----------
        seed : int, optional
            The runs' seed.

        Returns
        -------
        list of dict
            The run specs (`spec`).
        """
        return budget_specs([f.name for f in self.factors], seed)

    def mc_specs(self, n, seed0):
        """The Monte Carlo's runs (`mc_specs`).

        Parameters
        ----------
        n : int
            Number of runs.
        seed0 : int
            Seed of the first run.

        Returns
        -------
        list of dict
            The run specs (`spec`).
        """
        return mc_specs(n, seed0)

    def deltas(self, s):
        """The factor errors of run `s`: one factor at sign x bound (budget, sweep), all drawn
        from the run seed's stream 'campaign.pitch' (Monte Carlo), or none (nominal).

        Parameters
        ----------
        s : dict
            The run spec.

        Returns
        -------
        ndarray, shape (12,)
            Errors of the factors, in `factors.PITCH_FACTORS` order (each in its factor's unit).
        """
        names = [f.name for f in self.factors]
        d = np.zeros(len(names))
        if s["kind"] in ("budget", "sweep"):      # sweep: sign = the multiple of the bound
            i = names.index(s["factor"])
            d[i] = s["sign"] * self.factors[i].bound
        elif s["kind"] == "mc":
            bounds = np.array([f.bound for f in self.factors])
            d = bounded_draw(stream_rng(s["seed"], "campaign.pitch"), bounds, len(names), self.distribution)
        return d

    def columns(self):
        """The result columns of a run row.

        Returns
        -------
        list of str
            Per channel the statistics of `STATS`, settle_s, n_window, run_steps and delta_<factor>.
        """
        cols = [f"{ch}_{m}" for ch in self.channels for m in STATS]
        return cols + ["settle_s", "n_window", "run_steps"] + [f"delta_{f.name}" for f in self.factors]

    def run(self, specs):
        """Simulate the runs `specs` together (`pitch_model.simulate`).

        Parameters
        ----------
        specs : list of dict
            The run specs.

        Returns
        -------
        list of dict
            Per run the `columns` (angles [deg], rates [deg/s], times [s]).
        """
        D = np.array([self.deltas(s) for s in specs])
        r = pm.simulate(D, self.data, self.options)
        rows = []
        for i, _ in enumerate(specs):
            row = {}
            for ch, key in (("pitch", "theta"), ("pitch_rate", "rate")):
                for m in STATS:
                    row[f"{ch}_{m}"] = float(metric_from_moments(r[f"{key}_max_abs"][i], r[f"{key}_s1"][i],
                                                                 r[f"{key}_s2"][i], r["n_window"][i], m)) / DEG
            row["settle_s"] = float(r["settle_s"][i])
            row["n_window"] = int(r["n_window"][i])
            row["run_steps"] = int(r["n_steps"])
            for f, v in zip(self.factors, D[i]):
                row[f"delta_{f.name}"] = float(v)
            rows.append(row)
        return rows


THREEAXIS_DEFAULTS = (("magnetometer.noise_std_T", 0.0), ("gyro.noise_std_deg_s", 0.0),
                      ("attitude.noise_std_deg", 0.0), ("run.orbits", 10.0), ("run.duration_s", 0.0))


def scenarios_dir():
    """ros_ws/scenarios of the repository: $SATSIM_ROOT, the source tree, or the working folder.

    Returns
    -------
    str
        The scenario folder (the working folder's, when none exists).
    """
    here = os.path.abspath(__file__)
    for root in (os.environ.get("SATSIM_ROOT"), os.path.join(here, *[os.pardir] * 4), os.getcwd()):
        if root and os.path.isdir(os.path.join(root, "ros_ws", "scenarios")):
            return os.path.normpath(os.path.join(root, "ros_ws", "scenarios"))
    return os.path.join(os.getcwd(), "ros_ws", "scenarios")


def resolve_threeaxis(scenario="default", overrides=(), scenario_dir=None, campaign_defaults=True):
    """Merged parameters of a scenario for the three-axis model: the campaign defaults (no white
    noise, which is not a Table 2 factor; 10 orbits, A-13; unless campaign_defaults=False) then
    the user's overrides.

    Parameters
    ----------
    scenario : str, optional
        Scenario name or YAML path.
    overrides : sequence of (str, object), optional
        The user's (name, value) overrides.
    scenario_dir : str, optional
        The scenario folder (default `scenarios_dir`).
    campaign_defaults : bool, optional
        Apply `THREEAXIS_DEFAULTS` first.

    Returns
    -------
    params : dict
        The merged node parameters.
    path : str
        The scenario file.
    """
    from sat_sim.scenario import merged_node_parameters, resolve_scenario, scenario_path
    path = scenario_path(scenario, scenario_dir or scenarios_dir())
    name = os.path.splitext(os.path.basename(path))[0]
    res = resolve_scenario(path, (list(THREEAXIS_DEFAULTS) if campaign_defaults else []) + list(overrides) + [("scenario", name)])
    return merged_node_parameters(res), path


class ThreeAxisModel:
    """The full simulation as a campaign model (module docstring): channels roll, pitch, yaw
    [deg] and rate_x, rate_y, rate_z [deg/s] relative to the orbital frame, the 20
    `factors.SIM_FACTORS`.

    Parameters
    ----------
    params : dict
        The scenario's merged parameters (`resolve_threeaxis`).
    scenario : str, optional
        Scenario name, for the reports.
    user_overrides : sequence of (str, object), optional
        The user's overrides, for the reports and `dds_overrides`.
    window_start_s : float, optional
        Start of the steady-state window [s] (A-13).
    distribution : {'uniform', 'gaussian'}, optional
        Monte Carlo draws: uniform in +-bound, or Gaussian with bound = 3 sigma.
    merge : bool, optional
        Step runs of different parameters as one merged driver when they can merge.
    """
    name = "threeaxis"
    channels = SIM_CHANNELS
    units = SIM_UNITS

    def __init__(self, params, scenario="default", user_overrides=(), window_start_s=REQUIREMENT["acquisition_s"],
                 distribution="uniform", merge=True):
        self.params = dict(params)
        self.scenario = scenario
        self.user_overrides = [tuple(o) for o in user_overrides]
        self.window_start_s = float(window_start_s)
        if distribution not in ("uniform", "gaussian"):
            raise ValueError(f"Monte Carlo distribution {distribution!r}: choose uniform or gaussian")
        self.distribution = distribution
        self.factors = F.SIM_FACTORS
        self.merge = merge

    def config(self):
        """The model's configuration, as the reports record it (parameters by their SHA-1).

        Returns
        -------
        dict
            model, scenario, overrides, params_sha1, window_start_s, distribution, factors.
        """
        h = hashlib.sha1(json.dumps(self.params, sort_keys=True, default=str).encode()).hexdigest()
        return {"model": self.name, "scenario": self.scenario, "overrides": self.user_overrides,
                "params_sha1": h, "window_start_s": self.window_start_s,
                "distribution": self.distribution, "factors": [f.name for f in self.factors]}

    def _case(self, name, sign):
        if name is None:
            return F.sim_nominal_overrides(self.params)
        f = next(x for x in self.factors if x.name == name)
        return F.sim_factor_overrides(self.params, f, sign)

    def budget_specs(self, seed=0):
        """The budget's runs of the model's factors, each with its case's overrides.

        Parameters
        ----------
        seed : int, optional
            The runs' seed.

        Returns
        -------
        list of dict
            The run specs (`spec`).
        """
        return budget_specs([f.name for f in self.factors], seed, self._case)

    def mc_specs(self, n, seed0):
        """The Monte Carlo's runs, with the overrides that draw every factor per seed.

        Parameters
        ----------
        n : int
            Number of runs.
        seed0 : int
            Seed of the first run.

        Returns
        -------
        list of dict
            The run specs (`spec`).
        """
        return mc_specs(n, seed0, F.sim_montecarlo_overrides(self.params, self.distribution))

    def columns(self):
        """The result columns of a run row.

        Returns
        -------
        list of str
            Per channel the statistics of `STATS`, settle_s, detumble_s, final_rate_norm_deg_s,
            n_window, run_steps.
        """
        cols = [f"{ch}_{m}" for ch in self.channels for m in STATS]
        return cols + ["settle_s", "detumble_s", "final_rate_norm_deg_s", "n_window", "run_steps"]

    def run_params(self, s):
        """The parameters of run `s`: the model's, its case's overrides, its seed.

        Parameters
        ----------
        s : dict
            The run spec.

        Returns
        -------
        dict
            The run's parameters.
        """
        p = dict(self.params)
        p.update(s["overrides"])
        p["seed"] = s["seed"]
        return p

    def run(self, specs):
        """Fly the runs `specs` together through the in-process driver (`batch.run_threeaxis`).

        Parameters
        ----------
        specs : list of dict
            The run specs.

        Returns
        -------
        list of dict
            Per run the `columns` (angles [deg], rates [deg/s], times [s]).
        """
        from .batch import run_threeaxis
        ps = [self.run_params(s) for s in specs]
        r = run_threeaxis(ps, [s["seed"] for s in specs], self.window_start_s, merge=self.merge)
        rows = []
        for i, _ in enumerate(specs):
            row = {c: float(r[c][i]) for c in self.columns() if c not in ("n_window", "run_steps")}
            row["n_window"] = int(r["n_window"][i])
            row["run_steps"] = int(r["run_steps"][i])
            rows.append(row)
        return rows

    def dds_overrides(self, s):
        """--set overrides that make the DDS graph fly run `s` alone (its seed and its case).

        Parameters
        ----------
        s : dict
            The run spec.

        Returns
        -------
        list of (str, object)
            The overrides in order: campaign defaults, the user's, the case's, the seed.
        """
        # the same order as resolve_threeaxis: campaign defaults first, the user's overrides win
        over = list(THREEAXIS_DEFAULTS) + list(self.user_overrides)
        over += [(k, v) for k, v in s["overrides"].items()]
        over.append(("seed", s["seed"]))
        return over


def run_chunk(model, specs):
    """Result rows of a chunk of runs (spec fields + model columns). A Dask task.

    Parameters
    ----------
    model : PitchModel or ThreeAxisModel
        The campaign model.
    specs : list of dict
        The run specs.

    Returns
    -------
    list of dict
        Per run run_id, kind, factor, sign, seed and the model's columns.
    """
    rows = model.run(specs)
    out = []
    for s, r in zip(specs, rows):
        row = {k: s[k] for k in ("run_id", "kind", "factor", "sign", "seed")}
        row.update(r)
        out.append(row)
    return out
