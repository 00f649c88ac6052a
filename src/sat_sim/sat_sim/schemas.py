"""All node schemas of the standard graph, by node name (the launcher validates against these)."""
from sat_common.parameters import Param, ParameterSchema, non_negative, positive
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
    Param("compression", "none", "bag compression with zstd: none, chunk (each MCAP chunk, as "
          "rosbag2's MCAP storage compresses) or message (each message, rosbag2's "
          "compression_mode message)", choices=("none", "chunk", "message")),
    # the derived topics the recorder writes (sat_sim.viewer_stream), in sim time
    Param("viewer.tf_period_s", 1.0, "/tf every this much sim time (0: every tick)", "s", non_negative),
    Param("viewer.marker_period_s", 10.0, "/viewer/vectors (field, Sun, dipole arrows; camera ray) "
          "every this much sim time (0: every tick)", "s", non_negative),
    Param("viewer.scene_period_s", 600.0, "/viewer/scene (Earth, orbit, body) again every this much "
          "sim time, so a view that seeks finds it", "s", positive),
])

def _port(v):
    return None if 1 <= v <= 65535 else "must be in [1, 65535]"


# The live view's bridge (sat_sim.foxglove_bridge_node, `run_sim.sh --foxglove`): its own
# parameters beside the recorder's viewer.* ones, which it shares (the same derived topics).
LIVE_VIEW = ParameterSchema("foxglove_bridge", [
    Param("foxglove.port", 8765, "TCP port of the Foxglove WebSocket server (1 .. 65535)", "", _port),
    Param("foxglove.host", "127.0.0.1", "address the server listens on (0.0.0.0: every interface)"),
    Param("foxglove.camera", False, "draw the camera's boresight and ground point (a stereo run)"),
    Param("foxglove.batch_ticks", 5, "ticks of truth the derived topics are computed from at once "
          "(the recorder: 100)", "", positive),
])

NODE_SCHEMAS = {
    "dynamics": SHARED.merged(DYNAMICS),
    "environment": SHARED.merged(ENVIRONMENT),
    "sensors": SHARED.merged(SENSORS),
    "controller": SHARED.merged(CONTROLLER),
    "recorder": SHARED.merged(RECORDER),
}

# not a node of NODE_SCHEMAS (a scenario does not configure it): its section is the recorder's
# resolved one plus the foxglove.* values of the launcher's --foxglove option
BRIDGE = SHARED.merged(RECORDER, LIVE_VIEW)

ALL = SHARED.merged(DYNAMICS, ENVIRONMENT, SENSORS, CONTROLLER)

__all__ = ["NODE_SCHEMAS", "ALL", "SHARED", "cross_check", "RECORDER", "LIVE_VIEW", "BRIDGE"]
