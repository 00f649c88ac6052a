#!/usr/bin/env bash
# Run the whole satsim test suite (unit + integration over real DDS processes).
# Creates/updates the Python 3.12 environment first. Extra arguments go to pytest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh"
satsim_ensure_env
cd "$SATSIM_ROOT"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$(mktemp -d)}"
exec "$SATSIM_PY" -m pytest -p no:cacheprovider "$@"
