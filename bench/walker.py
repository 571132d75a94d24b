"""Walker analysis cost (issue 8): one fixed point and a 20x20 velocity map.

Baseline: one Poincare-map evaluation (one step of the default segmented walker, integrated at
the analysis tolerance) in the same run; every figure is printed as a multiple of it.
A 20x20 map per foot would take too long to run inside `make bench` on a shared 2-core machine,
so one map row of 5 cells across the whole ratio range is measured (1 process) and the
cost is extrapolated to 400 cells per foot, both feet, spread over 2 processes; the printout
says so. Times are CPU seconds of this process (time.process_time): on a shared machine wall
time mostly measures the other tenants.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT, ROOT / "src" / "exo_pantoe_sim"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

from exo_pantoe_sim.walker import Simulator, WalkerParams, find_gait  # noqa: E402
from exo_pantoe_sim.walker.gait import PoincareMap, default_guess  # noqa: E402
from exo_pantoe_sim.walker.maps import velocity_map  # noqa: E402

GOAL_FIXED_POINT_S = 10.0
GOAL_MAP_MIN = 30.0  # a 20x20 map of both feet on 2 cores
# one map row over the whole ratio range, so cells without a gait (costly Newton failures) count
RATIOS = [0.1, 0.3, 0.5, 0.7, 0.9]


def main() -> dict[str, float]:
    params = WalkerParams()
    sim = Simulator(params)
    pmap = PoincareMap(sim)
    z = default_guess(params)
    t0 = time.process_time()
    reps = 3
    for _ in range(reps):
        pmap(z)
    step_s = (time.process_time() - t0) / reps

    t0 = time.process_time()
    gait = find_gait(params)
    fixed_s = time.process_time() - t0

    t0 = time.process_time()
    cells = velocity_map(
        params,
        [params.foot_length],
        RATIOS,
        processes=1,
        rtol=1e-8,
        progress=False,
    )
    cell_s = (time.process_time() - t0) / len(cells)
    map_min = cell_s * 400 * 2 / 2 / 60.0

    rows = [
        ("Poincare map evaluation (baseline)", step_s, 1.0, "", ""),
        (
            "one fixed point (Newton + eigenvalues)",
            fixed_s,
            fixed_s / step_s,
            f"< {GOAL_FIXED_POINT_S} s",
            "met" if fixed_s < GOAL_FIXED_POINT_S else "not met",
        ),
        ("map cell (measured, 5-cell row)", cell_s, cell_s / step_s, "", ""),
        (
            "20x20 map, both feet, 2 procs [min]",
            map_min,
            map_min * 60 / step_s,
            f"< {GOAL_MAP_MIN} min",
            "met (extrapolated)" if map_min < GOAL_MAP_MIN else "not met (extrapolated)",
        ),
    ]
    print(f"walker bench (segmented default walker, speed {gait.speed:.4f})")
    print(f"{'figure':42s} {'value':>10s} {'x baseline':>11s} {'goal':>12s}  verdict")
    for name, value, ratio, goal, verdict in rows:
        print(f"{name:42s} {value:10.3f} {ratio:11.1f} {goal:>12s}  {verdict}")
    return {
        "poincare_map_s": step_s,
        "fixed_point_s": fixed_s,
        "fixed_point_ratio": fixed_s / step_s,
        "map_cell_s": cell_s,
        "map_20x20_min_extrapolated": map_min,
    }


if __name__ == "__main__":
    main()
