"""The scripts' environment: what scripts/_env.sh sets up for every user-facing command."""
import glob
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

PLOT = (
    "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot as plt;"
    "f, a = plt.subplots(); a.set_title(r'$\\sigma_x$ [deg]'); f.savefig('out.png')"
)


def _stale_cache(tmp_path):
    """A shared matplotlib font cache written by another installation, one without the STIX fonts.

    This is what the machine's ``~/.cache/matplotlib`` held when a CI run's one-line-error test
    failed: every mathtext label then warned "findfont: Font family 'STIXGeneral' not found".
    """
    stale = tmp_path / "home" / ".cache" / "matplotlib"
    stale.mkdir(parents=True)
    env = dict(os.environ, MPLCONFIGDIR=str(stale))
    subprocess.run([sys.executable, "-c", PLOT], cwd=tmp_path, env=env, check=True,
                   capture_output=True)
    (cache,) = glob.glob(str(stale / "fontlist-*.json"))
    with open(cache) as f:
        fonts = json.load(f)
    fonts["ttflist"] = [e for e in fonts["ttflist"] if not e["name"].startswith("STIX")]
    with open(cache, "w") as f:
        json.dump(fonts, f)
    return stale


def _env_without_mpl(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("MPLCONFIGDIR", "XDG_CACHE_HOME")}
    env["HOME"] = str(tmp_path / "home")
    return env


def test_a_stale_shared_font_cache_does_not_reach_the_scripts_stderr(tmp_path):
    stale = _stale_cache(tmp_path)
    env = _env_without_mpl(tmp_path)
    # control: matplotlib reading the stale cache does warn (so the check below can fail)
    control = subprocess.run([sys.executable, "-c", PLOT], cwd=tmp_path, capture_output=True,
                             text=True, env=dict(env, MPLCONFIGDIR=str(stale)))
    assert "findfont" in control.stderr
    # through scripts/_env.sh, as every user-facing script runs
    cmd = 'source "$0" && satsim_ensure_env && echo "$MPLCONFIGDIR" && "$SATSIM_PY" -c "$1"'
    run = subprocess.run(["bash", "-c", cmd, os.path.join(ROOT, "scripts", "_env.sh"), PLOT],
                         cwd=tmp_path, capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert "findfont" not in run.stderr
    mpl_dir = run.stdout.strip().splitlines()[-1]
    venv = os.environ.get("SATSIM_VENV", os.path.join(ROOT, ".venv"))
    assert os.path.realpath(mpl_dir) == os.path.realpath(os.path.join(venv, ".cache", "matplotlib"))


def test_a_users_own_matplotlib_directory_is_kept(tmp_path):
    env = dict(_env_without_mpl(tmp_path), MPLCONFIGDIR=str(tmp_path / "mine"))
    cmd = 'source "$0" && satsim_ensure_env && echo "$MPLCONFIGDIR"'
    run = subprocess.run(["bash", "-c", cmd, os.path.join(ROOT, "scripts", "_env.sh")],
                         capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip().splitlines()[-1] == str(tmp_path / "mine")


def _waiting_flock_children(pid):
    """Pids of `flock` processes whose parent is `pid` (the installer waiting for the lock)."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{d}/cmdline", "rb") as f:
                cmd = f.read().split(b"\0")
        except OSError:
            continue
        if int(fields[1]) == pid and os.path.basename(cmd[0].decode()) == "flock":
            out.append(int(d))
    return out


def test_a_second_installer_waits_for_the_venv_lock(tmp_path):
    """Two commands started together in one checkout must not pip-install into the venv at once:
    while one holds $SATSIM_VENV.lock the other waits on it, then runs its (quick) check."""
    import fcntl
    import time
    venv = os.environ.get("SATSIM_VENV", os.path.join(ROOT, ".venv"))
    with open(venv.rstrip("/") + ".lock", "a") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        cmd = 'source "$0" && satsim_ensure_env && echo ready'
        proc = subprocess.Popen(["bash", "-c", cmd, os.path.join(ROOT, "scripts", "_env.sh")],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=dict(os.environ, SATSIM_VENV=venv))
        deadline = time.monotonic() + 60
        while not _waiting_flock_children(proc.pid):       # the condition: it waits on the lock
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the installer never reached the lock"
            time.sleep(0.05)
        assert proc.poll() is None                          # still waiting while we hold it
        fcntl.flock(held, fcntl.LOCK_UN)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert out.strip().splitlines()[-1] == "ready"
