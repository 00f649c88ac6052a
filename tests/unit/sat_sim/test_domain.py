"""ROS domain reservation: concurrent runs get distinct domains; a dead holder frees its domain."""
import subprocess
import sys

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
