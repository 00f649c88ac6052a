"""run_sim.sh's progress line (sat_sim.progress): sim time, real-time factor and ETA on a
terminal, rewritten in place; nothing when stdout is not a terminal."""
import io

from sat_sim.progress import ProgressLine, format_progress


class Tty(io.StringIO):
    def isatty(self):
        return True


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_the_line_shows_sim_time_rate_and_eta_by_hand():
    # 600 s of sim time in 10 s of wall: 60x; 2400 s left at 60x: 40 s
    assert format_progress(600.0, 3000.0, 12.0, 60.0) == \
        "sim 600 / 3000 s (20%), wall 12 s, 60.0x real time, ETA 40 s"
    assert format_progress(0.0, 29412.0, 1.0, None) == "sim 0 / 29412 s (0%), wall 1 s"
    assert format_progress(1000.0, 29412.0, 5.0, 10.0).endswith("ETA 47 min 21 s")   # 28412 s / 10


def test_on_a_terminal_one_line_is_rewritten_and_erased_at_the_end():
    out, clock = Tty(), Clock()
    line = ProgressLine(3000.0, 1.0, stream=out, clock=clock)
    line.update(-1)                       # not started: nothing
    assert out.getvalue() == ""
    clock.t += 2.0
    line.update(0)                        # first tick: the rate's origin, no rate yet
    clock.t += 0.1
    line.update(50)                       # within min_interval_s: not rewritten
    clock.t += 9.9
    line.update(600)                      # 600 s of sim in 10 s of wall since the first tick
    line.close()
    writes = out.getvalue().split("\r")
    assert writes[1] == "sim 0 / 3000 s (0%), wall 2 s\x1b[K"
    assert writes[2] == "sim 600 / 3000 s (20%), wall 12 s, 60.0x real time, ETA 40 s\x1b[K"
    assert writes[3] == "\x1b[K" and len(writes) == 4 and "\n" not in out.getvalue()


def test_nothing_when_not_a_terminal():
    out, clock = io.StringIO(), Clock()
    line = ProgressLine(3000.0, 1.0, stream=out, clock=clock)
    for k in range(0, 3000, 50):
        clock.t += 1.0
        line.update(k)
    line.close()
    assert out.getvalue() == ""
