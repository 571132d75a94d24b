"""The realtime HAL's absolute-deadline loop and its timing statistics (no rclpy).

    next += period; sleep until just before next; spin to next; run the tick.
    On overrun (woken more than a period late) skip ahead to the newest slot and count it.

An rclpy timer cannot hold 1 kHz here (ENVIRONMENT.md: ~920 Hz, 5 % of periods over 1.5 ms);
sleeping to `spin_ns` before the deadline and spinning the rest absorbs the sleep's wake-up jitter.
Clock and sleep are injectable so the logic is testable without real time.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

ON_TIME_NS = 500_000  # a period is on time when its error is under 0.5 ms (and no slot skipped)


def percentile(values: Iterable[float], q: float) -> float:
    """Nearest-rank percentile (q in 0..100); NaN for no values."""
    data = sorted(values)
    if not data:
        return float("nan")
    k = min(len(data) - 1, max(0, round(q / 100.0 * (len(data) - 1))))
    return float(data[k])


@dataclass
class LoopStats:
    """Per-iteration timing of a periodic loop, kept for the last `window` periods."""

    period_ns: int
    window: int = 60_000
    iterations: int = 0
    overruns: int = 0  # times the loop woke a period or more late and skipped ahead
    skipped_slots: int = 0  # slots (ticks) that never ran
    started_ns: int | None = None
    last_ns: int | None = None
    errors_ns: deque[int] = field(default_factory=deque)  # |interval - period| per period
    on_time: deque[bool] = field(default_factory=deque)

    def record(self, now_ns: int, slots: int = 1) -> None:
        """An iteration started at `now_ns`, `slots` slots after the previous one."""
        if self.started_ns is None:
            self.started_ns = now_ns
        elif self.last_ns is not None:
            error = abs(now_ns - self.last_ns - self.period_ns)
            self._push(self.errors_ns, error)
            self._push(self.on_time, slots == 1 and error < ON_TIME_NS)
            for _ in range(slots - 1):
                self._push(self.on_time, False)
        self.last_ns = now_ns
        self.iterations += 1

    def _push(self, buf: deque[Any], value: object) -> None:
        buf.append(value)
        if len(buf) > self.window:
            buf.popleft()

    def summary(self) -> dict[str, float]:
        elapsed = (
            (self.last_ns - self.started_ns) * 1e-9
            if self.last_ns is not None and self.started_ns is not None
            else 0.0
        )
        rate = (self.iterations - 1) / elapsed if elapsed > 0 else float("nan")
        on = list(self.on_time)
        return {
            "achieved_rate_hz": rate,
            "period_error_p50_ms": percentile(self.errors_ns, 50) * 1e-6,
            "period_error_p99_ms": percentile(self.errors_ns, 99) * 1e-6,
            "period_error_max_ms": (max(self.errors_ns) * 1e-6) if self.errors_ns else float("nan"),
            "overruns": float(self.overruns),
            "skipped_ticks": float(self.skipped_slots),
            "fraction_on_time": (sum(on) / len(on)) if on else float("nan"),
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
                if remaining > 0:
                    self.sleep(remaining * 1e-9)
                while self.clock() < deadline:
                    pass
            self.stats.record(self.clock(), slot - prev_slot if prev_slot >= 0 else 1)
            self.body(slot, deadline)
            prev_slot = slot
            slot += 1
            deadline += period
