"""Starts the node graph as separate processes (there is no `ros2 launch` here), supervises them
(stop signals, node deaths, start-up failures, exit codes), records the run and prints a summary.
Used by scripts/run_sim.sh; also a Python API (`run_graph`). The run's files (graph, parameter
file, provenance, bag path, node commands) are built by `sat_sim.run_files` before anything
starts."""
import argparse
import datetime
import json
import os
import re
import shlex
import signal
import subprocess
import sys
import threading
import time

import numpy as np

from sat_common.interface import NODE_EXIT_NONFINITE_STATE, TOPIC_BY_NAME
from sat_common.parameters import ParameterError
from sat_common.requirement import REQUIREMENT

from .domain import DomainError, domain_for_run
from .live_view import PortError, check_port
from .run_files import COMPOSED_PROCESS, LAYOUTS, RECORDER, TICKING_NODE, write_run_files
from .scenario import parse_overrides, planner_section, resolve_scenario, scenario_path

def pick_domain_id():
    """(domain id, reservation): the caller's ROS_DOMAIN_ID if set (their choice), else a free
    domain; either is reserved for this run's lifetime (`sat_sim.domain.domain_for_run`), so
    concurrent runs never meet. DomainError (one line) if another run holds the exported id.

    Returns
    -------
    domain_id : int
        The ROS domain id.
    reservation : object
        The domain lock (its `fileno()` is kept open by the nodes, `release()` frees it).
    """
    return domain_for_run()


class Graph:
    """The processes of one run. Each node runs in its own session (`setsid`: a terminal's
    Ctrl-C reaches only the launcher, which stops the nodes in order); `keep_fds` (the domain
    lock) are inherited by every node, so the lock lasts as long as the last process of the graph
    even if the launcher itself is SIGKILLed.

    Parameters
    ----------
    run_dir : str
        The run folder (its logs/ holds each node's log).
    env : dict
        The nodes' environment (`node_environment` with ROS_DOMAIN_ID).
    keep_fds : sequence of int, optional
        File descriptors every node inherits (the domain lock).
    """

    def __init__(self, run_dir, env, keep_fds=()):
        self.run_dir = run_dir
        self.env = env
        self.keep_fds = tuple(keep_fds)
        self.procs = {}
        self.logs = {}
        self.cmds = {}
        self.killed = False
        self.generations = {}
        os.makedirs(os.path.join(run_dir, "logs"), exist_ok=True)

    def log_path(self, name):
        """The log file of node `name`'s current start (name.log, name.2.log after a restart).

        Parameters
        ----------
        name : str
            Node name.

        Returns
        -------
        str
            The log path.
        """
        gen = self.generations.get(name, 1)
        return os.path.join(self.run_dir, "logs", f"{name}.log" if gen == 1 else f"{name}.{gen}.log")

    def start(self, name, cmd):
        """Start a node; OSError (command not found, not executable) is the caller's to report.

        Parameters
        ----------
        name : str
            Node name.
        cmd : list of str
            The node's command.
        """
        gen = self.generations.get(name, 0) + 1
        self.generations[name] = gen
        self.cmds[name] = cmd
        log = open(self.log_path(name), "wb")
        if name in self.logs:
            self.logs[name].close()
        self.logs[name] = log
        try:
            self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                                start_new_session=True, pass_fds=self.keep_fds)
        except OSError as e:
            log.write(f"cannot start {cmd[0]!r}: {e.strerror}\n".encode())
            log.flush()
            raise

    def error_line(self, name):
        """The one line that says why a node failed: the exception of the last traceback in its
        log, else the node's own last one-line error (`name_node: error: ...`), else the last
        line mentioning an error, else its last line.

        Parameters
        ----------
        name : str
            Node name.

        Returns
        -------
        str
            The line ('' when the log cannot be read).
        """
        try:
            with open(self.log_path(name), encoding="utf-8", errors="replace") as f:
                raw = [ln.rstrip() for ln in f if ln.strip()]
        except OSError:
            return ""
        tb = [i for i, ln in enumerate(raw) if ln.startswith("Traceback (most recent call last)")]
        if tb:
            exc = [ln for ln in raw[tb[-1] + 1:] if not ln[0].isspace()]
            if exc:
                return exc[0].strip()
        lines = [ln.strip() for ln in raw]
        own = [ln for ln in lines if re.match(r"^[\w.-]+: error: ", ln)]
        errs = [ln for ln in lines if "error" in ln.lower()]
        return (own or errs or lines or [""])[-1]

    def signal(self, name, sig):
        """Send `sig` to node `name`'s process group, if the node is still running.

        Parameters
        ----------
        name : str
            Node name.
        sig : signal.Signals
            The signal.
        """
        p = self.procs.get(name)
        if p is not None and p.poll() is None:
            try:
                os.killpg(p.pid, sig)
            except ProcessLookupError:
                pass

    def reap_group(self, name, timeout=5.0):
        """After a node's own process has exited, end whatever it left in its process group
        (a wrapper's children): SIGTERM, then SIGKILL; wait until the group is gone.

        Parameters
        ----------
        name : str
            Node name.
        timeout : float, optional
            Wait after SIGTERM, and again after SIGKILL [s].
        """
        p = self.procs.get(name)
        if p is None:
            return
        deadline = time.monotonic() + timeout
        sig = signal.SIGTERM
        while True:
            try:
                os.killpg(p.pid, sig if sig else 0)
            except ProcessLookupError:
                return
            except PermissionError:
                return
            if time.monotonic() > deadline:
                if sig == signal.SIGKILL:
                    return          # unkillable (D state, zombies of a non-reaping init)
                sig, deadline = signal.SIGKILL, time.monotonic() + timeout
                self.killed = True
                continue
            sig = 0
            time.sleep(0.02)

    def stop(self, name, timeout=10.0, interrupt=True):
        """Stop node `name`: SIGINT, SIGKILL after `timeout`, then its process group reaped.

        Parameters
        ----------
        name : str
            Node name.
        timeout : float, optional
            Wait for the node to exit after SIGINT [s].
        interrupt : bool, optional
            Send the SIGINT (False: it was sent already, `stop_together`).

        Returns
        -------
        int or None
            Its exit code (negative: killed by that signal); None for a node never started.
        """
        p = self.procs.get(name)
        if p is None:
            return None
        if p.poll() is None:
            if interrupt:
                self.signal(name, signal.SIGINT)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                self.signal(name, signal.SIGKILL)
                self.killed = True
                p.wait()
        self.reap_group(name)
        return p.returncode

    def stop_together(self, names, timeout=10.0):
        """Stop the nodes `names` at once: SIGINT to each, then each waited for (SIGKILL after
        `timeout`) and its process group reaped. Nodes that do not depend on one another stop
        in the time of the slowest, not of them all (each takes a few tenths of a second to
        publish its stats and tear rclpy down).

        Parameters
        ----------
        names : sequence of str
            Node names.
        timeout : float, optional
            Wait for each node to exit after SIGINT [s].
        """
        for n in names:
            p = self.procs.get(n)
            if p is not None and p.poll() is None:
                self.signal(n, signal.SIGINT)
        for n in names:
            self.stop(n, timeout=timeout, interrupt=False)

    def inject(self, action, name):
        """Fault injection: 'kill' (SIGKILL), 'term' (SIGTERM) or 'restart' a node.

        Parameters
        ----------
        action : {'kill', 'term', 'restart'}
            The fault (ValueError for another).
        name : str
            Node name.
        """
        if action == "kill":
            self.signal(name, signal.SIGKILL)
            self.killed = True
            self.procs[name].wait()
        elif action == "term":
            self.signal(name, signal.SIGTERM)
            try:   # a node that ignores SIGTERM must not hang the supervisor
                self.procs[name].wait(timeout=60.0)
            except subprocess.TimeoutExpired:
                self.signal(name, signal.SIGKILL)
                self.killed = True
                self.procs[name].wait()
        elif action == "restart":
            self.start(name, self.cmds[name])
        else:
            raise ValueError(f"unknown fault action {action!r}")

    def ended_abnormally(self):
        """Did any process of the graph die by a signal, exit non-zero or have to be killed?

        Returns
        -------
        bool
            True when one did.
        """
        return self.killed or any(p.returncode != 0 for p in self.procs.values())

    def clean_shared_memory(self, force=False):
        """A Fast DDS process that did not exit cleanly (SIGKILLed by the launcher or by anyone
        else, crashed) leaves its shared-memory files in /dev/shm, and so do the ports it wrote
        to: remove those no live process uses (`sat_sim.shm`), never another graph's.

        Parameters
        ----------
        force : bool, optional
            Clean even when every process ended normally.
        """
        if force or self.ended_abnormally():
            from .shm import clean_dead_files
            clean_dead_files(int(self.env["ROS_DOMAIN_ID"]))

    def stop_all(self, order):
        """Stop the nodes in `order` one after the other, then close their logs.

        Parameters
        ----------
        order : sequence of str
            Node names.
        """
        for n in order:
            self.stop(n)
        for log in self.logs.values():
            log.close()


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class StopSignals:
    """While active, SIGINT, SIGTERM and SIGHUP (Ctrl-C, `kill`/`timeout`/a CI cancel, a closed
    terminal) only record the first signal's number in `signum`: the launcher then stops the
    graph in order, lets the recorder close the bag, keeps the domain lock until the last node
    is gone and exits 128 + signum. Installed explicitly, so a run started in the background of
    a script (which inherits SIGINT as ignored) is stoppable too. Only in the main thread (the
    only one Python delivers signals to); the previous handlers come back at exit."""

    def __init__(self):
        self.signum = None
        self._previous = {}

    def _handler(self, signum, frame):  # noqa: ARG002
        if self.signum is None:
            self.signum = signum

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc):
        for sig, old in self._previous.items():
            signal.signal(sig, old if old is not None else signal.SIG_DFL)
        self._previous = {}


def stopped_on_purpose(failed):
    """A node that stopped the run itself after its first ticks (dynamics on a non-finite state)
    did start: its failure is a run failure, even before the first progress report. Composed
    (`--layout composed`), the dynamics' status is the tick_chain process's.

    Parameters
    ----------
    failed : tuple or None
        (process, exit code) of the process that failed, or None.

    Returns
    -------
    bool
        True for the dynamics' own stop on a non-finite state.
    """
    return (failed is not None and failed[0] in (TICKING_NODE, COMPOSED_PROCESS)
            and failed[1] == NODE_EXIT_NONFINITE_STATE)


def describe_exit(code):
    """A node's exit status in words: 'exited with status 1', 'was killed by SIGKILL'.

    Parameters
    ----------
    code : int or None
        Exit code (negative: the signal; None: still running).

    Returns
    -------
    str
        The words.
    """
    if code is None:
        return "is still running"
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with status {code}"


def fastdds_profile():
    """The project's Fast DDS profile (fast heartbeats and start-up announcements).

    Returns
    -------
    str
        Path of fastdds_profile.xml in sat_common's data.
    """
    import sat_common
    return os.path.join(os.path.dirname(sat_common.__file__), "data", "fastdds_profile.xml")


def current_tick(progress_file):
    """Last tick the dynamics reported (every 50 ticks), -1 before the first report.

    Parameters
    ----------
    progress_file : str
        The dynamics' tick file.

    Returns
    -------
    int
        The tick, or -1.
    """
    try:
        with open(progress_file, encoding="ascii") as f:
            return int(f.readline().strip() or -1)
    except (OSError, ValueError):
        return -1


def run_end(progress_file):
    """How the dynamics said the run ended, and its last tick: the tick file's second line,
    written at the dynamics' exit (`DynamicsNode.on_exit`) under the last tick published.

    Parameters
    ----------
    progress_file : str
        The dynamics' tick file (its first line is what `current_tick` reads).

    Returns
    -------
    end : str or None
        ``complete``, ``nonfinite`` or ``stopped``; None when the dynamics wrote no end
        (killed, or still running), or the line is unreadable.
    last_tick : int or None
        The run's last tick (n_ticks), None with no end.
    """
    try:
        with open(progress_file, encoding="ascii") as f:
            end, last = f.read().splitlines()[1].split()
        return end, int(last)
    except (OSError, ValueError, IndexError):
        return None, None


def run_graph(resolved, run_dir, scenario, controller_cmd=None, provenance_extra=None, quiet=False,
              extra_nodes=(), controller_inputs=("/sensors/magnetometer",), faults=(), monitor=None,
              domain=None, live_view=None, layout="processes"):
    """Start recorder, environment, sensors, controller (or `controller_cmd`) and dynamics;
    wait for the end of the run; return a dict with wall time, exit codes and the bag path.
    `faults`: [(sim tick, 'kill'|'term'|'restart', node)], injected in order once the dynamics
    has reached the tick (tests of the fault policy). `domain`: (id, reservation) from
    `pick_domain_id()` if the caller reserved it already (else reserved here). `live_view`:
    {"foxglove.port": P, "foxglove.host": H} adds the live view's bridge (`--foxglove`).

    Parameters
    ----------
    resolved : dict
        Node -> resolved parameters (`scenario.resolve_scenario`).
    run_dir : str
        The run folder.
    scenario : str
        Scenario name (provenance).
    controller_cmd : list of str, optional
        Command of a replacement controller node.
    provenance_extra : dict, optional
        Added to provenance.json.
    quiet : bool, optional
        No warnings on stderr for nodes lost mid-run.
    extra_nodes : sequence of (str, dict), optional
        Optional nodes (name, parameters), e.g. the stereo planner.
    controller_inputs : sequence of str, optional
        Sensor topics the replacement controller subscribes to.
    faults : sequence of (int, str, str), optional
        Faults to inject: (sim tick, action, node).
    monitor : callable, optional
        Called with ({node: pid}, tick) every supervision cycle.
    domain : tuple, optional
        (domain id, reservation) already reserved.
    live_view : dict, optional
        The live view's foxglove.* parameters.
    layout : str, optional
        ``processes`` (one per node) or ``composed`` (the tick chain in one process,
        `sat_sim.tick_chain`); faults need the node to be a process of its own.

    Returns
    -------
    dict
        The run's result (`supervise`).
    """
    files = write_run_files(resolved, run_dir, scenario, controller_cmd=controller_cmd,
                            provenance_extra=provenance_extra, extra_nodes=extra_nodes,
                            controller_inputs=controller_inputs, live_view=live_view, layout=layout)
    inside = {n for nodes in (files.composed or {}).values() for n in nodes}
    for _at, _action, node in faults:
        if node in inside:
            raise ValueError(f"fault on node {node!r}: it shares the {files.ticking} process "
                             "(layout composed); inject faults with layout processes")
    env = node_environment(run_dir)
    domain_id, reservation = domain if domain is not None else pick_domain_id()
    env["ROS_DOMAIN_ID"] = str(domain_id)
    return supervise(files, env, reservation, quiet=quiet, faults=faults, monitor=monitor)


def node_environment(run_dir):
    """The nodes' environment (without ROS_DOMAIN_ID): the caller's, with localhost discovery,
    the project's Fast DDS profile, the project's interpreter first on PATH, logs in the run.

    Parameters
    ----------
    run_dir : str
        The run folder (ROS logs in logs/ros).

    Returns
    -------
    dict
        The environment.
    """
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", fastdds_profile())
    # `python3` in a node's command (a third-party controller) is the project's interpreter
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", os.defpath)
    env["SATSIM_PYTHON"] = sys.executable
    env.setdefault("ROS_LOG_DIR", os.path.join(run_dir, "logs", "ros"))
    env["PYTHONUNBUFFERED"] = "1"
    return env


def supervise(files, env, reservation, quiet=False, faults=(), monitor=None):
    """Run the processes of `files` (a `run_files.RunFiles`) in `env` until the end of the run:
    start them in order (the ticking node last), inject `faults`, watch for stop signals and
    node deaths (before the first tick and for the recorder: the run stops; later: the run goes
    on degraded), stop everything in order, let the recorder close the bag, release the domain
    `reservation` once the last process is gone. Returns the run's result dict.

    Parameters
    ----------
    files : sat_sim.run_files.RunFiles
        The run's files, commands and start order.
    env : dict
        The nodes' environment, with ROS_DOMAIN_ID.
    reservation : object or None
        The domain lock, released at the end.
    quiet : bool, optional
        No warnings on stderr for nodes lost mid-run.
    faults : sequence of (int, str, str), optional
        Faults to inject: (sim tick, action, node).
    monitor : callable, optional
        Called with ({node: pid}, tick) every supervision cycle.

    Returns
    -------
    dict
        Wall time [s], exit codes, errors, bag path, failure, interruption and signal, domain id,
        start-up failure, nodes lost mid-run, logs, injected faults.
    """
    progress_file = files.progress_file
    g = Graph(files.run_dir, env, keep_fds=[reservation.fileno()] if reservation is not None else ())
    starts = files.start_order
    ticking = files.ticking
    order = [n for n in starts if n != ticking]
    t0 = time.monotonic()
    interrupted = False
    failed = None
    failed_tick = -1
    startup_failure = None
    early_end = None
    dead = {}
    injected = []
    stop = StopSignals()
    with stop:
        try:
            starting = starts[0]
            try:
                for starting in starts:
                    g.start(starting, files.commands[starting])
            except OSError as e:
                failed = (starting, None)
                startup_failure = {"node": starting, "exit_code": None, "log": g.log_path(starting),
                                   "error": f"cannot start {g.cmds[starting][0]!r}: {e.strerror}"}
            plan = sorted(faults)
            while failed is None:
                if stop.signum is not None:
                    interrupted = True
                    break
                tick = current_tick(progress_file)
                rc = g.procs[ticking].poll()
                if rc is not None:
                    if rc != 0 and tick < 0:
                        failed, failed_tick = (ticking, rc), tick
                    elif rc == 0 and stop.signum is None:
                        # exit 0 is also what a stop signal sent to the ticking process itself
                        # gives (not to run_sim): the dynamics' last line says which it was,
                        # also for a stop before its first tick (while it waits for the graph)
                        end, last = run_end(progress_file)
                        if end != "complete":
                            early_end = {"node": ticking, "at_tick": current_tick(progress_file),
                                         "last_tick": last, "end": end or "unknown"}
                    break
                if monitor is not None:
                    monitor({n: p.pid for n, p in g.procs.items() if p.poll() is None}, tick)
                while plan and tick >= plan[0][0]:
                    at, action, node = plan.pop(0)
                    g.inject(action, node)
                    injected.append({"at_tick": at, "action": action, "node": node})
                down = set()
                for f in injected:   # nodes taken down on purpose and not restarted since
                    (down.add if f["action"] in ("kill", "term") else down.discard)(f["node"])
                for n in order:
                    prc = g.procs[n].poll()
                    if prc is None or n in down or n in dead:
                        continue
                    if tick < 0 or n == RECORDER:
                        # before the first tick nothing can run degraded; without the recorder
                        # nothing is recorded: stop the run
                        failed, failed_tick = (n, prc), tick
                        break
                    # killed by anyone or crashed mid-run: the dynamics applies its lockstep
                    # timeout policy (degraded mode) and the run goes on; reported at the end
                    dead[n] = {"node": n, "exit_code": prc, "at_tick": tick}
                    if not quiet:
                        try:   # (a closed terminal must not end the run)
                            print(f"run_sim: warning: node {n} {describe_exit(prc)} near tick {tick}; "
                                  "the run goes on degraded", file=sys.stderr, flush=True)
                        except OSError:
                            pass
                time.sleep(0.05)
        except KeyboardInterrupt:   # only where the handlers could not be installed (a thread)
            interrupted = True
        except BaseException:
            # anything else (a caller's timeout, a bug): never leave processes behind
            g.stop_all([ticking] + order[1:] + [RECORDER])
            g.clean_shared_memory(force=True)
            if reservation is not None:
                reservation.release()
            raise
        wall = time.monotonic() - t0
        if failed or interrupted:
            g.signal(ticking, signal.SIGINT)
        g.stop(ticking, timeout=15)
        g.stop_together(order[1:])
        rec = g.procs.get(RECORDER)
        if rec is not None:
            # the recorder closes the bag once it has every node's exit stats (or after its
            # close timeout); a node that failed at start-up never sends them, and nothing was
            # published yet: then only a short grace before SIGINT tells it to close
            startup = failed is not None and failed_tick < 0 and not stopped_on_purpose(failed)
            try:
                rec.wait(timeout=2.0 if startup else files.recorder_close_timeout_s + 10)
            except subprocess.TimeoutExpired:
                pass
        g.stop_all([RECORDER])
        g.clean_shared_memory(force=interrupted)
        # every process of the graph is gone: only now may another run take the domain id
        if reservation is not None:
            reservation.release()
    codes = {n: p.returncode for n, p in g.procs.items()}
    errors = {n: g.error_line(n) for n, c in codes.items() if c not in (0, None)}
    if failed and failed_tick < 0 and startup_failure is None and not stopped_on_purpose(failed):
        n = failed[0]
        startup_failure = {"node": n, "exit_code": failed[1], "log": g.log_path(n),
                           "error": errors.get(n) or describe_exit(failed[1])}
    return {"expected_stats": files.expect_stats, "wall_s": wall, "exit_codes": codes, "errors": errors,
            "bag": files.bag, "failed": failed,
            "pids": [p.pid for p in g.procs.values()],
            "interrupted": interrupted, "signal": stop.signum, "domain_id": int(env["ROS_DOMAIN_ID"]),
            "startup_failure": startup_failure, "dead_nodes": list(dead.values()),
            "logs": {n: g.log_path(n) for n in g.procs},
            "injected_faults": injected, "early_end": early_end}


def detumble_summary(t_s, omega_rad_s, threshold_deg_s=REQUIREMENT["detumble_rate_deg_s"]):
    """Time |omega| first falls below the threshold (the detumbling milestone of
    sat_common.requirement by default) and stays below; final |omega| [deg/s].

    Parameters
    ----------
    t_s : array_like, shape (M,)
        Times [s].
    omega_rad_s : ndarray, shape (M, 3)
        Body rates [rad/s].
    threshold_deg_s : float, optional
        Detumbled below this |omega| [deg/s].

    Returns
    -------
    dict
        detumble_time_s (None: never for good), final_rate_deg_s (3,), final_rate_norm_deg_s.
    """
    from .analysis import time_for_good
    wn = np.degrees(np.linalg.norm(omega_rad_s, axis=1))
    t_det = time_for_good(np.asarray(t_s, dtype=float), wn < threshold_deg_s)
    return {"detumble_time_s": t_det, "final_rate_deg_s": np.degrees(omega_rad_s[-1]).tolist(),
            "final_rate_norm_deg_s": float(wn[-1])}


def summarize(result, scenario):
    """The run's summary from its bag: detumbling, sim time and real-time factor, messages
    recorded and lost (against the nodes' exit stats), lockstep timeouts, dipole saturations,
    faults, input gaps, node failures and the wheels' peaks if any.

    Parameters
    ----------
    result : dict
        The run's result (`run_graph`).
    scenario : str
        Scenario name.

    Returns
    -------
    dict
        The summary (summary.json).
    """
    from . import bag as B
    s = {"scenario": scenario, "bag": result["bag"], "wall_s": round(result["wall_s"], 3)}
    truth = B.truth_arrays(result["bag"])
    s.update(detumble_summary(truth["t_s"], truth["omega"]))
    sim_s = float(truth["t_s"][-1])
    s["sim_time_s"] = sim_s
    s["real_time_factor"] = round(sim_s / result["wall_s"], 1) if result["wall_s"] > 0 else None
    counts = B.topic_counts(result["bag"])
    stats = {x["node"]: x for x in B.strings(result["bag"], "/satsim/node_stats")}
    published = {}
    for st in stats.values():
        for t, n in st["published"].items():
            published[t] = published.get(t, 0) + n
    lost = {t: published[t] - counts.get(t, 0) for t in published
            if t in TOPIC_BY_NAME and t != "/satsim/recorder_progress" and published[t] > counts.get(t, 0)}
    s["messages_recorded"] = int(sum(counts.values()))
    s["messages_lost"] = lost
    dyn = stats.get("dynamics", {})
    s["lockstep_timeouts"] = dyn.get("lockstep_timeouts")
    s["dipole_saturations"] = dyn.get("dipole_saturations")   # ticks clipped per axis by the plant
    s["faults"] = {n: st.get("faults", {}) for n, st in stats.items() if st.get("faults")}
    s["input_gaps"] = dyn.get("input_gaps", [])
    s["injected_faults"] = result.get("injected_faults", [])
    s["missing_stats"] = sorted(set(result.get("expected_stats", [])) - set(stats))
    # a node without exit stats may have published anything: its losses are unknown, not zero
    s["messages_lost_total"] = "unknown" if s["missing_stats"] else int(sum(lost.values()))
    s["node_failures"] = node_failures(result)
    if counts.get("/truth/wheels"):
        s["wheels"] = wheel_summary(result["bag"], truth)
    return s


def wheel_summary(bag, truth):
    """Peaks of the wheel speed, spin momentum and applied torque from /truth/wheels, against
    the limits of the run's parameters (from the recorded provenance).

    Parameters
    ----------
    bag : str
        The bag folder.
    truth : dict
        Truth arrays of the bag (`bag.truth_arrays`: t_s, omega [rad/s]).

    Returns
    -------
    dict
        configuration, max_speed_rad_s, max_momentum_Nms, final_momentum_Nms, max_torque_Nm,
        limits.
    """
    from sat_dynamics.wheels import WheelSet
    from . import bag as B
    t, speed, applied = B.joint_arrays(bag, "/truth/wheels")
    prov = B.strings(bag, "/satsim/provenance")
    W = WheelSet.from_parameters(prov[0]["parameters"]["dynamics"])
    n = min(len(t), len(truth["omega"]))
    h = W.momentum(speed[:n], truth["omega"][:n])
    return {"configuration": W.configuration, "max_speed_rad_s": np.abs(speed).max(0).tolist(),
            "max_momentum_Nms": np.abs(h).max(0).tolist(), "final_momentum_Nms": h[-1].tolist(),
            "max_torque_Nm": np.abs(applied).max(0).tolist(),
            "limits": {"max_momentum_Nms": float(W.max_momentum[0]), "max_torque_Nm": float(W.max_torque[0])}}


def controller_command(text):
    """`--controller-cmd` as an argument list: shell-like quoting (shlex, so a path with a space
    can be quoted), `{python}` replaced by the project's interpreter (the nodes' PATH starts with
    its directory too, so a plain `python3` is the same interpreter).

    Parameters
    ----------
    text : str
        The option's value.

    Returns
    -------
    list of str
        The command (ParameterError, one line, for an empty or badly quoted one).
    """
    try:
        words = shlex.split(text)
    except ValueError as e:
        raise ParameterError(f"--controller-cmd: {e}") from None
    if not words:
        raise ParameterError("--controller-cmd: empty command")
    return [w.replace("{python}", sys.executable) for w in words]


def main(argv=None):
    """The `run_sim` command line: resolve the scenario and options, run the graph, print the
    summary (scripts/run_sim.sh).

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: sys.argv[1:]).

    Returns
    -------
    int
        Exit status: 0, 2 for bad parameters or input, 1 for a failed run, 128 + signal.
    """
    ap = argparse.ArgumentParser(prog="run_sim", description="Run a satsim scenario over DDS, "
                                 "record it to a rosbag2 MCAP bag and print a summary.")
    ap.add_argument("--scenario", default="default", help="scenario name under ros_ws/scenarios, or a YAML path")
    ap.add_argument("--scenario-dir", default=os.path.join(os.environ.get("SATSIM_ROOT", "."), "ros_ws", "scenarios"))
    ap.add_argument("--orbits", type=float, help="run length in orbits")
    ap.add_argument("--seed", type=int, help="run seed")
    ap.add_argument("--out", default="runs", help="parent folder of the run folder")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override any parameter (node:name=value targets one node)")
    ap.add_argument("--free-run", type=float, metavar="RTF", help="free-running mode at this real-time factor (0 = as fast as possible) instead of lockstep")
    ap.add_argument("--controller-cmd", help="command that starts a replacement controller node "
                    "(shell quoting; {python} is the project's interpreter, which is also the "
                    "first python3 on the node's PATH)")
    ap.add_argument("--controller-inputs", default="/sensors/magnetometer",
                    help="comma-separated sensor topics the replacement controller subscribes to "
                         "(the graph waits for them before the first tick)")
    ap.add_argument("--foxglove", nargs="?", const="8765", metavar="PORT",
                    help="live view: stream the running graph over the Foxglove WebSocket protocol "
                         "on this port (default 8765); open ws://localhost:PORT in Foxglove")
    ap.add_argument("--foxglove-host", default="127.0.0.1",
                    help="address the live view listens on (0.0.0.0: every interface)")
    ap.add_argument("--compression", choices=("none", "chunk", "message"),
                    help="zstd-compress the bag per MCAP chunk or per message (default: the "
                         "scenario's recorder.compression, none)")
    ap.add_argument("--layout", choices=LAYOUTS, default="processes",
                    help="processes: every node in a process of its own (default); composed: the "
                         "tick chain's nodes (environment, sensors, controller, dynamics) in one "
                         "process, like a ROS 2 component container, which is faster; the recorder, "
                         "a planner and a replacement controller keep their own processes")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON")
    a = ap.parse_args(argv)
    try:
        path = scenario_path(a.scenario, a.scenario_dir)
        over = parse_overrides(a.set)
        if a.orbits is not None:
            if not a.orbits > 0:
                raise ParameterError("--orbits must be > 0")
            over += [("run.orbits", a.orbits), ("run.duration_s", 0.0)]
        if a.seed is not None:
            over.append(("seed", a.seed))
        if a.compression is not None:
            over.append(("recorder:compression", a.compression))
        if a.free_run is not None:
            over += [("lockstep.enabled", False), ("free_run.real_time_factor", a.free_run)]
        name = os.path.splitext(os.path.basename(path))[0]
        over.append(("scenario", name))
        resolved = resolve_scenario(path, over)
        planner = planner_section(path, over)
        ctrl = controller_command(a.controller_cmd) if a.controller_cmd is not None else None
        live_view = live_view_option(a.foxglove, a.foxglove_host)
        domain = pick_domain_id()      # before anything is written: a held id starts nothing
    except (ParameterError, DomainError, PortError) as e:
        print(f"run_sim: error: {e}", file=sys.stderr)
        return 2
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    run_dir = os.path.abspath(os.path.join(a.out, f"{name}-seed{resolved['dynamics']['seed']}-{stamp}-{os.getpid()}"))
    try:
        os.makedirs(run_dir)
    except OSError as e:
        print(f"run_sim: error: cannot create run folder {run_dir}: {e.strerror}", file=sys.stderr)
        return 2
    if not a.json:
        print(f"run_sim: scenario {name}, seed {resolved['dynamics']['seed']}, run folder {run_dir}", flush=True)
        if live_view:
            print(f"run_sim: live view on ws://{live_view['foxglove.host']}:{live_view['foxglove.port']} "
                  "(Foxglove: Open connection -> Foxglove WebSocket)", flush=True)
    line = progress_line(resolved, enabled=not a.json)
    result = run_graph(resolved, run_dir, name, controller_cmd=ctrl, domain=domain,
                       controller_inputs=tuple(t for t in a.controller_inputs.split(",") if t),
                       extra_nodes=[("stereo_planner", planner)] if planner else (), live_view=live_view,
                       monitor=lambda pids, tick: line.update(tick), layout=a.layout)
    line.close()
    try:
        return report(result, name, run_dir, planner, a.json)
    except OSError:   # the terminal went away (SIGHUP): the run folder holds everything
        return 128 + result["signal"] if result["signal"] else 1


def progress_line(resolved, enabled=True):
    """The run's progress line on stdout (`sat_sim.progress`; silent unless stdout is a
    terminal and `enabled`).

    Parameters
    ----------
    resolved : dict
        Node -> resolved parameters (the dynamics' run length and control period).
    enabled : bool, optional
        False: never shown (e.g. --json).

    Returns
    -------
    sat_sim.progress.ProgressLine
        The line.
    """
    from sat_dynamics.plant import duration_s
    from .progress import ProgressLine
    p = resolved["dynamics"]
    line = ProgressLine(duration_s(p), p["time.control_period_s"])
    line.enabled = line.enabled and enabled
    return line


def live_view_option(port_text, host):
    """The bridge's foxglove.* parameters of `--foxglove [PORT]` (None without it), the port
    checked now (range; free to listen on): PortError, one line, before anything starts.

    Parameters
    ----------
    port_text : str or None
        The --foxglove value.
    host : str
        The --foxglove-host value.

    Returns
    -------
    dict or None
        {"foxglove.port": int, "foxglove.host": str}.
    """
    if port_text is None:
        return None
    try:
        port = int(port_text)
    except ValueError:
        raise PortError(f"--foxglove: port {port_text!r} is not an integer") from None
    check_port(host, port)
    return {"foxglove.port": port, "foxglove.host": host}


def report(result, name, run_dir, planner, as_json):
    """Print the summary of a finished run and return the launcher's exit status: 0 for a clean
    run, 128 + signal number when the run was stopped by a signal, 2 (bad parameters) or 1 when
    a node failed at start-up, 1 when any node died or exited non-zero (named; a node lost
    mid-run leaves the run degraded), 1 when the bag cannot be analysed.

    Parameters
    ----------
    result : dict
        The run's result (`run_graph`).
    name : str
        Scenario name.
    run_dir : str
        The run folder (summary.json is written there).
    planner : dict or None
        The stereo planner's parameters when it ran (adds the stereo analysis).
    as_json : bool
        Print the summary as JSON.

    Returns
    -------
    int
        The exit status.
    """
    sig = result.get("signal")
    sf = result.get("startup_failure")
    if sf and sig is None:
        print(f"run_sim: error: node {sf['node']} failed at start-up: {sf['error']} (log: {sf['log']})",
              file=sys.stderr)
        return 2 if sf["exit_code"] == 2 else 1
    failures = node_failures(result)
    stopped = (f"run_sim: error: interrupted by {signal.Signals(sig).name}: every node stopped, "
               "bag closed" if sig else None)
    try:
        summary = summarize(result, name)
    except Exception as e:  # noqa: BLE001 - report, never a traceback
        for f in failures:
            print(f"run_sim: error: {failure_text(f)}", file=sys.stderr)
        print(stopped or f"run_sim: error: cannot analyse the bag: {e}", file=sys.stderr)
        return 128 + sig if sig else 1
    summary["exit_codes"] = result["exit_codes"]
    try:
        from .analysis import analyse_bag, format_summary
        summary["analysis"] = analyse_bag(result["bag"])
        analysis_text = format_summary(summary["analysis"])
    except Exception as e:  # noqa: BLE001 - the run and its bag stand; report the analysis failure
        analysis_text = f"  analysis: failed ({type(e).__name__}: {e})"
    if planner:   # the stereo pair: pointing, line miss, wheel margins, verdict
        try:
            from .stereo_analysis import analyse_stereo_bag, format_stereo_summary
            summary["stereo"] = analyse_stereo_bag(result["bag"], plots=True)
            analysis_text += "\n" + format_stereo_summary(summary["stereo"])
        except Exception as e:  # noqa: BLE001
            analysis_text += f"\n  stereo analysis: failed ({type(e).__name__}: {e})"
    with open(os.path.join(run_dir, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=1, default=str)
    if as_json:
        print(json.dumps(summary, default=str))
    else:
        print_summary(summary)
        print(analysis_text)
    sys.stdout.flush()
    if stopped:
        print(stopped, file=sys.stderr)
        return 128 + sig
    if failures:
        for f in failures:
            print(f"run_sim: error: {failure_text(f)}", file=sys.stderr)
        return 1
    if result["failed"] or result["interrupted"]:
        n = result["failed"][0] if result["failed"] else "run"
        print(f"run_sim: error: {n} stopped early: {result['errors'].get(n, 'interrupted')}", file=sys.stderr)
        return 1
    return 0


def node_failures(result):
    """Every node that died or exited non-zero, and a ticking process that ended the run early
    with status 0 (a stop signal sent to it, `run_end`), except those the fault API took down on
    purpose: [{node, exit_code, at_tick (None: at the end), degraded (the run went on without
    it), error}], an early end also with `end` and `last_tick`.

    Parameters
    ----------
    result : dict
        The run's result (`run_graph`).

    Returns
    -------
    list of dict
        The failures, with their log paths.
    """
    down = set()
    for f in result.get("injected_faults", []):
        (down.add if f["action"] in ("kill", "term") else down.discard)(f["node"])
    dead = {d["node"]: d for d in result.get("dead_nodes", [])}
    out = []
    for n, code in result["exit_codes"].items():
        if n in down or (code == 0 and n not in dead):
            continue
        out.append({"node": n, "exit_code": code, "at_tick": dead.get(n, {}).get("at_tick"),
                    "degraded": n in dead, "error": result.get("errors", {}).get(n, ""),
                    "log": result.get("logs", {}).get(n)})
    early = result.get("early_end")
    if early and not result.get("interrupted") and early["node"] not in down and not any(f["node"] == early["node"] for f in out):
        why = {"stopped": "a stop signal was sent to it, not to run_sim"}.get(
            early["end"], "it did not say why")
        out.append({"node": early["node"], "exit_code": result["exit_codes"].get(early["node"]),
                    "at_tick": early["at_tick"], "degraded": False, "error": why,
                    "end": early["end"], "last_tick": early["last_tick"],
                    "log": result.get("logs", {}).get(early["node"])})
    return out


def failure_text(f):
    """One line for a failed node: what happened, when, what the run did, where its log is.

    Parameters
    ----------
    f : dict
        A failure of `node_failures`.

    Returns
    -------
    str
        The line.
    """
    if f.get("end"):
        of = f" of {f['last_tick']}" if f.get("last_tick") is not None else ""
        at = f"at tick {f['at_tick']}" if f["at_tick"] is not None and f["at_tick"] >= 0 else "before tick 0"
        text = f"node {f['node']} ended the run early, {at}{of}: {f['error']}"
        return text + (f" (log: {f['log']})" if f.get("log") else "")
    text = f"node {f['node']} {describe_exit(f['exit_code'])}"
    if f["degraded"]:
        text += f" near tick {f['at_tick']}; the run went on degraded without it"
    if f["error"] and f["exit_code"] is not None and f["exit_code"] > 0:
        text += f": {f['error']}"
    return text + (f" (log: {f['log']})" if f.get("log") else "")


def print_summary(s):
    """Print the run's summary (`summarize`) as a few lines on stdout.

    Parameters
    ----------
    s : dict
        The summary.
    """
    det = s["detumble_time_s"]
    print(f"  detumbling (|omega| < 0.5 deg/s for good): {'not reached' if det is None else f'{det:.0f} s ({det / 60:.1f} min)'}")
    fr = s["final_rate_deg_s"]
    print(f"  final body rate: ({fr[0]:+.4f}, {fr[1]:+.4f}, {fr[2]:+.4f}) deg/s, |omega| = {s['final_rate_norm_deg_s']:.4f} deg/s")
    print(f"  sim time {s['sim_time_s']:.0f} s in {s['wall_s']:.1f} s wall: {s['real_time_factor']}x real time")
    lost = s.get("messages_lost_total", sum(s["messages_lost"].values()))
    if lost == "unknown":
        lost = (f"unknown (no exit stats from {', '.join(s['missing_stats'])}"
                + (f"; at least {sum(s['messages_lost'].values())}" if s["messages_lost"] else "") + ")")
    print(f"  recorded {s['messages_recorded']} messages, lost {lost}; lockstep timeouts: {s['lockstep_timeouts']}")
    if any(s.get("dipole_saturations") or ()):
        print("  magnetorquer saturation (plant limit): " + ", ".join(
            f"{a} {n} ticks" for a, n in zip("xyz", s["dipole_saturations"])))
    if s["faults"]:
        print(f"  faults: {json.dumps(s['faults'])}")
    for gap in s.get("input_gaps", []):
        print(f"  input gap: {gap['topic']} from tick {gap['from_tick']} to {gap['to_tick']}")
    for f in s.get("injected_faults", []):
        print(f"  injected: {f['action']} {f['node']} at tick {f['at_tick']}")
    if s.get("missing_stats"):
        print(f"  no exit stats from: {', '.join(s['missing_stats'])}")
    for f in s.get("node_failures", []):
        print(f"  FAILED: {failure_text(f)}")
    if s.get("wheels"):
        w = s["wheels"]
        print(f"  wheels ({w['configuration']}): max |h| = {', '.join(f'{x:.3f}' for x in w['max_momentum_Nms'])} N m s "
              f"(limit {w['limits']['max_momentum_Nms']}), final h = {', '.join(f'{x:.3f}' for x in w['final_momentum_Nms'])} N m s, "
              f"max |u| = {', '.join(f'{x:.2e}' for x in w['max_torque_Nm'])} N m (limit {w['limits']['max_torque_Nm']})")
    print(f"  bag: {s['bag']}")


if __name__ == "__main__":
    raise SystemExit(main())
