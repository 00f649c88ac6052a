#!/usr/bin/env bash
# Run a satsim scenario end to end over DDS (every node its own process), record it to a rosbag2
# MCAP bag and print a summary. Creates the Python 3.12 environment on first use.
#   ./scripts/run_sim.sh [--scenario NAME] [--orbits N] [--seed N] [--out DIR] [--set name=value ...]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh"
satsim_ensure_env
exec "$SATSIM_PY" -m sat_sim.launcher --scenario-dir "$SATSIM_ROOT/ros_ws/scenarios" "$@"
