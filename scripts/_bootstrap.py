"""Re-executes a user-facing script inside the project's Python 3.12 venv.

Imported first by every script under scripts/ (works on any Python 3): if the running interpreter
is not the project venv, it runs scripts/_env.sh to create/update the venv, then exec()s the venv
python with the same arguments. The environment is inherited unchanged (the ROS wheels' .pth hook
needs it that way).
"""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ensure_venv():
    venv = os.environ.get("SATSIM_VENV", os.path.join(ROOT, ".venv"))
    in_venv = os.path.realpath(sys.prefix) == os.path.realpath(venv)
    if in_venv and os.environ.get("SATSIM_ENV_READY") == "1":
        return
    env_sh = os.path.join(ROOT, "scripts", "_env.sh")
    rc = subprocess.call(["bash", "-c", 'source "$0" && satsim_ensure_env', env_sh])
    if rc != 0:
        sys.exit(rc)
    os.environ["SATSIM_ENV_READY"] = "1"
    os.environ["SATSIM_VENV"] = venv
    os.environ.setdefault("AMENT_PREFIX_PATH", venv)
    # the venv's own matplotlib cache (see scripts/_env.sh)
    os.environ.setdefault("MPLCONFIGDIR", os.path.join(venv, ".cache", "matplotlib"))
    py = os.path.join(venv, "bin", "python")
    os.execv(py, [py, os.path.abspath(sys.argv[0])] + sys.argv[1:])
