"""Dynamics node: owns sim time, integrates the rigid body, publishes /clock and /truth/odom.

Thin: parameters and messages only; the physics is sat_dynamics.rigid_body / plant / wheels
(shared with the in-process driver). Lockstep: after publishing tick k it integrates past t_k
only once it holds, for tick k, a message on every topic of `lockstep.input_topics` (dipole
command, held environment torque) and, when wheels exist, on /actuators/wheel_torque_cmd
(sensor_msgs/JointState, effort per wheel); it then publishes /truth/wheels every tick. A wall-clock timeout (counted, reported on /diagnostics) holds the last
valid input instead, so the run never deadlocks. Free-running mode paces ticks at a real-time
factor and holds the last valid command.

The plant owns the actuator limits and the step: sat_dynamics.plant.Plant.step, the same step
as the in-process driver's, clips each commanded dipole axis to
`plant.magnetorquer_max_dipole_Am2` (counted per axis in the exit stats and reported on
/diagnostics), limits the wheel torques and integrates the tick. If the state ever becomes non-finite (an integration that diverged) the node logs
one line, publishes nothing more and exits with EXIT_NONFINITE_STATE, so the bag closes.
The tick chain's messages are read and written as CDR bytes (sat_common.cdr: no Python message
objects per tick); an input it cannot read is counted as rejected_malformed.
"""
import json
import math
import os
import sys
import time

import numpy as np
from rclpy.task import Future

from sat_common import cdr
from sat_common.codecs import truth_odometry_cdr
from sat_common.interface import NODE_EXIT_NONFINITE_STATE
from sat_common.node_support import (STOP_DEFERRED, SimNode, StopRequested, finite, msg_class, run_node,
                                     set_stamp, stop_requested)
from sat_common.records import Command
from sat_common.shared_parameters import SHARED
from sat_common.simtime import tick_of_ns

from .environment import orbit_state
from .parameters import DYNAMICS, cross_check
from .plant import build_plant, initial_state, n_ticks, odometry_fields

DiagnosticArray = msg_class("diagnostic_msgs/msg/DiagnosticArray")
DiagnosticStatus = msg_class("diagnostic_msgs/msg/DiagnosticStatus")
KeyValue = msg_class("diagnostic_msgs/msg/KeyValue")

WHEEL_CMD = "/actuators/wheel_torque_cmd"
INPUT_KIND = {"/actuators/dipole_cmd": "vector", "/environment/torque/held": "wrench",
              WHEEL_CMD: "joint"}
INPUT_TYPE = {"vector": "geometry_msgs/msg/Vector3Stamped", "wrench": "geometry_msgs/msg/WrenchStamped",
              "joint": "sensor_msgs/msg/JointState"}
COMMANDS = ("/actuators/dipole_cmd", WHEEL_CMD)   # 'zero' timeout policy applies to these
EXIT_NONFINITE_STATE = NODE_EXIT_NONFINITE_STATE   # the state became non-finite, the run was stopped


class DynamicsNode(SimNode):
    """ROS 2 node ``dynamics`` (see the module docstring): owns sim time, publishes /clock,
    /truth/odom (and /truth/wheels) at every tick and integrates the tick with
    sat_dynamics.plant.Plant.step once it holds the tick's inputs (lockstep) or at a real-time
    factor (free-running).

    Parameters
    ----------
    **node_kwargs
        Keyword arguments of rclpy.node.Node (parameter_overrides, ...).
    """
    def __init__(self, **node_kwargs):
        super().__init__("dynamics", SHARED.merged(DYNAMICS), cross_check, **node_kwargs)
        p = self.params
        self.plant = build_plant(p, [p["seed"]], gravity_gradient=p["gravity_gradient"])
        self.q, self.w = initial_state(p, self.plant)
        self.n_ticks = n_ticks(p, self.plant)
        self.k = 0
        self.wheels = self.plant.wheels
        self.h_wheels = self.wheels.initial_state(1)          # (1, n_w) N m s
        self.wheel_torque = np.zeros_like(self.h_wheels)      # applied over the last tick
        self.inputs = list(p["lockstep.input_topics"])
        if self.wheels.n and WHEEL_CMD not in self.inputs:
            self.inputs.append(WHEEL_CMD)
        if not self.wheels.n and WHEEL_CMD in self.inputs:
            self.inputs.remove(WHEEL_CMD)
        self.pending = {t: {} for t in self.inputs}      # topic -> {tick: array or None}
        self._input_subs = {}
        self.last_valid = {t: np.zeros(self.wheels.n if t == WHEEL_CMD else 3) for t in self.inputs}
        self.recorder_tick = -1
        self.recorder_matched = {}    # {topic: publishers the recorder has matched}, before tick 0
        self.timeouts = 0
        self.dipole_saturations = np.zeros(3, dtype=int)   # ticks each axis was clipped
        self.make_publisher("/clock")
        self.make_publisher("/truth/odom")
        self.make_publisher("/diagnostics")
        if self.wheels.n:
            self.make_publisher("/truth/wheels")
        for topic in self.inputs:
            kind = INPUT_KIND.get(topic, "vector")
            type_name = INPUT_TYPE[kind]
            self._input_subs[topic] = self.make_subscription(topic, self._input_cb(topic, kind),
                                                             type_name=type_name, raw=True)
        self.progress_sub = None
        if p["lockstep.recorder_max_lag_ticks"] > 0 and p["lockstep.enabled"]:
            self.progress_sub = self.make_subscription("/satsim/recorder_progress", self._on_progress)
        self.degraded = {}        # topic -> tick at which it was declared lost
        self.backpressure_resume = 0   # back-pressure suspended until this tick
        self.gaps = []            # {topic, from_tick, to_tick}
        self._wake = None
        self.last_published = -1  # the last tick whose /clock and truth went out
        self.started = False
        self.stopped = False      # the state became non-finite: the run ends early
        self.t_start = None
        self._progress_fd = None
        if p["progress_file"]:
            self._progress_fd = os.open(p["progress_file"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self.exit_code = 0

    # --- inputs -------------------------------------------------------------------------------
    def _input_cb(self, topic, kind):
        if kind == "joint":
            return self._joint_cb(topic)

        if kind == "wrench":
            def decode(data):
                t_ns, frame, _force, torque = cdr.decode_wrench_stamped(data)
                return t_ns, frame, torque
        else:
            decode = cdr.decode_vector3_stamped

        def cb(data):
            try:
                t_ns, frame, v = decode(data)
            except cdr.CdrError:
                self.reject(f"{topic}:rejected_malformed", f"{topic}: rejected a message that is not "
                            "little-endian CDR of its type")
                return
            tick = tick_of_ns(t_ns, self.plant.tick_ns)
            if frame != "body":
                self.reject(f"{topic}:rejected_frame", f"{topic}: rejected message in frame '{frame}'")
                return
            if tick is None or tick < self.k:
                self.reject(f"{topic}:rejected_stale", f"{topic}: rejected stale or off-tick stamp")
                return
            if not finite(*v):
                self.reject(f"{topic}:rejected_nonfinite", f"{topic}: rejected non-finite value for tick {tick}; holding last valid")
                self.pending[topic][tick] = None   # answered, but invalid: hold the last valid
                self._poke()
                return
            self.pending[topic][tick] = np.array(v)
            self._poke()
        return cb

    def _joint_cb(self, topic):
        """Wheel torque command: JointState, effort[i] for wheel_i [N m]."""
        def cb(data):
            try:
                t_ns, _, _, _, _, effort = cdr.decode_joint_state(data)
            except cdr.CdrError:
                self.reject(f"{topic}:rejected_malformed", f"{topic}: rejected a message that is not "
                            "little-endian CDR of its type")
                return
            tick = tick_of_ns(t_ns, self.plant.tick_ns)
            if len(effort) != self.wheels.n:
                self.reject(f"{topic}:rejected_size", f"{topic}: rejected command with {len(effort)} efforts for {self.wheels.n} wheels")
                return
            if tick is None or tick < self.k:
                self.reject(f"{topic}:rejected_stale", f"{topic}: rejected stale or off-tick stamp")
                return
            if not finite(*effort):
                self.reject(f"{topic}:rejected_nonfinite", f"{topic}: rejected non-finite value for tick {tick}; holding last valid")
                self.pending[topic][tick] = None
                self._poke()
                return
            self.pending[topic][tick] = np.array(effort, dtype=float)
            self._poke()
        return cb

    def _poke(self):
        """End the lockstep wait's spin once every input of tick k is held (the wait checks again)."""
        w = self._wake
        if w is not None and not w.done() and all(self.k in self.pending[t] for t in self.inputs):
            w.set_result(None)

    def _on_progress(self, msg):
        if self._wake is not None and not self._wake.done():
            self._wake.set_result(None)     # the back-pressure may have ended
        try:
            report = json.loads(msg.data)
            self.recorder_tick = int(report["tick"])
            if "matched" in report:
                self.recorder_matched = {str(t): int(n) for t, n in report["matched"].items()}
        except (ValueError, KeyError, TypeError, AttributeError):
            self.count_fault("recorder_progress:malformed")

    def reject(self, key, text):
        """Count a rejected input and report it on /diagnostics at its 1st, 10th, 100th ...
        occurrence: every rejection is counted (node_stats), but a stream of them (e.g. stale
        commands in free-running mode) does not flood the latched diagnostics history.

        Parameters
        ----------
        key : str
            Fault kind ("topic:reason").
        text : str
            One-line description for /diagnostics and the log.
        """
        self.count_fault(key)
        n = self.faults[key]
        if n == 10 ** int(round(math.log10(n))):
            self.diagnose(text if n == 1 else f"{text} ({n} so far)")

    def diagnose(self, text, level=1):
        """Publish a DiagnosticStatus on /diagnostics (with every fault count) and log it.

        Parameters
        ----------
        text : str
            The message.
        level : int, optional
            1 WARN (logged as a warning), 2 ERROR (logged as an error).
        """
        arr = DiagnosticArray()
        set_stamp(arr.header, self.k * self.plant.tick_ns, "")
        st = DiagnosticStatus(level=bytes([level]), name="dynamics: lockstep", message=text,
                              hardware_id="satsim")
        st.values = [KeyValue(key=k, value=str(v)) for k, v in sorted(self.faults.items())]
        arr.status = [st]
        self.publish("/diagnostics", arr)
        (self.get_logger().error if level >= 2 else self.get_logger().warning)(text)

    # --- ticking ------------------------------------------------------------------------------
    def wait_for_graph(self, executor):
        """Before tick 0: wait until the lockstep.wait_topics endpoints and a matched publisher of
        every input exist, and the recorder reports the publishers of lockstep.recorder_matched
        matched (RuntimeError after lockstep.startup_timeout_s).

        Parameters
        ----------
        executor : rclpy.executors.Executor
            The node's executor (spun while waiting).
        """
        spec = self.params["lockstep.wait_topics"]
        needs = json.loads(spec) if spec else {}
        spec = self.params["lockstep.recorder_matched"]
        # (the recorder's report comes on /satsim/recorder_progress: without back-pressure the
        # dynamics does not subscribe to it, and does not wait for it)
        recorder_needs = json.loads(spec) if spec and self.progress_sub is not None else {}
        deadline = time.monotonic() + self.params["lockstep.startup_timeout_s"]
        while True:
            # (composed, the process's own subscribers of a chain topic have no DDS reader)
            missing = [t for t, (npub, nsub) in needs.items() if self.count_publishers(t) < npub
                       or self.count_subscribers(t) + self.local_subscribers(t) < nsub]
            missing += [t for t, sub in self._input_subs.items() if sub.get_publisher_count() < 1]
            missing += [f"{t} (recorder: {self.recorder_matched.get(t, 0)} of {n} publishers matched)"
                        for t, n in recorder_needs.items() if self.recorder_matched.get(t, 0) < n]
            if not missing:
                break
            if time.monotonic() > deadline:
                raise RuntimeError(f"graph not connected after {self.params['lockstep.startup_timeout_s']} s: "
                                   f"waiting for {', '.join(missing)}")
            executor.spin_once(timeout_sec=0.05)
        # No settling sleep after discovery: each node's first message on a topic waits until
        # the graph's subscriptions of it are matched at the DDS level (SimNode.publish,
        # startup.expected_subscribers), the inputs checked above are matched readers, and the
        # recorder has said that its readers matched every publisher of the chain (a
        # replacement controller's among them, whose own writer the graph cannot ask).

    def publish_tick(self):
        """Publish tick k's /clock, /truth/odom and (with wheels) /truth/wheels; tick k counts as
        published (`last_published`, the tick file's end line, the exit stats' ticks) once they
        are out. A stop signal neither reports a tick the bag cannot hold nor leaves out one it
        holds: the publishes and the count are one block for it (STOP_DEFERRED; the stop takes
        effect right after); the first messages' waits for their subscriptions to match (tick 0)
        all come before it, and a stop ends them before anything of the tick is out."""
        t_ns = self.k * self.plant.tick_ns
        t_s = t_ns / 1e9
        r, v = orbit_state(self.plant, t_s)
        r, q, w, vb = odometry_fields(self.q, self.w, r, v)
        topics = ("/clock", "/truth/odom") + (("/truth/wheels",) if self.wheels.n else ())
        self.wait_matched(topics)        # (tick 0: every first-message wait before any goes out)
        with STOP_DEFERRED:
            self.publish("/clock", cdr.clock(t_ns))
            self.publish("/truth/odom", truth_odometry_cdr(t_ns, r[0], q[0], w[0], vb[0]))
            if self.wheels.n:
                self.publish("/truth/wheels", cdr.joint_state(
                    t_ns, "body", self.wheels.names, position=np.zeros(self.wheels.n),
                    velocity=self.wheels.speed(self.h_wheels, self.w)[0], effort=self.wheel_torque[0]))
            self.last_published = self.k
        if stop_requested():
            raise StopRequested()

    def recorder_blocks(self):
        """Back-pressure: the recorder is alive and too far behind.

        Returns
        -------
        bool
            True while the recorder lags more than lockstep.recorder_max_lag_ticks ticks
            (and back-pressure is not suspended).
        """
        max_lag = self.params["lockstep.recorder_max_lag_ticks"]
        return (self.progress_sub is not None and max_lag > 0 and self.k >= self.backpressure_resume
                and self.k - self.recorder_tick > max_lag and self.progress_sub.get_publisher_count() > 0)

    def wait_lockstep(self, executor):
        """Wait for tick k's inputs: up to lockstep.timeout_s for a healthy input (then it is
        declared lost: counted, diagnosed, the policy applies), only degraded_wait_s for a lost
        one (so a dead controller does not stall the run, and a restarted one rejoins).

        Parameters
        ----------
        executor : rclpy.executors.Executor
            The node's executor (spun while waiting).
        """
        p = self.params
        t0 = time.monotonic()
        while True:
            missing = [t for t in self.inputs if self.k not in self.pending[t]]
            blocked = self.recorder_blocks()
            if not missing and not blocked:
                return
            healthy = [t for t in missing if t not in self.degraded]
            # the first tick also waits for the rest of the graph's DDS matching to settle
            timeout = p["lockstep.timeout_s"] if self.k > 0 else max(p["lockstep.timeout_s"],
                                                                     p["lockstep.startup_timeout_s"])
            limit = timeout if (healthy or blocked) else p["lockstep.degraded_wait_s"]
            left = limit - (time.monotonic() - t0)
            if left <= 0:
                if healthy:
                    self.timeouts += 1
                    self.count_fault("lockstep_timeout")
                    for t in healthy:
                        self.degraded[t] = self.k
                    self.diagnose(f"lockstep timeout at tick {self.k}: missing {', '.join(healthy)}; "
                                  f"input lost, applying policy '{p['lockstep.timeout_policy']}' "
                                  "until it answers again", 2)
                if blocked:
                    # The recorder is alive but did not advance: a stalled or dead recorder must
                    # not stall the run. Suspend back-pressure for one lag window (the inputs
                    # are unaffected, so the physics is too), count it, say so.
                    self.count_fault("recorder_lag_timeout")
                    self.backpressure_resume = self.k + p["lockstep.recorder_max_lag_ticks"]
                    self.diagnose(f"recorder {self.k - self.recorder_tick} ticks behind at tick {self.k}; "
                                  f"back-pressure suspended until tick {self.backpressure_resume}", 1)
                if healthy or not blocked:
                    return
                t0 = time.monotonic()   # only the recorder blocked: the inputs' wait goes on
                continue
            # one spin until the tick is complete (`_poke`) or the wait's slice ends: the executor
            # dispatches the tick's messages without a return to Python between them (4-7 % of
            # the composed chain's CPU against a spin_once per message, side by side)
            self._wake = Future()
            executor.spin_until_future_complete(self._wake, timeout_sec=min(left, 0.1))
            self._wake = None

    def take_inputs(self):
        """Tick k's inputs: each topic's message of tick k, else its last valid value (zero for a
        command under lockstep.timeout_policy zero); records when a lost input answers again.

        Returns
        -------
        dict
            {topic: ndarray} for every input topic.
        """
        vals = {}
        for t in self.inputs:
            answered = self.k in self.pending[t]
            v = self.pending[t].pop(self.k, None)
            if v is not None:
                self.last_valid[t] = v
            if answered and t in self.degraded:
                start = self.degraded.pop(t)
                self.gaps.append({"topic": t, "from_tick": start, "to_tick": self.k})
                self.diagnose(f"{t}: answered again at tick {self.k} after a gap from tick {start}; lockstep resumed")
            if (not answered and t in COMMANDS
                    and self.params["lockstep.timeout_policy"] == "zero"):
                vals[t] = np.zeros_like(self.last_valid[t])
                continue
            vals[t] = self.last_valid[t]
            for old in [kk for kk in self.pending[t] if kk < self.k]:
                del self.pending[t][old]
        return vals

    def step(self, executor):
        """One tick: publish tick k, wait for its inputs (lockstep) or pace (free-running), integrate
        [t_k, t_k+1) with Plant.step; a non-finite state stops the run (EXIT_NONFINITE_STATE).

        Parameters
        ----------
        executor : rclpy.executors.Executor
            The node's executor (spun while waiting).
        """
        p = self.params
        if not self.started:
            try:
                self.wait_for_graph(executor)
            except RuntimeError as e:
                self.get_logger().error(str(e))
                print(f"dynamics_node: error: {e}", flush=True)
                self.exit_code = 3
                self.k = self.n_ticks + 1
                return
            self.started = True
            self.t_start = time.monotonic()
        self.publish_tick()
        if self.k >= self.n_ticks:
            self.k += 1
            return
        if p["lockstep.enabled"]:
            self.wait_lockstep(executor)
        else:
            rtf = p["free_run.real_time_factor"]
            if rtf > 0:
                target = self.t_start + self.k * self.plant.tick_ns / 1e9 / rtf
                while time.monotonic() < target:
                    executor.spin_once(timeout_sec=max(0.0, min(target - time.monotonic(), 0.05)))
            executor.spin_once(timeout_sec=0.0)
        vals = self.take_inputs()
        cmd = Command(dipole=vals.get("/actuators/dipole_cmd", np.zeros(3)).reshape(1, 3),
                      wheel_torque=(vals.get(WHEEL_CMD, np.zeros(self.wheels.n)).reshape(1, -1)
                                    if self.wheels.n else None))
        held = vals.get("/environment/torque/held", np.zeros(3)).reshape(1, 3)
        step = self.plant.step(self.k, self.q, self.w, self.h_wheels, cmd, held)
        saturated = step.actuation.dipole_saturated
        if saturated.any():
            self.dipole_saturations += saturated[0]
            self.reject("/actuators/dipole_cmd:saturated", f"/actuators/dipole_cmd: command beyond "
                        f"the magnetorquer limit at tick {self.k}; clipped per axis to "
                        f"{self.plant.max_dipole_Am2.tolist()} A m^2")
        self.wheel_torque = step.actuation.wheel_torque
        if step.nonfinite.size:
            t_s = (self.k + 1) * self.plant.tick_ns / 1e9
            text = (f"state non-finite at t = {t_s:g} s (tick {self.k + 1}): the integration "
                    "diverged (step too long for the rates?); run stopped, nothing after tick "
                    f"{self.k} published")
            self.get_logger().error(text)
            print(f"dynamics_node: error: {text}", file=sys.stderr, flush=True)
            self.diagnose(text, 2)
            self.exit_code = EXIT_NONFINITE_STATE
            self.stopped = True       # ticks 0 .. k were published: stats report k + 1
            return
        self.k += 1
        if self._progress_fd is not None and self.k % 50 == 0:
            os.pwrite(self._progress_fd, f"{self.k:>12d}\n".encode(), 0)

    def on_exit(self):
        """Write how the run ended to the tick file, under the last tick published: ``complete``,
        ``nonfinite`` or ``stopped`` (a stop signal sent to this process), and the run's last
        tick. The process exits 0 both when the run is complete and when a signal stopped it,
        so the launcher reads this line to tell them apart (`sat_sim.launcher.run_end`)."""
        if self._progress_fd is None:
            return
        end = ("nonfinite" if self.stopped else
               "complete" if self.started and self.k > self.n_ticks else "stopped")
        os.pwrite(self._progress_fd, f"{self.last_published:>12d}\n{end} {self.n_ticks}\n".encode(), 0)

    def done(self):
        """Whether the run is over (past the last tick, or stopped on a non-finite state).

        Returns
        -------
        bool
            True when done.
        """
        return self.k > self.n_ticks or self.stopped

    def stats(self):
        """The exit stats: `SimNode.stats` plus ticks, lockstep timeouts, input gaps, per-axis dipole
        saturations and the wall time.

        Returns
        -------
        dict
            As /satsim/node_stats carries it.
        """
        s = super().stats()
        gaps = self.gaps + [{"topic": t, "from_tick": k0, "to_tick": None} for t, k0 in self.degraded.items()]
        s.update(ticks=self.last_published + 1, lockstep_timeouts=self.timeouts, input_gaps=gaps,
                 dipole_saturations=self.dipole_saturations.tolist(),
                 wall_s=(time.monotonic() - self.t_start) if self.t_start else 0.0)
        return s


def main(args=None):
    """Console entry point of the dynamics node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(DynamicsNode, args))
