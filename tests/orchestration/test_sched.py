"""SCHED_FIFO for the critical-path processes: every thread, inherited by later ones."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from exo_pantoe_control.common import sched

# A child with one thread before the priority is set and one created after it.
CHILD = """
import sys, threading, time
first = threading.Thread(target=time.sleep, args=(30,), daemon=True); first.start()
print("one", flush=True)
sys.stdin.readline()
later = threading.Thread(target=time.sleep, args=(30,), daemon=True); later.start()
print("two", flush=True)
time.sleep(30)
"""

needs_fifo = pytest.mark.skipif(
    not sched.fifo_permitted(), reason="SCHED_FIFO not permitted here (needs CAP_SYS_NICE)"
)


@pytest.mark.parametrize("bad", [-1, 100, 2.5, True, "10"])
def test_bad_priorities_name_the_range(bad: object) -> None:
    with pytest.raises(ValueError, match=r"priority: .* outside the allowed range \[0, 99\]"):
        sched.check_priority(bad)  # type: ignore[arg-type]


def test_probe_leaves_the_caller_alone() -> None:
    before = sched.policy_of(0)
    assert isinstance(sched.fifo_permitted(10), bool)
    assert sched.policy_of(0) == before
    assert sched.fifo_permitted(0) is True  # normal scheduling needs no permission


def _tasks(pid: int) -> list[int]:
    return [int(t) for t in os.listdir(f"/proc/{pid}/task")]


@needs_fifo
def test_every_thread_now_and_later() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None and proc.stdin is not None
        assert proc.stdout.readline().strip() == "one"
        assert sched.policy_of(proc.pid) == "SCHED_OTHER 0"
        assert sched.set_fifo(proc.pid, 7) == len(_tasks(proc.pid)) >= 2
        proc.stdin.write("go\n")
        proc.stdin.flush()
        assert proc.stdout.readline().strip() == "two"
        time.sleep(0.05)
        tasks = _tasks(proc.pid)
        assert len(tasks) >= 3
        assert {sched.policy_of(t) for t in tasks} == {"SCHED_FIFO 7"}
    finally:
        proc.kill()
        proc.wait()


def test_zero_changes_nothing_and_a_gone_process_raises() -> None:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    assert sched.set_fifo(proc.pid, 0) == 0
    if sched.fifo_permitted():
        with pytest.raises(ProcessLookupError):
            sched.set_fifo(proc.pid, 5)
