# shellcheck shell=bash
# Sourced by every user-facing script: finds CPython 3.12, creates/updates the project venv
# (.venv at the repository root, or $SATSIM_VENV) and installs the pinned dependencies and the
# project packages. Idempotent and quick when nothing changed (stamp files in the venv).
# After sourcing: $SATSIM_PY is the venv's python, $SATSIM_ROOT the repository root.

SATSIM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SATSIM_VENV="${SATSIM_VENV:-$SATSIM_ROOT/.venv}"
export SATSIM_ROOT SATSIM_VENV

_satsim_is_312() { [ -x "$1" ] && "$1" -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 12) else 1)' 2>/dev/null; }

satsim_find_python312() {
    local cand root
    root="${PYENV_ROOT:-$HOME/.pyenv}"
    for cand in "${PY312:-}" \
                "$(PYENV_VERSION="$(ls "$root/versions" 2>/dev/null | grep -E '^3\.12\.' | sort -V | tail -n1)" pyenv which python3.12 2>/dev/null)" \
                $(ls -d "$root"/versions/3.12.*/bin/python3.12 2>/dev/null | sort -V -r) \
                "$(command -v python3.12 2>/dev/null)" /usr/bin/python3.12 /usr/local/bin/python3.12; do
        if [ -n "$cand" ] && _satsim_is_312 "$cand"; then echo "$cand"; return 0; fi
    done
    return 1
}

satsim_ensure_env() {
    # One installer at a time per venv: two commands started together in one checkout (a second
    # user, a test run beside a run) would otherwise both pip-install into the same venv and
    # break each other's build. The lock is the file $SATSIM_VENV.lock (flock); without flock or a
    # writable lock file the check runs unlocked, as before.
    local lock_fd rc=0
    if command -v flock >/dev/null 2>&1 && { exec {lock_fd}>>"${SATSIM_VENV%/}.lock"; } 2>/dev/null; then
        flock "$lock_fd"
        _satsim_ensure_env_unlocked || rc=$?
        exec {lock_fd}>&-
        return $rc
    fi
    _satsim_ensure_env_unlocked
}

_satsim_ensure_env_unlocked() {
    local py req_hash src_hash
    if [ ! -x "$SATSIM_VENV/bin/python" ] || ! _satsim_is_312 "$SATSIM_VENV/bin/python"; then
        if ! py="$(satsim_find_python312)"; then
            echo "satsim: error: no CPython 3.12 interpreter found (ROS 2 Jazzy wheels need 3.12); set PY312=/path/to/python3.12" >&2
            return 1
        fi
        echo "satsim: creating environment $SATSIM_VENV with $py" >&2
        rm -rf "$SATSIM_VENV"
        "$py" -m venv "$SATSIM_VENV" || { echo "satsim: error: could not create venv at $SATSIM_VENV" >&2; return 1; }
    fi
    req_hash="$(cat "$SATSIM_ROOT/requirements.txt" "$SATSIM_ROOT/requirements.lock" 2>/dev/null | sha1sum | cut -c1-40)"
    if [ "$(cat "$SATSIM_VENV/.satsim_req" 2>/dev/null)" != "$req_hash" ]; then
        echo "satsim: installing pinned dependencies" >&2
        "$SATSIM_VENV/bin/python" -m pip install -q --disable-pip-version-check \
            -r "$SATSIM_ROOT/requirements.txt" -c "$SATSIM_ROOT/requirements.lock" >&2 \
            || { echo "satsim: error: dependency installation failed" >&2; return 1; }
        echo "$req_hash" > "$SATSIM_VENV/.satsim_req"
        rm -f "$SATSIM_VENV/.satsim_src"
    fi
    src_hash="$(cd "$SATSIM_ROOT" && find src -type f -not -path '*/__pycache__/*' -not -path '*.egg-info*' -not -path '*/build/*' -print0 | sort -z | xargs -0 sha1sum | sha1sum | cut -c1-40)"
    if [ "$(cat "$SATSIM_VENV/.satsim_src" 2>/dev/null)" != "$src_hash" ]; then
        echo "satsim: installing project packages" >&2
        local pkgs=()
        for p in "$SATSIM_ROOT"/src/*/; do [ -f "$p/setup.py" ] && pkgs+=("$p"); done
        (cd "$SATSIM_ROOT" && "$SATSIM_VENV/bin/python" -m pip install -q --disable-pip-version-check \
            --no-build-isolation --no-deps --force-reinstall "${pkgs[@]}" >&2) \
            || { echo "satsim: error: project package installation failed" >&2; return 1; }
        # non-editable installs leave build/ and *.egg-info in the sources: remove them
        find "$SATSIM_ROOT/src" -maxdepth 2 \( -name build -o -name '*.egg-info' \) -exec rm -rf {} + 2>/dev/null
        echo "$src_hash" > "$SATSIM_VENV/.satsim_src"
    fi
    SATSIM_PY="$SATSIM_VENV/bin/python"
    export SATSIM_PY
    # matplotlib's font cache lives with the venv: a shared ~/.cache/matplotlib can list the fonts
    # of a deleted venv (another clone's), and every plot then warns "findfont ... not found" on
    # stderr, which breaks the one-line error contract of the scripts.
    export MPLCONFIGDIR="${MPLCONFIGDIR:-$SATSIM_VENV/.cache/matplotlib}"
    export AMENT_PREFIX_PATH="$SATSIM_VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
}
