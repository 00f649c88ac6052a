"""All node schemas of the standard graph, by node name (the launcher validates against these)."""
from sat_common.parameters import Param, ParameterSchema, positive
from sat_common.shared_parameters import SHARED
from sat_controller.parameters import CONTROLLER
from sat_dynamics.parameters import DYNAMICS, ENVIRONMENT, cross_check
from sat_sensors.parameters import SENSORS

RECORDER = ParameterSchema("recorder", [
    Param("output_dir", "", "bag folder to create (must not exist)"),
    Param("provenance_file", "", "JSON file with the run's provenance, recorded in the bag"),
    Param("topics", [""], "topics to record (empty entry = the standard set)"),
    Param("expect_stats_from", [""], "nodes whose exit stats close the recording"),
    Param("close_timeout_s", 20.0, "wall time to wait for stragglers after the last stats", "s",
          positive),
    Param("chunk_kib", 32.0, "MCAP chunk size: closed and flushed to the OS when reached, so a "
          "SIGKILL loses at most one chunk (recover with scripts/recover_bag.py); 1 .. 1048576 "
          "(1 GiB)", "KiB", lambda v: None if 1.0 <= v <= 1048576.0 else "must be in [1, 1048576]"),
])

NODE_SCHEMAS = {
    "dynamics": SHARED.merged(DYNAMICS),
    "environment": SHARED.merged(ENVIRONMENT),
    "sensors": SHARED.merged(SENSORS),
    "controller": SHARED.merged(CONTROLLER),
    "recorder": SHARED.merged(RECORDER),
}

ALL = SHARED.merged(DYNAMICS, ENVIRONMENT, SENSORS, CONTROLLER)

__all__ = ["NODE_SCHEMAS", "ALL", "SHARED", "cross_check", "RECORDER"]
