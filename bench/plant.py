"""SEA plant cost and energy closure (issue 3).

Figures, each beside a baseline measured in this run:
* plant step, both joints, one 1 ms tick with the wearer's impedance load and the substep
  count the sim backend chooses [us]; goal <= 50 us, stretch <= 20 us. Baselines: a Python
  loop calling a no-op of the same arity twice per tick, and two small numpy calls per tick
  (what a numpy-vector plant would pay in call overhead alone). Beside it, the compiled
  kernel alone (`sea_kernel.advance` called as the plant calls it: numba's dispatch of its
  arguments and the physics), against the whole step.
* the HAL's `derive` through the device description, per joint [us]; goal <= 5 us.
* the whole `sim` backend (wearer + both plants + sensors + ground truth), write + read [us].
* energy closure over one stride with assist currents: worst per-tick |residual| / sum of the
  terms' magnitudes; goal <= 0.5 %.
Timing is the best of 40 short chunks (the machine is shared); run `python bench/plant.py`.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT, ROOT / "src" / "exo_pantoe_control", ROOT / "src" / "exo_pantoe_sim"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

import numpy as np  # noqa: E402

from exo_pantoe_control.device import DEVICE  # noqa: E402
from exo_pantoe_control.hardware.backend import JointCommand  # noqa: E402
from exo_pantoe_sim import sea_kernel  # noqa: E402
from exo_pantoe_sim.backend import SimBackend  # noqa: E402
from exo_pantoe_sim.sea import JointLoad  # noqa: E402

TICKS = 500  # per timed chunk: short, so that the best chunk escaped the other agents
REPEATS = 40
DT = 1e-3


def _best(fn: Callable[[], None], ticks: int = TICKS) -> float:
    """Best per-tick cost over REPEATS runs of `fn` (which runs `ticks` ticks) [us]."""
    best = math.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        fn()
        best = min(best, (time.perf_counter() - start) / ticks * 1e6)
    return best


def plant_cost() -> tuple[float, dict[str, int]]:
    backend = SimBackend()
    backend.configure({"seed": 1})
    ankle, toe = backend.plant("ankle"), backend.plant("toe")
    load_a = JointLoad(400.0, 3.0, ankle.joint_angle, 0.0, 0.0)
    load_t = JointLoad(20.0, 0.1, toe.joint_angle, 0.0, 0.0)

    def run() -> None:
        step_a, step_t = ankle.step, toe.step
        for n in range(TICKS):
            c = 0.5 if n & 64 else -0.5
            step_a(c, DT, load_a)
            step_t(c, DT, load_t)

    return _best(run), {"ankle": ankle.substeps, "toe": toe.substeps}


def kernel_cost() -> float:
    """sea_kernel.advance twice per tick with each plant's own arguments (its state held: the
    step's cost does not depend on it; two force evaluations per substep, always)."""
    backend = SimBackend()
    backend.configure({"seed": 1})
    calls = []
    for name, load in (("ankle", JointLoad(400.0, 3.0)), ("toe", JointLoad(20.0, 0.1))):
        p = backend.plant(name)
        calls.append(p.kernel_arguments(0.5, DT, load._replace(angle_ref=p.joint_angle)))
    advance = sea_kernel.advance
    a, t = calls

    def run() -> None:
        for _ in range(TICKS):
            advance(*a)
            advance(*t)

    return _best(run)


def noop_cost() -> float:
    def noop(current: float, dt: float, load: JointLoad) -> None:
        return None

    load = JointLoad()

    def run() -> None:
        for n in range(TICKS):
            c = 0.5 if n & 64 else -0.5
            noop(c, DT, load)
            noop(c, DT, load)

    return _best(run)


def numpy_cost() -> float:
    a = np.eye(2)
    v = np.ones(2)

    def run() -> None:
        for _ in range(TICKS):
            a.dot(v)
            a.dot(v)

    return _best(run)


def derive_cost() -> float:
    ankle = DEVICE.ankle

    def run() -> None:
        derive = ankle.derive
        for n in range(TICKS):
            derive(1.0 + 1e-4 * n, 3.0, 0.002, 0.01)

    return _best(run)


def backend_cost() -> float:
    backend = SimBackend()
    backend.configure({"seed": 1})
    cmds = {"ankle": JointCommand(-1.0), "toe": JointCommand(0.2)}

    def run() -> None:
        write, read = backend.write, backend.read
        for _ in range(TICKS):
            write(cmds, DT)
            read()

    return _best(run)


def energy_closure() -> float:
    backend = SimBackend()
    backend.configure({"seed": 7})
    ticks = int(backend.wearer.stride_duration(0) / DT)
    worst = 0.0
    for n in range(ticks):
        a = -3.0 * math.sin(math.pi * n / ticks) ** 2
        t = -1.0 if 0.5 < n / ticks < 0.62 else 0.2
        backend.write({"ankle": JointCommand(a), "toe": JointCommand(t)}, DT)
        for plant in backend.plants.values():
            e = plant.last_energy
            if e.magnitude > 0.0:
                worst = max(worst, abs(e.residual) / e.magnitude)
    return worst


def main() -> dict[str, float]:
    plant, substeps = plant_cost()
    kernel = kernel_cost()
    noop = noop_cost()
    numpy_calls = numpy_cost()
    derive = derive_cost()
    backend = backend_cost()
    closure = energy_closure()
    rows = [
        ("plant step, both joints [us/tick]", plant, noop, "2 no-op calls", plant <= 50.0),
        ("  stretch goal 20 us; vs numpy", plant, numpy_calls, "2 numpy dot", plant <= 20.0),
        ("  the compiled kernel alone [us/tick]", kernel, plant, "plant step", None),
        ("device derive, one joint [us]", derive, noop / 2, "1 no-op call", derive <= 5.0),
        ("sim backend write+read [us/tick]", backend, plant, "plant step", None),
        ("energy closure, worst tick [%]", 100 * closure, 0.5, "goal 0.5 %", closure <= 0.005),
    ]
    print(f"substeps per 1 ms tick: {substeps}")
    print(f"{'figure':36s} {'value':>9s} {'baseline':>9s} {'ratio':>7s}  baseline is / goal")
    for label, value, base, base_name, met in rows:
        verdict = "" if met is None else ("goal met" if met else "goal NOT met")
        ratio = value / base if base > 0 else math.inf
        print(f"{label:36s} {value:9.3g} {base:9.3g} {ratio:7.3g}  {base_name}; {verdict}")
    print("goals: plant <= 50 us (stretch 20 us), derive <= 5 us, closure <= 0.5 %")
    return {
        "plant_step_us": plant,
        "plant_kernel_us": kernel,
        "noop_baseline_us": noop,
        "numpy_baseline_us": numpy_calls,
        "derive_us": derive,
        "backend_tick_us": backend,
        "energy_closure_worst": closure,
    }


if __name__ == "__main__":
    main()
