"""The run's progress line on a terminal (`run_sim.sh`): sim time, real-time factor and ETA,
one line rewritten in place; nothing at all when the stream is not a terminal (a log, a pipe, CI).
Fed by the launcher's monitor with the tick the dynamics last reported (every 50 ticks)."""
import sys
import time


def format_progress(sim_s, total_s, wall_s, rtf):
    """'sim 1200 / 29412 s (4%), wall 16 s, 77.0x real time, ETA 6 min 6 s' (rtf None: not known
    yet).

    Parameters
    ----------
    sim_s : float
        Sim time reached [s].
    total_s : float
        Sim time of the whole run [s].
    wall_s : float
        Wall time since the start [s].
    rtf : float or None
        Real-time factor (sim s per wall s); None or <= 0 leaves out the factor and the ETA.

    Returns
    -------
    str
        The progress text.
    """
    pct = 100.0 * sim_s / total_s if total_s > 0 else 100.0
    text = f"sim {sim_s:.0f} / {total_s:.0f} s ({pct:.0f}%), wall {wall_s:.0f} s"
    if rtf is None or rtf <= 0:
        return text
    eta = max(total_s - sim_s, 0.0) / rtf
    m, s = divmod(int(round(eta)), 60)
    return text + f", {rtf:.1f}x real time, ETA " + (f"{m} min {s} s" if m else f"{s} s")


class ProgressLine:
    """One progress line on `stream` when it is a terminal.

    Parameters
    ----------
    total_s : float
        Sim time of the whole run [s].
    tick_s : float
        Control tick [s] (the dynamics reports tick numbers).
    stream : file
        Where to write (default sys.stdout); not a terminal: nothing is ever written.
    min_interval_s : float
        Wall time between two rewrites [s].
    clock : callable
        Wall clock [s] (time.monotonic; a fake one in the tests).
    """

    def __init__(self, total_s, tick_s, stream=None, min_interval_s=0.5, clock=time.monotonic):
        self.stream = stream if stream is not None else sys.stdout
        try:
            self.enabled = bool(self.stream.isatty())
        except (AttributeError, ValueError, OSError):
            self.enabled = False
        self.total_s, self.tick_s = float(total_s), float(tick_s)
        self.min_interval_s = min_interval_s
        self.clock = clock
        self.t0 = clock()
        self.first = None          # (wall, sim) at the first reported tick: the RTF's origin
        self.last_write = None
        self.shown = False

    def update(self, tick):
        """The dynamics has reached `tick` (-1: not started): rewrite the line, at most every
        min_interval_s.

        Parameters
        ----------
        tick : int
            The last tick the dynamics reported (-1: not started).
        """
        if not self.enabled or tick < 0:
            return
        now = self.clock()
        if self.last_write is not None and now - self.last_write < self.min_interval_s:
            return
        sim_s = tick * self.tick_s
        if self.first is None:
            self.first = (now, sim_s)
        dt = now - self.first[0]
        rtf = (sim_s - self.first[1]) / dt if dt > 0 and sim_s > self.first[1] else None
        self._write("\r" + format_progress(sim_s, self.total_s, now - self.t0, rtf) + "\x1b[K")
        self.last_write = now
        self.shown = True

    def close(self):
        """Erase the line (the summary follows on a clean line)."""
        if self.shown:
            self._write("\r\x1b[K")
            self.shown = False

    def _write(self, text):
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):   # the terminal went away: the run goes on
            self.enabled = False
