"""Message rate from receive times (as `ros2 topic hz` reports it); pure (no rclpy, no clock)."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass


@dataclass(frozen=True)
class RateStats:
    rate_hz: float  # 1 / mean period
    mean_period: float  # [s]
    min_period: float  # [s]
    max_period: float  # [s]
    std_period: float  # [s], population standard deviation
    window: int  # number of periods the figures are computed from

    def format(self) -> str:
        return (
            f"average rate: {self.rate_hz:.3f} Hz\n"
            f"\tmin: {self.min_period:.6f}s max: {self.max_period:.6f}s "
            f"std dev: {self.std_period:.6f}s window: {self.window}"
        )


class RateWindow:
    """Keeps the last `window` periods between receive times passed in by the caller."""

    def __init__(self, window: int = 10000) -> None:
        if window < 1:
            raise ValueError(f"window: must be >= 1 periods, got {window}")
        self._periods: deque[float] = deque(maxlen=window)
        self._last: float | None = None
        self.received = 0

    def add(self, t: float) -> None:
        """Record one message received at time `t` [s] (monotonic)."""
        if self._last is not None:
            self._periods.append(t - self._last)
        self._last = t
        self.received += 1

    def stats(self) -> RateStats | None:
        """None until two messages have arrived."""
        n = len(self._periods)
        if n == 0:
            return None
        mean = math.fsum(self._periods) / n
        var = math.fsum((p - mean) ** 2 for p in self._periods) / n
        return RateStats(
            rate_hz=1.0 / mean if mean > 0 else math.inf,
            mean_period=mean,
            min_period=min(self._periods),
            max_period=max(self._periods),
            std_period=math.sqrt(var),
            window=n,
        )
