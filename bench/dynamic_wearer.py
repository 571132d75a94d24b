"""Cost of the sim backend with the dynamic wearer (issue 14), beside its baselines.

Figures, each beside a baseline measured in this run:
* the dynamic backend's write() + read() per 1 ms tick [us] (both SEA plants, all substeps,
  the wearer's and the guide's control, contact sensing, events, centre of pressure, the
  joint and foot sensors, the ground truth), best of REPEATS chunks of TICKS ticks from the
  same saved start; goal <= 50 us (stretch 35 us);
* the prescribed backend's write() + read() on the same machine, and the ratio;
* a bare mj_step of the same body model from the same start, and the ratio;
* where the dynamic tick's time goes: the best chunk again with a timer around each part
  (SEA plants, mj_step, energy book, the rest of the body's tick, events, ground truth,
  sensors + feedback, the write's own glue; the SEA's and the book's compiled kernels apart
  from the Python around them), each part's own time with its timed sub-parts taken out, and
  the timers' own cost measured and printed beside them;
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
from exo_pantoe_sim import sea_kernel  # noqa: E402
from exo_pantoe_sim.backend import SimBackend  # noqa: E402
from exo_pantoe_sim.body import energy_kernel  # noqa: E402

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


def _backend(wearer: str) -> Callable[[], None]:
    b = SimBackend()
    b.configure({"seed": 1, "wearer": wearer})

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
        b.write(COMMANDS, DT)
        ctrl[i], qfrc[i] = d.ctrl, d.qfrc_applied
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


class _TimedMujoco:
    """The mujoco module as BodySim.tick sees it (`sim.mj`), with mj_step timed."""

    def __init__(self, mj: Any, timers: _Timers) -> None:
        self._mj = mj
        self.mj_step = timers.timed(mj.mj_step, "mj_step")

    def __getattr__(self, name: str) -> Any:
        return getattr(self._mj, name)


# part -> its timed sub-parts (taken out of its own time)
_NESTED = {
    "write": ("tick", "events", "sample"),
    "tick": ("sea", "book", "mj_step"),
    "sea": ("sea_kernel",),
    "book": ("book_kernel",),
    "sample": ("ground_truth",),
}
_PART_NAMES = {
    "sea_kernel": "SEA kernel (sea_kernel.advance, compiled; both joints)",
    "sea": "SEA plants, the Python around it (device torque, checks, books)",
    "mj_step": "MuJoCo mj_step",
    "book_kernel": "energy book kernel (energy_kernel.book, compiled)",
    "book": "energy book, the Python around it (before / after each mj_step)",
    "tick": "body tick, the rest (controls, balance, run checks)",
    "events": "ground-truth events (contact thresholds)",
    "ground_truth": "ground truth (GroundTruth's 64 fields)",
    "sample": "joint and foot sensors, Feedback",
    "write": "write() glue (currents, tick loop, time)",
}


def _split() -> tuple[dict[str, float], float, int]:
    """Each part's own time [us/tick] in the best of REPEATS timed chunks, the timers' own
    cost [us/tick] (measured on a no-op), and the timed calls per tick."""
    best: tuple[float, dict[str, float], int] = (float("inf"), {}, 0)
    for _ in range(REPEATS):
        b = SimBackend()
        b.configure({"seed": 1, "wearer": "dynamic"})
        dyn, timers = b.dynamic, _Timers()
        timers.wrap(dyn.coupling, "before_substep", "sea")
        timers.wrap(dyn.coupling, "after_substep", "sea")
        timers.wrap(dyn.book, "before_step", "book")
        timers.wrap(dyn.book, "after_step", "book")
        dyn.sim.mj = _TimedMujoco(dyn.sim.mj, timers)
        timers.wrap(dyn.sim, "tick", "tick")
        timers.wrap(dyn, "_mark", "events")
        timers.wrap(dyn, "ground_truth", "ground_truth")
        timers.wrap(b, "_sample", "sample")
        write = timers.timed(b.write, "write")
        # the kernels are called through their modules: timed there, put back after the chunk
        kernels = ((sea_kernel, "advance", "sea_kernel"), (energy_kernel, "book", "book_kernel"))
        saved = [getattr(module, name) for module, name, _ in kernels]
        for module, name, part in kernels:
            timers.wrap(module, name, part)
        try:
            t0 = time.perf_counter()
            for _ in range(TICKS):
                write(COMMANDS, DT)
                b.read()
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
    dynamic = _best(lambda: _backend("dynamic"))
    prescribed = _best(lambda: _backend("prescribed"))
    bare = _best(_bare)
    verdict = "met" if dynamic <= GOAL_US else "NOT met"
    print(
        f"dynamic wearer write+read: {dynamic:.1f} us/tick (goal <= {GOAL_US:.0f}: {verdict}; "
        f"stretch {STRETCH_US:.0f})"
    )
    print(
        f"prescribed wearer write+read: {prescribed:.1f} us/tick (ratio {dynamic / prescribed:.2f})"
    )
    print(f"bare mj_step of the body: {bare:.1f} us (ratio {dynamic / bare:.2f})")
    own, overhead, calls = _split()
    print(f"dynamic tick by part [us/tick] (best timed chunk; {calls} timed calls per tick):")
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
