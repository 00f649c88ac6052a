"""Issue 12 defects 6 and 11: a node that fails at start-up is reported as one line naming the
node and its log (the traceback stays in the log), the run exits non-zero; a third-party
controller started with `python3` (the README's example) runs with the project's interpreter
even where the system's python3 has no rclpy, `{python}` names that interpreter, and
`--controller-cmd` is split with shell quoting, so a path with a space works."""
import os
import shutil

import numpy as np
import pytest

from satsim_testing import ROOT
from integration.conftest import finish, own_domain_env, run_folder, start_run_sim
from sat_sim import bag as B

EXAMPLE = os.path.join(ROOT, "examples", "third_party_controller", "rate_damping_controller.py")
SHORT = ["--set", "run.duration_s=30"]


def one_error_line(stderr):
    lines = [ln for ln in stderr.splitlines() if ln.strip() and not ln.startswith("satsim: ")]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


def system_path_env():
    """The environment of a user whose `python3` is the system's (no rclpy, no project)."""
    env = own_domain_env()
    env["PATH"] = "/usr/bin:/bin"
    return env


def test_bad_epoch_is_one_line_before_any_node_starts(tmp_path):
    """`--set epoch_utc=garbage` once reached the environment node and ended in "no /truth/odom";
    the launcher now validates the epoch itself (exit 2, one line, no node started)."""
    proc = start_run_sim(tmp_path, SHORT + ["--set", "epoch_utc=garbage"])
    stdout, stderr = finish(proc)
    assert proc.returncode == 2
    line = one_error_line(stderr)
    assert line.startswith("run_sim: error: ") and "epoch_utc" in line, line
    assert "Traceback" not in stderr


def test_a_model_preview_option_without_the_model_preview_is_one_line_before_any_node_starts(tmp_path):
    """hold.model_preview_torques: facets was silently ignored unless hold.feed_forward is
    model_preview; it is refused at the launcher (exit 2, one line)."""
    proc = start_run_sim(tmp_path, SHORT + ["--set", "controller:hold.model_preview_torques=facets",
                                            "--set", "controller:hold.feed_forward=instantaneous"])
    stdout, stderr = finish(proc)
    assert proc.returncode == 2
    line = one_error_line(stderr)
    assert "hold.model_preview_torques" in line and "model_preview" in line, line


# A failure only the environment node meets (the launcher validates the epoch since issue 14,
# so an unparsable epoch no longer reaches a node): a circular orbit inside the Earth passes the
# schemas, the dynamics builds its tables, and the environment's conical-shadow provider refuses it.
INSIDE_EARTH = ["--set", "trajectory.mode=table", "--set", "sun.model=erfa", "--set",
                "eclipse.model=conical", "--set", "orbit.mean_motion_deg_s=0.5"]


def test_node_startup_error_is_one_line_naming_node_and_log(tmp_path):
    proc = start_run_sim(tmp_path, SHORT + INSIDE_EARTH)
    stdout, stderr = finish(proc)
    assert proc.returncode == 1
    line = one_error_line(stderr)
    log = os.path.join(run_folder(tmp_path), "logs", "environment.log")
    assert line == ("run_sim: error: node environment failed at start-up: ValueError: a satellite "
                    f"position is inside the Earth (|r| <= earth_radius_m) (log: {log})")
    assert "Traceback" in open(log, encoding="utf-8").read()     # the details stay in the log


@pytest.mark.parametrize("interpreter", ["python3", "{python}"])
def test_third_party_controller_with_quoted_path_runs_with_the_project_interpreter(tmp_path, interpreter):
    assert shutil.which("python3", path="/usr/bin:/bin"), "no system python3 to shadow"
    folder = tmp_path / "my controllers"
    folder.mkdir()
    script = shutil.copy(EXAMPLE, folder / "rate damping.py")
    proc = start_run_sim(tmp_path / "runs", SHORT + [
        "--scenario", "reference_bdot", "--controller-inputs", "/sensors/magnetometer",
        "--controller-cmd", f"{interpreter} '{script}' --law bdot"], env=system_path_env())
    stdout, stderr = finish(proc)
    assert proc.returncode == 0, stderr
    run_dir = run_folder(tmp_path / "runs")
    cmds = B.read_messages(os.path.join(run_dir, "bag"), ["/actuators/dipole_cmd"])["/actuators/dipole_cmd"]
    stamps = np.array([m.header.stamp.sec for _, m in cmds])
    log = open(os.path.join(run_dir, "logs", "controller.log"), encoding="utf-8").read()
    # the controller answered every tick (on failure: what the launcher and the controller said)
    assert np.array_equal(stamps, np.arange(31)), (stamps, stderr[-3000:], log[-3000:])
    assert "law bdot" in log                              # its rclpy log output is in its log


@pytest.mark.parametrize("cmd,reason", [
    ("{python} -c 'import no_such_module_xyz'", "ModuleNotFoundError: No module named 'no_such_module_xyz'"),
    ("no-such-controller-xyz --law bdot", "cannot start 'no-such-controller-xyz': No such file or directory"),
])
def test_controller_that_cannot_start_is_one_line(tmp_path, cmd, reason):
    proc = start_run_sim(tmp_path, SHORT + ["--controller-cmd", cmd])
    stdout, stderr = finish(proc)
    assert proc.returncode == 1
    log = os.path.join(run_folder(tmp_path), "logs", "controller.log")
    assert one_error_line(stderr) == f"run_sim: error: node controller failed at start-up: {reason} (log: {log})"


def test_unbalanced_quote_in_controller_cmd_is_bad_input(tmp_path):
    proc = start_run_sim(tmp_path, SHORT + ["--controller-cmd", "python3 'my controller.py"])
    stdout, stderr = finish(proc)
    assert proc.returncode == 2
    assert one_error_line(stderr) == "run_sim: error: --controller-cmd: No closing quotation"
    assert not any(tmp_path.iterdir())          # nothing started, nothing written
