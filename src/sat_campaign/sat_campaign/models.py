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
    return {"run_id": run_id, "kind": kind, "factor": factor, "sign": sign, "seed": int(seed),
            "overrides": overrides or {}}


def budget_specs(factor_names, seed=0, overrides_of=None):
    out = [spec("nominal", "nominal", seed=seed, overrides=overrides_of(None, 0) if overrides_of else None)]
    for name in factor_names:
        for sgn, tag in ((1, "+"), (-1, "-")):
            out.append(spec(f"{name}{tag}", "budget", name, sgn, seed,
                            overrides_of(name, sgn) if overrides_of else None))
    return out


def mc_specs(n, seed0, overrides=None):
    return [spec(f"mc{seed0 + k:07d}", "mc", seed=seed0 + k, overrides=overrides) for k in range(n)]


class PitchModel:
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
        return {"model": self.name, "options": self.options.as_dict(), "data": asdict(self.data),
                "distribution": self.distribution,
                "factors": [f.name for f in self.factors]}

    def budget_specs(self, seed=0):
        return budget_specs([f.name for f in self.factors], seed)

    def mc_specs(self, n, seed0):
        return mc_specs(n, seed0)

    def deltas(self, s):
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
        cols = [f"{ch}_{m}" for ch in self.channels for m in STATS]
        return cols + ["settle_s", "n_window", "run_steps"] + [f"delta_{f.name}" for f in self.factors]

    def run(self, specs):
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
    """ros_ws/scenarios of the repository: $SATSIM_ROOT, the source tree, or the working folder."""
    here = os.path.abspath(__file__)
    for root in (os.environ.get("SATSIM_ROOT"), os.path.join(here, *[os.pardir] * 4), os.getcwd()):
        if root and os.path.isdir(os.path.join(root, "ros_ws", "scenarios")):
            return os.path.normpath(os.path.join(root, "ros_ws", "scenarios"))
    return os.path.join(os.getcwd(), "ros_ws", "scenarios")


def resolve_threeaxis(scenario="default", overrides=(), scenario_dir=None, campaign_defaults=True):
    """Merged parameters of a scenario for the three-axis model: the campaign defaults (no white
    noise, which is not a Table 2 factor; 10 orbits, A-13; unless campaign_defaults=False) then
    the user's overrides."""
    from sat_sim.scenario import merged_node_parameters, resolve_scenario, scenario_path
    path = scenario_path(scenario, scenario_dir or scenarios_dir())
    name = os.path.splitext(os.path.basename(path))[0]
    res = resolve_scenario(path, (list(THREEAXIS_DEFAULTS) if campaign_defaults else []) + list(overrides) + [("scenario", name)])
    return merged_node_parameters(res), path


class ThreeAxisModel:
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
        return budget_specs([f.name for f in self.factors], seed, self._case)

    def mc_specs(self, n, seed0):
        return mc_specs(n, seed0, F.sim_montecarlo_overrides(self.params, self.distribution))

    def columns(self):
        cols = [f"{ch}_{m}" for ch in self.channels for m in STATS]
        return cols + ["settle_s", "detumble_s", "final_rate_norm_deg_s", "n_window", "run_steps"]

    def run_params(self, s):
        p = dict(self.params)
        p.update(s["overrides"])
        p["seed"] = s["seed"]
        return p

    def run(self, specs):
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
        """--set overrides that make the DDS graph fly run `s` alone (its seed and its case)."""
        # the same order as resolve_threeaxis: campaign defaults first, the user's overrides win
        over = list(THREEAXIS_DEFAULTS) + list(self.user_overrides)
        over += [(k, v) for k, v in s["overrides"].items()]
        over.append(("seed", s["seed"]))
        return over


def run_chunk(model, specs):
    """Result rows of a chunk of runs (spec fields + model columns). A Dask task."""
    rows = model.run(specs)
    out = []
    for s, r in zip(specs, rows):
        row = {k: s[k] for k in ("run_id", "kind", "factor", "sign", "seed")}
        row.update(r)
        out.append(row)
    return out
