"""Compile the numba kernels into their on-disk cache (`make build` runs this).

Each kernel has one explicit signature and is compiled when its module is imported, or loaded
from numba's cache in `__pycache__` beside its source. A cold compile takes seconds
(docs/dependencies.md); without this the first node or test to import a kernel after an edit
pays it, inside whatever timeout it runs under. Prints how long each import took.
"""

from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT / "src" / "exo_pantoe_control", ROOT / "src" / "exo_pantoe_sim"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

KERNELS = (
    "exo_pantoe_sim.sea_kernel",
    "exo_pantoe_sim.body.energy_kernel",
    "exo_pantoe_sim.body.tick_kernel",
    "exo_pantoe_sim.body.events_kernel",
    "exo_pantoe_sim.body.coupled_tick",
    "exo_pantoe_sim.body.truth_kernel",
)


def main() -> int:
    t0 = time.perf_counter()
    import numba  # noqa: F401 - its own import time, apart from the kernels'

    times = [f"numba {time.perf_counter() - t0:.2f} s"]
    for name in KERNELS:
        t = time.perf_counter()
        importlib.import_module(name)
        times.append(f"{name.rsplit('.', 1)[-1]} {time.perf_counter() - t:.2f} s")
    print(f"warm_kernels: imported (compiled or loaded from numba's cache): {', '.join(times)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
