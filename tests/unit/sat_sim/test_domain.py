"""ROS domain reservation: concurrent runs get distinct domains; a dead holder frees its domain."""
import os
import pwd
import shutil
import stat
import subprocess
import sys
import tempfile

import pytest

from sat_sim import domain


def test_reservations_are_distinct_and_released():
    a = domain.reserve_domain_id()
    b = domain.reserve_domain_id()
    assert a.domain_id != b.domain_id
    assert domain.FIRST_ID <= a.domain_id <= domain.LAST_ID
    assert domain.try_reserve(a.domain_id) is None          # held: nobody else gets it
    a.release()
    again = domain.try_reserve(a.domain_id)
    assert again is not None and again.domain_id == a.domain_id
    again.release()
    b.release()


def test_another_process_holding_a_domain_blocks_it_until_it_dies():
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from sat_sim.domain import reserve_domain_id; "
         "r = reserve_domain_id(); print(r.domain_id, flush=True); time.sleep(60)"],
        stdout=subprocess.PIPE, text=True)
    try:
        held = int(holder.stdout.readline())
        assert domain.try_reserve(held) is None
    finally:
        holder.kill()
        holder.wait()
    r = domain.try_reserve(held)                            # the kernel dropped the lock
    assert r is not None
    r.release()


# --- issue 12, defect 3: a user-chosen ROS_DOMAIN_ID is locked like the automatic ones ------------
def hold_in_child(domain_id):
    """A child process (not an ancestor of this one) holding `domain_id`; prints its pid."""
    return subprocess.Popen(
        [sys.executable, "-c", "import sys; from sat_sim.domain import try_reserve; "
         f"r = try_reserve({domain_id}); print('held' if r else 'busy', flush=True); sys.stdin.read()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)


def test_an_exported_id_held_by_another_run_is_refused_with_one_line_naming_it():
    free = domain.reserve_domain_id()
    did = free.domain_id
    free.release()
    child = hold_in_child(did)
    try:
        assert child.stdout.readline().strip() == "held"
        with pytest.raises(domain.DomainError) as e:
            domain.domain_for_run({"ROS_DOMAIN_ID": f" {did} "})
        msg = str(e.value)
        assert msg == (f"ROS_DOMAIN_ID {did} is in use by another satsim run (pid {child.pid}, user "
                       f"{pwd.getpwuid(os.geteuid()).pw_name}); unset it or choose another")
    finally:
        child.stdin.close()
        child.wait(timeout=30)
    did2, r = domain.domain_for_run({"ROS_DOMAIN_ID": str(did)})   # free again: locked for us
    try:
        assert did2 == did and r is not None and domain.try_reserve(did) is None
        assert domain.holder(did) == (os.getpid(), pwd.getpwuid(os.geteuid()).pw_name)
    finally:
        r.release()


def test_an_id_this_process_reserved_is_handed_to_its_runs():
    """A test harness (or campaign) reserves an id and exports it for the runs it starts, in
    process or as children: those use it without a lock of their own."""
    mine = domain.reserve_domain_id()
    try:
        assert domain.domain_for_run({"ROS_DOMAIN_ID": str(mine.domain_id)}) == (mine.domain_id, None)
        out = subprocess.run([sys.executable, "-c", "from sat_sim.domain import domain_for_run; "
                              "d, r = domain_for_run(); print(d, r is None)"],
                             env=dict(os.environ, ROS_DOMAIN_ID=str(mine.domain_id)),
                             capture_output=True, text=True, timeout=60)
        assert out.returncode == 0 and out.stdout.split() == [str(mine.domain_id), "True"], out.stderr
    finally:
        mine.release()


def test_no_exported_id_reserves_a_free_one():
    did, r = domain.domain_for_run({"ROS_DOMAIN_ID": ""})
    try:
        assert domain.FIRST_ID <= did <= domain.LAST_ID and domain.try_reserve(did) is None
    finally:
        r.release()


@pytest.mark.parametrize("raw", ["abc", "1.5", "-1", "233", "0x10", "1e3"])
def test_malformed_exported_ids_are_refused(raw):
    with pytest.raises(domain.DomainError, match=r"^ROS_DOMAIN_ID '.*' is not an integer in 0\.\.232$"):
        domain.domain_for_run({"ROS_DOMAIN_ID": raw})


# --- issue 12, defect 10: a second Unix user shares the locks (DDS domains are machine-wide) -------
NOBODY = 65534
SYSTEM_PYTHON = "/usr/bin/python3"    # readable by every user (the project venv may not be)

NOBODY_SCRIPT = r"""
import importlib.util, os, sys
spec = importlib.util.spec_from_file_location("domain", sys.argv[1])
d = importlib.util.module_from_spec(spec); spec.loader.exec_module(d)
held_by_root = int(sys.argv[2])
assert os.geteuid() == 65534, os.geteuid()
assert d.try_reserve(held_by_root) is None, "a domain another user holds must be held for me too"
try:
    d.domain_for_run({"ROS_DOMAIN_ID": str(held_by_root)})
    raise AssertionError("not refused")
except d.DomainError as e:
    print("refused:", e, flush=True)
mine = d.try_reserve(held_by_root + 1)             # a new lock file, created by this user
auto = d.reserve_domain_id()                       # opens/creates files of its own (first, it
                                                   # could draw held_by_root + 1 itself)
assert mine is not None and auto.domain_id not in (held_by_root, held_by_root + 1)
print("holding", mine.domain_id, auto.domain_id, flush=True)
sys.stdin.read()
"""


def test_a_second_user_shares_the_locks_without_a_traceback(tmp_path, monkeypatch):
    shared = tempfile.mkdtemp(prefix="satsim-domain-test-")   # like /tmp: both users reach it
    try:
        os.chmod(shared, 0o1777)
        monkeypatch.setattr(tempfile, "tempdir", shared)          # this (root) process' <tmp>
        script = os.path.join(shared, "domain.py")
        shutil.copyfile(domain.__file__, script)
        os.chmod(script, 0o644)
        root_held = domain.try_reserve(17)                        # created by root, mode 0644
        assert root_held is not None
        # we run as root in CI: switching to 'nobody' must work, the test never skips
        assert os.geteuid() == 0, "this test switches users: run it as root"
        assert os.path.exists(SYSTEM_PYTHON) and shutil.which("setpriv"), "setpriv and /usr/bin/python3 are needed"
        child = subprocess.Popen(
            ["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups", SYSTEM_PYTHON,
             "-c", NOBODY_SCRIPT, script, "17"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env={"PATH": "/usr/bin:/bin", "TMPDIR": shared, "HOME": shared})
        try:
            refused = child.stdout.readline().strip()
            holding = child.stdout.readline().split()
            assert holding[:1] == ["holding"], (refused, holding, child.stderr.read() if child.poll() is not None else "")
            root_name = pwd.getpwuid(0).pw_name
            assert refused == (f"refused: ROS_DOMAIN_ID 17 is in use by another satsim run (pid "
                               f"{os.getpid()}, user {root_name}); unset it or choose another")
            theirs, their_auto = int(holding[1]), int(holding[2])
            assert theirs == 18
            for did in (theirs, their_auto):           # and their locks hold against root
                assert domain.try_reserve(did) is None
                with pytest.raises(domain.DomainError, match=rf"ROS_DOMAIN_ID {did} is in use by another "
                                   rf"satsim run \(pid {child.pid}, user {pwd.getpwuid(NOBODY).pw_name}\)"):
                    domain.domain_for_run({"ROS_DOMAIN_ID": str(did)})
        finally:
            child.stdin.close()
            rc = child.wait(timeout=30)
        err = child.stderr.read()
        assert rc == 0 and "Traceback" not in err, err
        d = os.path.join(shared, "satsim-domains")
        assert stat.S_IMODE(os.stat(d).st_mode) == 0o1777
        st = os.stat(os.path.join(d, "18.lock"))
        assert st.st_uid == NOBODY and stat.S_IMODE(st.st_mode) == 0o644
        again = domain.try_reserve(18)                    # the kernel dropped nobody's lock
        assert again is not None
        again.release()
        root_held.release()
    finally:
        shutil.rmtree(shared, ignore_errors=True)
