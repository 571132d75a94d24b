"""The command watchdog, on the HAL's clock (sim time in lockstep).

A command is as fresh as the sample it answers: the watchdog is fed with the HAL time of the
answered sample, so a controller that stops answering and one that keeps answering an old
sample both trip it, after `timeout` plus at most one tick.
"""

from __future__ import annotations

import math

# Tolerance on the age comparison so that k ticks of dt compare as exactly k * dt.
_EPS = 1e-9


class Watchdog:
    def __init__(self, timeout: float) -> None:
        if not (math.isfinite(timeout) and timeout > 0.0):
            raise ValueError(f"command_timeout: {timeout!r} is outside the allowed range (0, inf)")
        self.timeout = timeout
        self._last = math.nan  # HAL time of the newest answered sample [s]

    def arm(self, t: float) -> None:
        """Start timing at `t` (activation): the first command is due within the timeout."""
        self._last = t

    def feed(self, answered_time: float) -> None:
        if math.isnan(self._last) or answered_time > self._last:
            self._last = answered_time

    @property
    def newest(self) -> float:
        """HAL time of the newest answered sample (or of arming) [s]; NaN before arming."""
        return self._last

    def age(self, t: float) -> float:
        return math.inf if math.isnan(self._last) else t - self._last

    def expired(self, t: float) -> bool:
        return self.age(t) > self.timeout + _EPS
