"""Cost of the sim backend with the dynamic wearer (issue 14), beside its baselines.

Figures, each beside a baseline measured in this run, best of REPEATS chunks of TICKS 1 ms
ticks from the same saved start:
* the dynamic backend's write() per tick [us] (both SEA plants, all substeps, the wearer's and
  the guide's control, contact sensing and events): the issue's figure, goal <= 50 us
  (stretch 35 us); and its write() + read() (read() samples the joint and foot sensors and
  the ground truth: ros2_control's read -> update -> write, one read per tick);
* the same write() with the Python tick (`compiled_tick = False`: the same kernels with
  Python between them, body/coupled_tick.py), and the ratio;
* the prescribed backend's write() and write() + read(), and the ratios;
* a bare mj_step of the same body model from the same start, and the ratio;
* where the dynamic tick's time goes: the best chunk of write() + read() again with a timer
  around each part (the two compiled calls, mj_step, the book's arguments, the rest of the
  tick, the write's glue, the plants' state taken back, ground truth, sensors + feedback),
  each part's own time with its timed sub-parts taken out, and the timers' own cost
  measured and printed beside them;
* fast mode's real-time factor with each wearer (passive_toe, 2 strides).
Run `python bench/dynamic_wearer.py`.
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT, ROOT / "src" / "exo_pantoe_control", ROOT / "src" / "exo_pantoe_sim"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

from exo_pantoe_control.hardware.backend import JointCommand  # noqa: E402
from exo_pantoe_sim.backend import SimBackend  # noqa: E402
from exo_pantoe_sim.body import coupled_tick  # noqa: E402

TICKS = 500
REPEATS = 40
DT = 1e-3
GOAL_US, STRETCH_US = 50.0, 35.0
COMMANDS = {"ankle": JointCommand(0.2), "toe": JointCommand(0.1)}


def _best(make: Callable[[], Callable[[], None]]) -> float:
    """Best per-tick time [us] over REPEATS chunks, each on a fresh object from `make`."""
    best = float("inf")
    for _ in range(REPEATS):
        step = make()
        t0 = time.perf_counter()
        for _ in range(TICKS):
            step()
        best = min(best, (time.perf_counter() - t0) / TICKS)
    return best * 1e6


def _backend(wearer: str, read: bool, compiled: bool = True) -> Callable[[], None]:
    b = SimBackend()
    b.configure({"seed": 1, "wearer": wearer})
    if b.dynamic is not None:
        b.dynamic.compiled_tick = compiled
    if not read:
        return lambda: b.write(COMMANDS, DT)

    def step() -> None:
        b.write(COMMANDS, DT)
        b.read()

    return step


def _bare() -> Callable[[], None]:
    """mj_step alone, replaying the ctrl and qfrc_applied a dynamic run wrote, from its start
    (restored with mj_setState): the same trajectory and contacts, none of the Python."""
    import mujoco
    import numpy as np

    b = SimBackend()
    b.configure({"seed": 1, "wearer": "dynamic"})
    sim = b.dynamic.sim
    m, d = sim.model, sim.data
    start = sim.get_state()
    ctrl, qfrc = np.empty((TICKS, m.nu)), np.empty((TICKS, m.nv))
    for i in range(TICKS):
        # the SEA torques of a tick are in qfrc_applied before its write (the last one's end
        # put them there), its controls after
        qfrc[i] = d.qfrc_applied
        b.write(COMMANDS, DT)
        ctrl[i] = d.ctrl
    sim.set_state(start)
    rows = iter(range(TICKS))

    def step() -> None:
        i = next(rows)
        d.ctrl[:] = ctrl[i]
        d.qfrc_applied[:] = qfrc[i]
        mujoco.mj_step(m, d)

    return step


class _Timers:
    """Inclusive wall time per part, summed over a chunk: each timed callable is replaced, on
    its instance, by one that adds its duration to `spent[part]`."""

    def __init__(self) -> None:
        self.spent: dict[str, float] = defaultdict(float)
        self.calls = 0

    def timed(self, f: Callable[..., Any], part: str) -> Callable[..., Any]:
        spent, clock = self.spent, time.perf_counter

        def run(*args: Any) -> Any:
            t0 = clock()
            try:
                return f(*args)
            finally:
                spent[part] += clock() - t0
                self.calls += 1

        return run

    def wrap(self, obj: Any, name: str, part: str) -> None:
        setattr(obj, name, self.timed(getattr(obj, name), part))


# part -> its timed sub-parts (taken out of its own time)
_NESTED = {
    "write": ("tick",),
    "tick": ("before", "mj_step", "after", "book_args"),
    "read": ("sample",),
    "sample": ("ground_truth", "take_back"),
}
_PART_NAMES = {
    "before": "compiled call before mj_step (coupled_tick.before; first tick only)",
    "mj_step": "MuJoCo mj_step",
    "after": "compiled call after mj_step (coupled_tick.after: book, SEAs, checks, events, "
    "the next tick's controls)",
    "book_args": "energy book's per-step arguments (EnergyBook.step_rows: MuJoCo's row counts)",
    "tick": "the tick's own Python (DynamicWearer._tick)",
    "write": "write() glue (currents, tick loop, time)",
    "take_back": "the SEA plants' state taken back (on read)",
    "ground_truth": "ground truth (truth_kernel.fill, compiled, and GroundTruth's 64 fields)",
    "sample": "joint and foot sensors, Feedback",
    "read": "read() glue",
}


def _split() -> tuple[dict[str, float], float, int]:
    """Each part's own time [us/tick] in the best of REPEATS timed chunks, the timers' own
    cost [us/tick] (measured on a no-op), and the timed calls per tick."""
    best: tuple[float, dict[str, float], int] = (float("inf"), {}, 0)
    for _ in range(REPEATS):
        b = SimBackend()
        b.configure({"seed": 1, "wearer": "dynamic"})
        dyn, timers = b.dynamic, _Timers()
        timers.wrap(dyn, "_mj_step", "mj_step")
        timers.wrap(dyn.book, "step_rows", "book_args")
        timers.wrap(dyn, "_tick", "tick")
        timers.wrap(dyn.coupling, "take_back", "take_back")
        timers.wrap(dyn, "ground_truth", "ground_truth")
        timers.wrap(b, "_sample", "sample")
        write = timers.timed(b.write, "write")
        read = timers.timed(b.read, "read")
        # the compiled calls are looked up in their module: timed there, put back after
        kernels = ((coupled_tick, "before", "before"), (coupled_tick, "after", "after"))
        saved = [getattr(module, name) for module, name, _ in kernels]
        for module, name, part in kernels:
            timers.wrap(module, name, part)
        try:
            t0 = time.perf_counter()
            for _ in range(TICKS):
                write(COMMANDS, DT)
                read()
            total = time.perf_counter() - t0
        finally:
            for (module, name, _), f in zip(kernels, saved, strict=True):
                setattr(module, name, f)
        if total < best[0]:
            best = (total, dict(timers.spent), timers.calls)
    _, spent, calls = best
    own = {p: spent[p] - sum(spent.get(c, 0.0) for c in _NESTED.get(p, ())) for p in spent}
    probe = _Timers()
    noop = probe.timed(lambda: None, "noop")
    t0 = time.perf_counter()
    for _ in range(calls):
        noop()
    overhead = (time.perf_counter() - t0 - sum(probe.spent.values())) / TICKS
    return {p: v / TICKS * 1e6 for p, v in own.items()}, overhead * 1e6, calls // TICKS


def _fast_rtf(wearer: str) -> tuple[float, float, str]:
    from exo_pantoe_control.orchestration import scenario as scen
    from exo_pantoe_control.orchestration.fast import run_fast

    s = scen.load("passive_toe").with_overrides(strides=2, seed=1)
    s = s.with_node_parameter("hardware_node", "sim.wearer", wearer)
    with tempfile.TemporaryDirectory() as tmp:
        result = run_fast(s, Path(tmp) / "bag")
    end = result.failure.split(": ", 2)[-1] if result.failure else "walked"
    return result.sim_time / result.wall_time, result.sim_time, end


def main() -> None:
    dynamic = _best(lambda: _backend("dynamic", read=False))
    dynamic_read = _best(lambda: _backend("dynamic", read=True))
    python_tick = _best(lambda: _backend("dynamic", read=False, compiled=False))
    prescribed = _best(lambda: _backend("prescribed", read=False))
    prescribed_read = _best(lambda: _backend("prescribed", read=True))
    bare = _best(_bare)
    verdict = "met" if dynamic <= GOAL_US else "NOT met"
    stretch = "met" if dynamic <= STRETCH_US else "not met"
    print(
        f"dynamic wearer write(): {dynamic:.1f} us/tick (goal <= {GOAL_US:.0f}: {verdict}; "
        f"stretch {STRETCH_US:.0f}: {stretch})"
    )
    print(f"dynamic wearer write() + read(): {dynamic_read:.1f} us/tick")
    print(
        f"dynamic wearer write(), Python tick: {python_tick:.1f} us/tick "
        f"(compiled tick / Python tick {dynamic / python_tick:.2f})"
    )
    print(
        f"prescribed wearer write(): {prescribed:.1f} us/tick (ratio {dynamic / prescribed:.2f}); "
        f"write() + read(): {prescribed_read:.1f} us/tick "
        f"(ratio {dynamic_read / prescribed_read:.2f})"
    )
    print(f"bare mj_step of the body: {bare:.1f} us (write() / mj_step {dynamic / bare:.2f})")
    own, overhead, calls = _split()
    print(
        f"dynamic write() + read() by part [us/tick] (best timed chunk; {calls} timed calls "
        "per tick):"
    )
    for part, name in _PART_NAMES.items():
        print(f"  {own.get(part, 0.0):6.1f}  {name}")
    print(
        f"  {sum(own.values()):6.1f}  timed total (the timers' own cost, about "
        f"{overhead:.1f} us/tick, sits in the parts that call timed ones)"
    )
    for wearer in ("prescribed", "dynamic"):
        rtf, sim, end = _fast_rtf(wearer)
        print(
            f"fast mode, {wearer} wearer: {rtf:.2f}x real time over {sim:.2f} s simulated ({end})"
        )


if __name__ == "__main__":
    main()
