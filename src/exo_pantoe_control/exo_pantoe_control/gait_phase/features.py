"""Signal features the state machine reads: comparators, low-pass filters, a stuck-sensor watch.

Each takes the sample time explicitly (no clock is ever read), so the same object gives the
same answers live, in lockstep and over a recording.
"""

from __future__ import annotations

import math


class Comparator:
    """Hysteresis comparator with a confirmation time.

    Goes high when x > on for `confirm` seconds and low when x < off for `confirm` seconds;
    `since` is the time of the first sample of the crossing that flipped it (the time an event
    is attributed to), so confirmation adds detection latency but no timestamp error.
    `onset` (rising edges only) extrapolates the rise back to zero load through the last sample
    below `off` and the first above `on`: a threshold above the noise is crossed a few ms after
    the load really starts, more so for slow loading, and the ramp between the two levels
    tells how much earlier it began.
    """

    MAX_BACKDATE = 0.05  # [s] never attribute an onset further back than this

    def __init__(self, on: float, off: float, confirm: float) -> None:
        self.on = on
        self.off = off
        self.confirm = confirm
        self.state = False
        self.since = -math.inf
        self.onset = -math.inf
        self._pending: float | None = None
        self._quiet = -math.inf  # last sample below `off` while low

    def update(self, t: float, x: float) -> bool:
        """True when the state flipped at this sample."""
        if not self.state and x < self.off:
            self._quiet = t
        crossing = (x < self.off) if self.state else (x > self.on)
        if not crossing:
            self._pending = None
            return False
        if self._pending is None:
            self._pending = t
        if t - self._pending >= self.confirm:
            self.state = not self.state
            self.since = self._pending
            self._pending = None
            if self.state:
                rise = self.since - self._quiet
                back = self.off * rise / (self.on - self.off) if self.off > 0 else 0.0
                self.onset = max(self._quiet - back, self.since - self.MAX_BACKDATE)
            return True
        return False

    def reset(self, state: bool, t: float) -> None:
        self.state = state
        self.since = t
        self.onset = t
        self._pending = None
        self._quiet = -math.inf


class LowPass:
    """First-order low-pass over irregular samples; `delay` is its low-frequency group delay."""

    def __init__(self, cutoff_hz: float) -> None:
        self.tau = 1.0 / (2.0 * math.pi * cutoff_hz)
        self.value = math.nan
        self._t = math.nan

    @property
    def delay(self) -> float:
        return self.tau

    def update(self, t: float, x: float) -> float:
        if math.isnan(self.value):
            self.value = x
        else:
            a = 1.0 - math.exp(-(t - self._t) / self.tau)
            self.value += a * (x - self.value)
        self._t = t
        return self.value

    def reset(self) -> None:
        self.value = math.nan
        self._t = math.nan


class RateEstimator:
    """Filtered value and rate of change (rate = derivative of the filtered value, filtered)."""

    def __init__(self, cutoff_hz: float) -> None:
        self._value = LowPass(cutoff_hz)
        self._rate = LowPass(cutoff_hz)
        self._last = math.nan
        self._t = math.nan
        self.rate = 0.0

    @property
    def value(self) -> float:
        return self._value.value

    @property
    def delay(self) -> float:
        return self._value.delay

    def update(self, t: float, x: float) -> None:
        v = self._value.update(t, x)
        if not math.isnan(self._last) and t > self._t:
            self.rate = self._rate.update(t, (v - self._last) / (t - self._t))
        self._last = v
        self._t = t

    def reset(self) -> None:
        self._value.reset()
        self._rate.reset()
        self._last = math.nan
        self._t = math.nan
        self.rate = 0.0


class StuckWatch:
    """Flags a channel whose reading has not changed (within `tolerance`) for `stuck_time`.

    Forces are only watched while above `floor` (an unloaded FSR legitimately reads a constant
    zero all through swing); pass floor=-inf to watch a channel at any value (an angle).
    """

    def __init__(self, stuck_time: float, tolerance: float, floor: float) -> None:
        self.stuck_time = stuck_time
        self.tolerance = tolerance
        self.floor = floor
        self._ref = math.nan
        self._ref_t = math.nan

    def update(self, t: float, x: float) -> bool:
        """True while the channel counts as stuck."""
        if math.isnan(self._ref) or abs(x - self._ref) > self.tolerance or x <= self.floor:
            self._ref = x
            self._ref_t = t
            return False
        return t - self._ref_t >= self.stuck_time

    def reset(self) -> None:
        self._ref = math.nan
        self._ref_t = math.nan
