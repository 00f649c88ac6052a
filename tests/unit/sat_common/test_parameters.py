"""Acceptance 7 (start-up half): invalid parameters give one-line errors naming the parameter."""
import os
import subprocess

import pytest

from satsim_testing import ROOT, SCENARIOS
from sat_common.parameters import ParameterError
from sat_sim.scenario import resolve_scenario

DEFAULT = os.path.join(SCENARIOS, "default.yaml")


@pytest.mark.parametrize("name,value,needle", [
    ("plant.inertia_kg_m2", [14.0, 1.0, 0.0, 0.0, 15.0, 0.0, 0.0, 0.0, 12.0], "symmetric"),
    ("plant.inertia_kg_m2", [14.0, 0.0, 0.0, 0.0, -15.0, 0.0, 0.0, 0.0, 12.0], "positive definite"),
    ("plant.inertia_kg_m2", [1.0, 2.0], "9 elements"),
    ("time.integration_step_s", 0.0, "> 0"),
    ("time.integration_step_s", -0.1, "> 0"),
    ("time.control_period_s", 0.25, "whole number of integration steps"),
    ("dipole_limit_Am2", 0.0, "> 0"),
    ("orbit.inclination_deg", "ninety", "expected double"),
    ("run.orbits", float("nan"), "finite"),
    ("no_such_parameter", 1.0, "unknown parameter"),
    ("controller:bdot.gain", 1.0, "unknown parameter"),
    ("saturation", "soft", "not one of"),
])
def test_invalid_values_name_the_parameter(name, value, needle):
    with pytest.raises(ParameterError) as e:
        resolve_scenario(DEFAULT, [(name, value)])
    msg = str(e.value)
    assert needle in msg and name.split(":")[-1] in msg and "\n" not in msg


def test_malformed_yaml_and_unknown_keys(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    seed: [1, 2\n")
    with pytest.raises(ParameterError, match="malformed YAML"):
        resolve_scenario(str(bad))
    unk = tmp_path / "unk.yaml"
    unk.write_text("dynamics:\n  ros__parameters:\n    initial:\n      omega: [1.0, 2.0, 3.0]\n")
    with pytest.raises(ParameterError, match="unknown parameter 'initial.omega' for node 'dynamics'"):
        resolve_scenario(str(unk))
    notros = tmp_path / "notros.yaml"
    notros.write_text("dynamics:\n  seed: 1\n")
    with pytest.raises(ParameterError, match="ros__parameters"):
        resolve_scenario(str(notros))


def test_yaml_floats_without_dot_are_doubles(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("controller:\n  ros__parameters:\n    bdot:\n      gain_Am2_s_per_T: 1e8\n")
    assert resolve_scenario(str(f))["controller"]["bdot.gain_Am2_s_per_T"] == 1e8


@pytest.mark.parametrize("args,needle", [
    (["--set", "time.integration_step_s=0"], "time.integration_step_s"),
    (["--scenario", "nope"], "unknown scenario 'nope'"),
    (["--set", "bogus=1"], "unknown parameter 'bogus'"),
    (["--orbits", "-1"], "--orbits"),
])
def test_run_sim_rejects_bad_input_with_one_line(args, needle, tmp_path):
    out = subprocess.run([os.path.join(ROOT, "scripts", "run_sim.sh"), "--out", str(tmp_path)] + args,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    err = [ln for ln in out.stderr.splitlines() if ln.strip() and not ln.startswith("satsim: ")]
    assert len(err) == 1 and err[0].startswith("run_sim: error:") and needle in err[0]
    assert "Traceback" not in out.stderr
    assert not any(tmp_path.iterdir())          # nothing started, nothing written
