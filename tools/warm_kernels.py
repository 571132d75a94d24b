"""Compile the numba kernels into their on-disk cache (`make build` runs this).

A cold compile of the SEA's step takes seconds (docs/dependencies.md); without this the first
node or test to step a plant after an edit pays it, inside whatever timeout it runs under. One
write of each joint's plant, free and external-joint, compiles the exact signature SeaPlant
calls; with a warm cache this only loads it. Prints what it did and how long it took.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT / "src" / "exo_pantoe_control", ROOT / "src" / "exo_pantoe_sim"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))


def main() -> int:
    t0 = time.perf_counter()
    from exo_pantoe_control.device import DEVICE
    from exo_pantoe_sim.sea import PlantOptions, SeaPlant

    t1 = time.perf_counter()
    for name in ("ankle", "toe"):
        free = SeaPlant(DEVICE.joint(name), PlantOptions(limb_inertia=1e-3))
        free.step(0.5, 1e-3)
        free.step(None, 1e-3)
        ext = SeaPlant(DEVICE.joint(name), PlantOptions(limb_inertia=0.0, external_joint=True))
        ext.step_external(0.5, 1e-3, 0.0, 0.0, ext.device_torque())
    t2 = time.perf_counter()
    print(f"warm_kernels: imports {t1 - t0:.2f} s, SEA kernel compiled or loaded {t2 - t1:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
