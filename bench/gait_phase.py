"""Gait-phase detector accuracy against the simulated wearer's exact events (issue 4).

Walks B2's wearer (exo_pantoe_sim.wearer) for >= 200 strides at 0.6, 1.1 and 1.6 m/s, feeds
its FootSensorModel readings (nominal and 3x noise, offsets calibrated away) and the intended
ankle angle (+0.05 deg noise) at 1 kHz through the detector, for both sensor sets, plus a run
whose speed swings the cadence by +-30 % at 3x noise. Per event type it prints the median and
p95 absolute error of the attributed time (`time`, "stamp") and of the time the detector
recognised the event ("detect", what a controller sees), and missed / false detections
(matching window +-150 ms). Baseline in the same run: the detector's cost per sample beside an
empty loop over the same samples.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT, ROOT / "src" / "exo_pantoe_control", ROOT / "src" / "exo_pantoe_sim"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

from exo_pantoe_control.gait_phase.detector import (  # noqa: E402
    DetectedEvent,
    DetectorInput,
    GaitPhaseDetector,
)
from exo_pantoe_control.gait_phase.events import Event  # noqa: E402
from exo_pantoe_control.gait_phase.params import DetectorParams  # noqa: E402
from exo_pantoe_control.gait_phase.scoring import score  # noqa: E402
from tests.gait_phase import simwalk  # noqa: E402

STRIDES = 200
SPEEDS = (0.6, 1.1, 1.6)
NOISES = (1.0, 3.0)
SETS = ("fsr3", "load_cell")
EVENTS = (Event.HS, Event.FF, Event.MS, Event.HO, Event.TO)
# Cadence ~ speed^0.5 in the wearer model: 1.86 m/s and 0.54 m/s are +-30 % cadence about 1.1.
SWING_SCHEDULE = tuple(
    (15.0 * i, (1.1, 1.86, 1.1, 0.54)[i % 4]) for i in range(20)
)  # 15 s ramps, 300 s
GOAL_MEDIAN = {Event.HS: 0.010, Event.TO: 0.010, Event.FF: 0.030, Event.MS: 0.030, Event.HO: 0.030}
GOAL_P95 = {Event.HS: 0.020, Event.TO: 0.020}


def run(
    samples: list[DetectorInput], sensor_set: str, body_mass: float
) -> tuple[list[DetectedEvent], float]:
    det = GaitPhaseDetector(DetectorParams(sensor_set=sensor_set, body_mass=body_mass))
    events: list[DetectedEvent] = []
    start = time.perf_counter()
    for s in samples:
        out = det.update(s)
        if out.events:
            events.extend(out.events)
    cost = (time.perf_counter() - start) / len(samples)
    return events, cost


def empty_loop(samples: list[DetectorInput]) -> float:
    start = time.perf_counter()
    n = 0
    for s in samples:
        if s.time < 0.0:
            n += 1
    return (time.perf_counter() - start) / len(samples)


def main() -> dict[str, float]:
    t_start = time.perf_counter()
    figures: dict[str, float] = {}
    rows: list[tuple[str, dict[Event, dict[str, float]]]] = []
    costs: list[float] = []
    baseline: list[float] = []
    cases: list[tuple[float, tuple[tuple[float, float], ...], str]] = [
        (v, (), f"{v:.1f} m/s") for v in SPEEDS
    ]
    cases.append((1.1, SWING_SCHEDULE, "1.1+-30%"))
    for speed, schedule, label in cases:
        walk = simwalk.true_walk(STRIDES, speed=speed, schedule=schedule)
        t_first = walk.truth[0][1] - 0.1
        noises = NOISES if not schedule else (3.0,)
        for sensor_set in SETS:
            for noise in noises:
                samples = simwalk.inputs(walk, sensor_set, noise)
                events, cost = run(samples, sensor_set, walk.body_mass)
                costs.append(cost)
                baseline.append(empty_loop(samples))
                events = [e for e in events if e.time > t_first]
                sc = {ev: s.summary() for ev, s in score(events, walk.truth).items()}
                key = f"{sensor_set}_{label.split(' ')[0]}_x{noise:.0f}"
                rows.append((f"{sensor_set:9s} {label:9s} x{noise:.0f}", sc))
                for ev, s in sc.items():
                    for name in ("stamp_median", "stamp_p95", "detect_median", "detect_p95"):
                        figures[f"{key}_{ev.name}_{name}_ms"] = 1000.0 * s[name]
                    figures[f"{key}_{ev.name}_missed"] = s["missed"]
                    figures[f"{key}_{ev.name}_false"] = s["false"]
    print(f"{STRIDES} strides per row, 1 kHz; per event: stamp median/p95 | detect median [ms],")
    print("missed/false; stamp = attributed time, detect = when recognised (the controller's view)")
    head = "".join(f"| {ev.name:^20s}" for ev in EVENTS)
    print(f"{'set      speed     noise':27s}{head}")
    for label, sc in rows:
        cells = "".join(
            f"| {sc[ev]['stamp_median'] * 1e3:3.0f}/{sc[ev]['stamp_p95'] * 1e3:3.0f}|"
            f"{sc[ev]['detect_median'] * 1e3:3.0f} {sc[ev]['missed']:.0f}/{sc[ev]['false']:.0f}    "
            for ev in EVENTS
        )
        print(f"{label:27s}{cells}")
    cost_us = 1e6 * sum(costs) / len(costs)
    base_us = 1e6 * sum(baseline) / len(baseline)
    figures["update_cost_us"] = cost_us
    figures["empty_loop_us"] = base_us
    print(
        f"\ncost: detector update {cost_us:.2f} us/sample vs empty loop {base_us:.3f} us/sample "
        f"(ratio {cost_us / base_us:.0f}x); at 1 kHz that is {cost_us / 10:.2f} % of one core"
    )
    print("\ngoals:")
    for sensor_set in SETS:
        fails = []
        for label, sc in rows:
            if not label.startswith(sensor_set) or "x1" not in label:
                continue
            for ev in EVENTS:
                s = sc[ev]
                if s["missed"] or s["false"]:
                    fails.append(
                        f"{label.strip()} {ev.name} missed/false {s['missed']:.0f}/{s['false']:.0f}"
                    )
                if s["stamp_median"] > GOAL_MEDIAN[ev]:
                    fails.append(
                        f"{label.strip()} {ev.name} median {s['stamp_median'] * 1e3:.0f} ms"
                    )
                if ev in GOAL_P95 and s["stamp_p95"] > GOAL_P95[ev]:
                    fails.append(f"{label.strip()} {ev.name} p95 {s['stamp_p95'] * 1e3:.0f} ms")
        verdict = "met" if not fails else "NOT met: " + "; ".join(fails)
        print(
            f"  {sensor_set:9s} nominal noise, no missed/false, HS/TO med<=10 p95<=20, "
            f"FF/MS/HO med<=30 ms: {verdict}"
        )
        figures[f"goal_nominal_{sensor_set}"] = float(not fails)
        false3 = sum(
            sc[ev]["false"]
            for label, sc in rows
            if label.startswith(sensor_set) and "x3" in label
            for ev in EVENTS
        )
        missed3 = sum(
            sc[ev]["missed"]
            for label, sc in rows
            if label.startswith(sensor_set) and "x3" in label
            for ev in EVENTS
        )
        print(
            f"  {sensor_set:9s} 3x noise incl. +-30 % cadence: no false events: "
            f"{'met' if false3 == 0 else f'NOT met ({false3:.0f} false)'} "
            f"(missed {missed3:.0f})"
        )
        figures[f"goal_3x_no_false_{sensor_set}"] = float(false3 == 0)
    figures["runtime_s"] = time.perf_counter() - t_start
    print(f"bench runtime {figures['runtime_s']:.0f} s")
    assert all(math.isfinite(v) or math.isnan(v) for v in figures.values())
    return figures


if __name__ == "__main__":
    main()
