"""Where fast mode's time goes (issue 7): the per-tick cost of its parts, measured in-process.

Fast mode is the HAL core (plant, wearer, sensors, safety) + detector + controllers + packing
+ the bag, one tick after another. Timing the first part alone, then everything but the bag,
bounds the real-time factor any faster recording could reach with the same Python objects.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

from exo_pantoe_control.common import topics
from exo_pantoe_control.hardware.core import HalCommand
from exo_pantoe_control.orchestration import fast
from exo_pantoe_control.orchestration import scenario as scen
from exo_pantoe_control.orchestration.compose import compose
from exo_pantoe_control.orchestration.run import fixed_parameters

TICKS = 5000
TICK_S = 1e-3  # the HAL's default 1 kHz


class _Discard:
    """A bag topic that keeps nothing (the packing still happens)."""

    count = 0

    def write_bytes(self, data: bytes, log_ns: int) -> None:
        self.count += 1


def _composed() -> Any:
    s = scen.load("active_toe").with_overrides(clock="lockstep")
    with tempfile.TemporaryDirectory() as tmp:
        fixed = fixed_parameters(s, Path(tmp) / "bag")
    return compose({n: scen.node_parameters(s, n, fixed.get(n, {})) for n in s.nodes})


def hal_core_us_per_tick(ticks: int = TICKS) -> float:
    """HAL core alone: sample, then step with zero current for every expected joint."""
    comp = _composed()
    core = comp.core
    core.activate()
    try:
        start = time.perf_counter()
        for _ in range(ticks):
            samples = core.sample()
            zero = {j: HalCommand(fast.MODE_CURRENT, 0.0, samples.tick) for j in comp.controllers}
            core.step(zero)
        return (time.perf_counter() - start) / ticks * 1e6
    finally:
        core.deactivate()
        core.close()


def closed_loop_us_per_tick(ticks: int = TICKS) -> float:
    """Everything fast mode does per tick except handing the bytes to the bag writer."""
    comp = _composed()
    core = comp.core
    names = list(fast.TYPES)
    names += [topics.MOTOR_COMMAND[j] for j in comp.controllers]
    names += [topics.CONTROLLER_STATE[j] for j in comp.controllers]
    out: dict[str, Any] = {t: _Discard() for t in names}
    core.activate()
    try:
        start = time.perf_counter()
        for _ in range(ticks):
            samples = core.sample()
            core.step(fast._tick(comp, samples, out))
        return (time.perf_counter() - start) / ticks * 1e6
    finally:
        core.deactivate()
        core.close()


def main() -> dict[str, float]:
    core_us = hal_core_us_per_tick()
    loop_us = closed_loop_us_per_tick()
    print(f"fast mode's parts, {TICKS} ticks of the active_toe scenario each:")
    print(
        f"   HAL core alone (plant, wearer, sensors, safety): {core_us:6.1f} us/tick "
        f"-> at most {TICK_S * 1e6 / core_us:4.1f}x real time"
    )
    print(
        f"   + detector, controllers, packing (no bag):       {loop_us:6.1f} us/tick "
        f"-> at most {TICK_S * 1e6 / loop_us:4.1f}x real time"
    )
    print(f"   fast mode's 20x goal: {TICK_S * 1e6 / 20:.0f} us/tick for all of it, bag included")
    return {"fast_hal_core_us_per_tick": core_us, "fast_closed_loop_us_per_tick": loop_us}


if __name__ == "__main__":
    main()
