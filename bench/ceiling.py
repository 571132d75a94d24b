"""The machine's own timing ceiling, for the realtime benchmarks' same-run baselines.

- `empty_loop`: the HAL's DeadlineLoop and LoopThread with an empty tick (no ROS): the best a
  Python loop can do here.
- `c_probe`: `stall_probe.c` (clock_nanosleep to absolute deadlines, no Python), compiled with
  `cc` when the machine has one.
No loop can be more punctual than these. On the shared 2-core VM they miss periods too: its
vCPUs are stalled for tens of milliseconds at a time (seen with SCHED_FIFO as well), which no
scheduling inside the guest can hide.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from exo_pantoe_control.hardware.loop import DeadlineLoop, LoopThread


def empty_loop(duration: float, priority: int, spin_ns: int, period_ns: int) -> dict[str, float]:
    """LoopStats.summary() of `duration` s of an empty DeadlineLoop at `period_ns`."""
    loop = DeadlineLoop(period_ns, lambda slot, deadline: None, spin_ns=spin_ns)
    thread = LoopThread(loop, priority=priority, warn=print, name="empty_loop")
    thread.start()
    time.sleep(duration)
    thread.stop()
    if thread.error is not None:
        raise thread.error
    return loop.stats.summary()


def c_probe(duration: float, priority: int, period_ns: int) -> dict[str, float] | None:
    """fraction_on_time and period-error p99/max [ms] of stall_probe.c; None without `cc`."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        print("stall_probe: no C compiler on PATH, its baseline is left out")
        return None
    src = Path(__file__).with_name("stall_probe.c")
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "stall_probe"
        subprocess.run([cc, "-O2", "-o", str(exe), str(src)], check=True)
        out = subprocess.run(
            [str(exe), f"{duration:g}", str(priority), str(period_ns // 1000)],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.split()
    periods, on_time, p99_ns, max_ns = (int(v) for v in out)
    nan = float("nan")
    return {
        "achieved_rate_hz": nan,
        "period_error_p50_ms": nan,
        "period_error_p99_ms": p99_ns * 1e-6,
        "period_error_max_ms": max_ns * 1e-6,
        "overruns": nan,
        "skipped_ticks": nan,
        "fraction_on_time": on_time / periods,
    }
