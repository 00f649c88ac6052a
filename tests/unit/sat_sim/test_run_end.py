"""The dynamics' tick file and how the launcher reads it: the first line is the last tick (what
the launcher polls while the run goes on), the second, written at the dynamics' exit, how the
run ended. A ticking process that exits 0 without `complete` ended the run early, and the run's
failures say so in one line (tests/integration/test_ticking_node_stopped.py runs the real case)."""
from sat_sim.launcher import current_tick, failure_text, node_failures, run_end


def _tick_file(tmp_path, text):
    p = tmp_path / "dynamics.tick"
    p.write_text(text, encoding="ascii")
    return str(p)


def test_the_tick_file_while_running_and_at_each_end(tmp_path):
    running = _tick_file(tmp_path, f"{150:>12d}\n")
    assert current_tick(running) == 150 and run_end(running) == (None, None)
    for end in ("complete", "stopped", "nonfinite"):
        f = _tick_file(tmp_path, f"{321:>12d}\n{end} 400\n")
        assert current_tick(f) == 321 and run_end(f) == (end, 400)
    assert current_tick(str(tmp_path / "absent")) == -1 and run_end(str(tmp_path / "absent")) == (None, None)
    garbled = _tick_file(tmp_path, f"{12:>12d}\nstopped four hundred\n")
    assert current_tick(garbled) == 12 and run_end(garbled) == (None, None)


def _result(early, **kw):
    r = {"exit_codes": {"recorder": 0, "dynamics": 0}, "errors": {}, "logs": {"dynamics": "logs/dynamics.log"},
         "early_end": early, "interrupted": False}
    r.update(kw)
    return r


def test_an_early_end_is_a_failure_named_in_one_line():
    early = {"node": "dynamics", "at_tick": 102, "last_tick": 400, "end": "stopped"}
    (f,) = node_failures(_result(early))
    assert (f["node"], f["exit_code"], f["at_tick"], f["end"]) == ("dynamics", 0, 102, "stopped")
    assert failure_text(f) == ("node dynamics ended the run early, at tick 102 of 400: a stop signal "
                               "was sent to it, not to run_sim (log: logs/dynamics.log)")


def test_no_early_end_when_complete_interrupted_or_taken_down_on_purpose():
    assert node_failures(_result(None)) == []
    early = {"node": "dynamics", "at_tick": 102, "last_tick": 400, "end": "stopped"}
    assert node_failures(_result(early, interrupted=True)) == []
    faults = [{"at_tick": 100, "action": "term", "node": "dynamics"}]
    assert node_failures(_result(early, injected_faults=faults)) == []


def test_an_end_the_dynamics_did_not_write_is_unknown_not_complete():
    early = {"node": "tick_chain", "at_tick": 50, "last_tick": None, "end": "unknown"}
    (f,) = node_failures(_result(early, exit_codes={"recorder": 0, "tick_chain": 0}, logs={}))
    assert failure_text(f) == "node tick_chain ended the run early, at tick 50: it did not say why"


def test_an_early_end_before_the_first_tick_says_so():
    """Stopped while it waited for the graph, the dynamics published no tick (its tick file's
    first line is -1): the line says "before tick 0", not "at tick -1"."""
    early = {"node": "dynamics", "at_tick": -1, "last_tick": 60, "end": "stopped"}
    (f,) = node_failures(_result(early))
    assert failure_text(f) == ("node dynamics ended the run early, before tick 0 of 60: a stop signal "
                               "was sent to it, not to run_sim (log: logs/dynamics.log)")
