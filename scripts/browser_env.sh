#!/usr/bin/env bash
# Installs what the browser tests need, idempotent and cached (issue 15, items 3 and 5):
#   - Debian's chromium (apt-get, needs root) unless a chromium binary is already on PATH;
#   - the open-source Foxglove core and the React it needs, pinned npm tarballs unpacked into
#     $SATSIM_BROWSER_CACHE (default ~/.cache/satsim/browser):
#       @foxglove/studio-base 1.48.0 (its prebuilt web bundle under assets/), react 17.0.2,
#       react-dom 17.0.2.
# Playwright for Python comes with the project venv (requirements.txt); its own browser download
# is not used. Prints, on its last line, KEY=VALUE pairs the test fixture reads:
#   CHROMIUM=<binary> FOXGLOVE=<dir with the bundle's index.js> REACT=<dir> REACT_DOM=<dir>
# Exit 1 with a one-line reason on stderr if something cannot be installed.
set -euo pipefail

STUDIO_BASE_VERSION=1.48.0
REACT_VERSION=17.0.2
CACHE="${SATSIM_BROWSER_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/satsim/browser}"

die() { echo "browser_env: error: $*" >&2; exit 1; }

# One setup at a time (two test suites on one machine): the unpack replaces folders and apt-get
# refuses a second instance.
mkdir -p "$CACHE" || die "cannot create the cache folder $CACHE"
exec 9>"$CACHE/.lock"
command -v flock >/dev/null && { flock -w 900 9 || die "another browser setup holds $CACHE/.lock for 900 s"; }

find_chromium() {
    local c
    for c in "${SATSIM_CHROMIUM:-}" "$(command -v chromium 2>/dev/null || true)" /usr/bin/chromium; do
        if [ -n "$c" ] && [ -x "$c" ]; then echo "$c"; return 0; fi
    done
    return 1
}

if ! chromium_bin="$(find_chromium)"; then
    [ "$(id -u)" = 0 ] || die "chromium is not installed and this is not root: run 'apt-get install -y chromium' (or set SATSIM_CHROMIUM)"
    command -v apt-get >/dev/null || die "chromium is not installed and there is no apt-get (set SATSIM_CHROMIUM to a chromium binary)"
    echo "browser_env: installing chromium (apt-get)" >&2
    export DEBIAN_FRONTEND=noninteractive
    { apt-get update -qq && apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core; } >&2 \
        || die "apt-get install chromium failed"
    chromium_bin="$(find_chromium)" || die "apt-get installed chromium but no chromium binary is on PATH"
fi

# One npm package: its registry tarball (npm pack checks the registry's integrity hash),
# unpacked to $CACHE/<name>-<version>/package; a stamp file marks a complete unpack.
npm_package() {
    local spec="$1" dir="$2" tmp tgz
    if [ -f "$dir/.satsim_complete" ]; then return 0; fi
    command -v npm >/dev/null || die "npm is not installed (apt-get install -y npm)"
    echo "browser_env: fetching $spec (npm)" >&2
    tmp="$(mktemp -d "$CACHE/.tmp.XXXXXX")"
    if ! tgz="$(cd "$tmp" && npm pack --silent --cache "$CACHE/.npm" "$spec" 2>"$tmp/npm.err" | tail -n1)" \
            || [ ! -f "$tmp/$tgz" ]; then
        local reason; reason="$(grep -m1 -i 'err' "$tmp/npm.err" || true)"
        rm -rf "$tmp"; die "npm pack $spec failed${reason:+: $reason}"
    fi
    tar -xzf "$tmp/$tgz" -C "$tmp" || { rm -rf "$tmp"; die "could not unpack $tgz"; }
    rm -rf "$dir"; mkdir -p "$(dirname "$dir")"
    mv "$tmp/package" "$dir"; rm -rf "$tmp"
    touch "$dir/.satsim_complete"
}

npm_package "@foxglove/studio-base@$STUDIO_BASE_VERSION" "$CACHE/studio-base-$STUDIO_BASE_VERSION"
npm_package "react@$REACT_VERSION" "$CACHE/react-$REACT_VERSION"
npm_package "react-dom@$REACT_VERSION" "$CACHE/react-dom-$REACT_VERSION"
# the npm download cache is not needed once unpacked
rm -rf "$CACHE/.npm"

foxglove="$CACHE/studio-base-$STUDIO_BASE_VERSION/assets"
[ -f "$foxglove/index.js" ] || die "the studio-base package has no assets/index.js ($foxglove)"
echo "CHROMIUM=$chromium_bin FOXGLOVE=$foxglove REACT=$CACHE/react-$REACT_VERSION REACT_DOM=$CACHE/react-dom-$REACT_VERSION"
