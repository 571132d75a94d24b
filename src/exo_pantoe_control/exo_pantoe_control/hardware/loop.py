"""The realtime HAL's absolute-deadline loop and its timing statistics (no rclpy).

    next += period; sleep until just before next; spin to next; run the tick.
    On overrun (woken more than a period late) skip ahead to the newest slot and count it.

An rclpy timer cannot hold 1 kHz here (ENVIRONMENT.md: ~920 Hz, 5 % of periods over 1.5 ms);
sleeping to `spin_ns` before the deadline and spinning the rest absorbs the sleep's wake-up jitter.
Clock and sleep are injectable so the logic is testable without real time. `sleep` may do
useful work instead of sleeping (the HAL node waits on its command subscriptions there, in the
loop's own thread, so that commands are taken without contending for the GIL); it is called
until the time left before `deadline - spin_ns` is used up.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from exo_pantoe_control.common.sched import policy_of

ON_TIME_NS = 500_000  # a period is on time when its error is under 0.5 ms (and no slot skipped)


def percentile(values: Iterable[float], q: float) -> float:
    """Nearest-rank percentile (q in 0..100); NaN for no values."""
    data = sorted(values)
    if not data:
        return float("nan")
    k = min(len(data) - 1, max(0, round(q / 100.0 * (len(data) - 1))))
    return float(data[k])


class Histogram:
    """Fixed-bin histogram of non-negative durations [ns]: O(1) to add, so the loop and its
    diagnostics never sort (a sort holds the GIL for milliseconds and would itself make the
    loop late). Percentiles are exact to one bin; the maximum is exact."""

    def __init__(self, bin_ns: int = 10_000, bins: int = 2_000) -> None:
        self.bin_ns = bin_ns
        self.counts = [0] * (bins + 1)  # the last bin holds everything beyond
        self.count = 0
        self.max_ns = 0

    def add(self, value_ns: int) -> None:
        k = value_ns // self.bin_ns
        self.counts[k if 0 <= k < len(self.counts) else len(self.counts) - 1] += 1
        self.count += 1
        self.max_ns = max(self.max_ns, value_ns)

    def percentile(self, q: float) -> float:
        """Upper edge of the bin holding the q-th percentile [ns] (capped by the maximum)."""
        if self.count == 0:
            return float("nan")
        rank = q / 100.0 * self.count
        seen = 0
        for k, n in enumerate(self.counts):
            seen += n
            if seen >= rank and n:
                return float(min((k + 1) * self.bin_ns, self.max_ns))
        return float(self.max_ns)


@dataclass
class LoopStats:
    """Timing of a periodic loop since it started."""

    period_ns: int
    iterations: int = 0
    overruns: int = 0  # times the loop woke a period or more late and skipped ahead
    skipped_slots: int = 0  # slots (ticks) that never ran
    started_ns: int | None = None
    last_ns: int | None = None
    periods: int = 0  # slot intervals elapsed (including skipped slots)
    on_time: int = 0  # of those, on time: error < ON_TIME_NS and no slot skipped
    errors: Histogram = field(default_factory=Histogram)  # |interval - period| per period

    def record(self, now_ns: int, slots: int = 1) -> None:
        """An iteration started at `now_ns`, `slots` slots after the previous one."""
        if self.started_ns is None:
            self.started_ns = now_ns
        elif self.last_ns is not None:
            error = abs(now_ns - self.last_ns - self.period_ns)
            self.errors.add(error)
            self.periods += max(1, slots)
            if slots == 1 and error < ON_TIME_NS:
                self.on_time += 1
        self.last_ns = now_ns
        self.iterations += 1

    def summary(self) -> dict[str, float]:
        elapsed = (
            (self.last_ns - self.started_ns) * 1e-9
            if self.last_ns is not None and self.started_ns is not None
            else 0.0
        )
        nan = float("nan")
        return {
            "achieved_rate_hz": (self.iterations - 1) / elapsed if elapsed > 0 else nan,
            "period_error_p50_ms": self.errors.percentile(50) * 1e-6,
            "period_error_p99_ms": self.errors.percentile(99) * 1e-6,
            "period_error_max_ms": self.errors.max_ns * 1e-6 if self.errors.count else nan,
            "overruns": float(self.overruns),
            "skipped_ticks": float(self.skipped_slots),
            "fraction_on_time": self.on_time / self.periods if self.periods else nan,
            "iterations": float(self.iterations),
        }


class DeadlineLoop:
    """Call `body(slot, deadline_ns)` once per period until `stop` is set.

    `slot` counts periods since start (a gap = skipped slots); `deadline_ns` is the slot's
    scheduled time on `clock`.
    """

    def __init__(
        self,
        period_ns: int,
        body: Callable[[int, int], None],
        *,
        clock: Callable[[], int] = time.monotonic_ns,
        sleep: Callable[[float], None] = time.sleep,
        spin_ns: int = 250_000,
    ) -> None:
        if period_ns <= 0:
            raise ValueError(f"period_ns: {period_ns!r} is outside the allowed range (0, inf)")
        self.period_ns = period_ns
        self.body = body
        self.clock = clock
        self.sleep = sleep
        self.spin_ns = spin_ns
        self.stats = LoopStats(period_ns)

    def run(self, stop: threading.Event, start_ns: int | None = None) -> None:
        period = self.period_ns
        deadline = self.clock() if start_ns is None else start_ns
        slot = 0
        prev_slot = -1
        while not stop.is_set():
            now = self.clock()
            late = now - deadline
            if late >= period:
                # Overrun: the slots whose time has fully passed never run (a gap in `tick`).
                skip = late // period
                deadline += skip * period
                slot += skip
                self.stats.overruns += 1
                self.stats.skipped_slots += skip
            else:
                remaining = deadline - now - self.spin_ns
                while remaining > 0:
                    self.sleep(remaining * 1e-9)
                    remaining = deadline - self.clock() - self.spin_ns
                while self.clock() < deadline:
                    pass
            self.stats.record(self.clock(), slot - prev_slot if prev_slot >= 0 else 1)
            self.body(slot, deadline)
            prev_slot = slot
            slot += 1
            deadline += period


class LoopThread:
    """Runs a DeadlineLoop in a thread of its own, optionally at SCHED_FIFO `priority`, and
    keeps the exception that ended it (after calling `on_error` with it)."""

    def __init__(
        self,
        loop: DeadlineLoop,
        *,
        priority: int = 0,
        on_error: Callable[[BaseException], None] | None = None,
        warn: Callable[[str], None] | None = None,
        name: str = "hal_loop",
    ) -> None:
        self.loop = loop
        self.priority = priority
        self.on_error = on_error
        self.warn = warn
        self.error: BaseException | None = None
        self.scheduling = ""  # the loop thread's policy and priority once it runs
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._main, name=name, daemon=True)

    def start(self) -> None:
        # Python hands the GIL over every 5 ms by default: far too coarse for a 1 ms loop.
        sys.setswitchinterval(min(sys.getswitchinterval(), 0.0002))
        self._thread.start()

    def stop(self, timeout: float = 2.0) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=timeout)

    def _main(self) -> None:
        if self.priority > 0:
            try:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(self.priority))
            except OSError as exc:  # PermissionError without CAP_SYS_NICE
                if self.warn is not None:
                    self.warn(f"realtime_priority {self.priority}: not granted ({exc})")
        self.scheduling = policy_of(0)
        try:
            self.loop.run(self._stop)
        except Exception as exc:
            self.error = exc
            if self.on_error is not None:
                self.on_error(exc)
            raise
