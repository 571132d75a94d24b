"""SCHED_FIFO for the processes on the stack's critical path (Linux; no rclpy).

Why: on a 2-core machine a tick's chain (HAL -> detector -> controllers -> HAL) crosses five
processes, and every message also wakes the recorder. With everyone at normal priority the
wake-ups of readers that are off the critical path preempt the ones on it; measured here,
lockstep ran at 0.66-0.74x real time that way and at 1.0-1.2x with the HAL, the detector and
the controllers at SCHED_FIFO 10 (the recorder left at normal priority, so it fills the gaps).
Lockstep's results do not depend on it (it is deterministic), realtime's punctuality does.

A priority given to a process's main thread right after exec is inherited by every thread it
creates later (DDS's receive threads included); `set_fifo` also sets the threads that already
exist. Needs CAP_SYS_NICE (root, or an RLIMIT_RTPRIO grant): `fifo_permitted` tells, without
changing this process's own scheduling.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

PRIORITY_RANGE = (0, 99)  # 0 = normal scheduling (SCHED_OTHER); 1 .. 99 = SCHED_FIFO priority


def check_priority(priority: int, field: str = "priority") -> None:
    lo, hi = PRIORITY_RANGE
    if isinstance(priority, bool) or not isinstance(priority, int) or not lo <= priority <= hi:
        raise ValueError(
            f"{field}: {priority!r} is outside the allowed range [{lo}, {hi}] "
            "(0 = normal scheduling, 1 .. 99 = SCHED_FIFO priority)"
        )


def fifo_permitted(priority: int = 1) -> bool:
    """Whether this process may use SCHED_FIFO `priority`: tried in a throwaway thread (on
    Linux the policy is per thread, so the caller's own threads are untouched)."""
    check_priority(priority)
    if priority == 0:
        return True
    if not hasattr(os, "SCHED_FIFO"):
        return False
    result: list[bool] = []

    def attempt() -> None:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        except OSError:
            result.append(False)
        else:
            result.append(True)

    probe = threading.Thread(target=attempt, name="fifo_probe")
    probe.start()
    probe.join()
    return result[0]


def set_fifo(pid: int, priority: int) -> int:
    """Put every thread of process `pid` at SCHED_FIFO `priority`; returns how many threads.

    Raises OSError (EPERM without CAP_SYS_NICE, ESRCH when the process is gone)."""
    check_priority(priority)
    if priority == 0:
        return 0
    tasks = Path(f"/proc/{pid}/task")
    tids = [int(t.name) for t in tasks.iterdir()] if tasks.is_dir() else [pid]
    for tid in tids:
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
        except ProcessLookupError:
            if tid == pid:
                raise
            # a thread that ended between the listing and now needs no priority
    return len(tids)


def policy_of(tid: int) -> str:
    """'SCHED_FIFO 10', 'SCHED_OTHER 0', ...: the policy and priority of thread `tid` (a
    process id names its main thread; 0 = the calling thread)."""
    policy = os.sched_getscheduler(tid)
    names = {
        getattr(os, n): n
        for n in ("SCHED_OTHER", "SCHED_FIFO", "SCHED_RR", "SCHED_BATCH", "SCHED_IDLE")
        if hasattr(os, n)
    }
    return f"{names.get(policy, str(policy))} {os.sched_getparam(tid).sched_priority}"
