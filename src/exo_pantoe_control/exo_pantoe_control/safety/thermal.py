"""First-order winding-temperature model and the current derating it implies (the I2t limit).

C dT/dt = I^2 R - (T - T_amb) / R_th, tau = R_th C. One thermal node lumps the winding and the
housing with the sum of the datasheet's two thermal resistances and the winding's (short) time
constant: it heats faster than the real two-node motor, so it errs on the safe side.
Stepped exactly (exponential), so a large dt cannot overshoot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .limits import JointSafetyLimits


@dataclass
class ThermalModel:
    limits: JointSafetyLimits
    temperature: float = field(default=math.nan)  # [K]; starts at ambient
    # exp(-dt / tau) for the last (dt, tau) asked for: the HAL asks for the same dt every tick,
    # twice (update and current_limit).
    _decay_key: tuple[float, float] = field(
        default=(math.nan, math.nan), init=False, repr=False, compare=False
    )
    _decay: float = field(default=math.nan, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not math.isfinite(self.temperature):
            self.temperature = self.limits.ambient_temperature

    def _decay_over(self, dt: float) -> float:
        """exp(-dt / thermal_time_constant), remembered for the last dt."""
        tau = self.limits.thermal_time_constant
        key = self._decay_key
        if dt != key[0] or tau != key[1]:
            self._decay = math.exp(-dt / tau)
            self._decay_key = (dt, tau)
        return self._decay

    def update(self, current: float, dt: float) -> float:
        """Advance by dt [s] carrying `current` [A]; returns the new temperature [K]."""
        lim = self.limits
        if dt <= 0.0 or not math.isfinite(current):
            return self.temperature
        steady = lim.ambient_temperature + current * current * (
            lim.winding_resistance * lim.thermal_resistance
        )
        decay = self._decay_over(dt)
        self.temperature = steady + (self.temperature - steady) * decay
        return self.temperature

    def current_limit(self, temperature: float | None = None, dt: float = 0.0) -> float:
        """Peak current while cool, derated linearly to the continuous current at the maximum
        temperature: there the steady state of the model is exactly the maximum, so holding
        the derated limit never heats the winding past it. With dt > 0 the limit is also capped
        so that one step of dt at it cannot cross the maximum (matters only for dt ~ tau)."""
        lim = self.limits
        t = self.temperature if temperature is None else temperature
        cont = min(lim.continuous_current, lim.peak_current)
        if not math.isfinite(t) or t >= lim.max_winding_temperature:
            return cont
        if t <= lim.derate_temperature:
            derated = lim.peak_current
        else:
            frac = (t - lim.derate_temperature) / (
                lim.max_winding_temperature - lim.derate_temperature
            )
            derated = lim.peak_current + frac * (cont - lim.peak_current)
        if dt > 0.0:
            decay = self._decay_over(dt)
            steady_max = (lim.max_winding_temperature - t * decay) / (1.0 - decay)
            rise = max(0.0, steady_max - lim.ambient_temperature)
            per_amp2 = lim.winding_resistance * lim.thermal_resistance
            derated = min(derated, math.sqrt(rise / per_amp2))
        return derated
