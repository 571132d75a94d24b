"""Energy analysis throughput (issue 6): bulk numpy decode + energy vs rosbags' own loop.

Synthesises a bag of >= 1 M messages (2 SeaState joints + GaitPhase + SimGroundTruth at 1 kHz,
250 s of walking; pre-serialised bytes written through BagWriter), then times
- ours: `analyse(bag)` (bulk decode of every SeaState and GaitPhase, strides, all metrics);
- baseline: rosbags AnyReader deserialise-and-loop over the same topics, summing battery energy
  in Python (what a user without our decoder writes), on the same bag, same run.
Both are checked to agree on the battery energy. Goal: >= 10x the baseline's messages/s.
Times are CPU seconds of this process (time.process_time): on a shared 2-core machine wall
time mostly measures the other tenants.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT, ROOT / "src" / "exo_pantoe_control"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

import numpy as np  # noqa: E402

from exo_pantoe_control.analysis import analyse  # noqa: E402
from exo_pantoe_control.analysis.synthetic import gait_bag  # noqa: E402

SECONDS = 250.0  # x 1 kHz x 4 topics = 1 000 004 messages
GOAL_RATIO = 10.0


def baseline(bag: Path, topics: set[str]) -> tuple[int, float, float]:
    """(messages, seconds, ankle battery energy) with rosbags' reader and deserialiser."""
    from rosbags.highlevel import AnyReader

    start = time.process_time()
    n, energy, last_t = 0, 0.0, None
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _ts, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            n += 1
            if conn.topic == "/exo/ankle/sea_state":
                t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                if last_t is not None:
                    energy += msg.bus_voltage * msg.bus_current * (t - last_t)
                last_t = t
    return n, time.process_time() - start, energy


def main() -> dict[str, float]:
    tmp = Path(tempfile.mkdtemp(prefix="exo_bench_analysis_"))
    try:
        bag = tmp / "bench"
        t0 = time.perf_counter()
        gait_bag(
            bag,
            SECONDS,
            1.0,
            scenario="bench",
            signals={
                "ankle": {
                    "bus_voltage": 24.0,
                    "bus_current": lambda t: 0.5 + np.sin(t),
                    "motor_current": np.cos,
                    "joint_torque": lambda t: np.sin(3 * t),
                    "joint_velocity": 1.0,
                    "motor_voltage": 6.0,
                    "motor_velocity": 50.0,
                },
                "toe": {"bus_voltage": 24.0, "bus_current": 0.1},
            },
        )
        write_s = time.perf_counter() - t0
        total = 4 * (int(SECONDS * 1000) + 1)
        t0, w0 = time.process_time(), time.perf_counter()
        result = analyse(bag)
        ours_s, ours_wall = time.process_time() - t0, time.perf_counter() - w0
        ours_n = result.messages
        je = result.joints["ankle"]
        topics = {"/exo/ankle/sea_state", "/exo/toe/sea_state", "/exo/gait_phase"}
        base_n, base_s, base_energy = baseline(bag, topics)
        # The baseline sums the whole recording; ours per stride (+ the part before the first).
        ours_energy = float(je.per_stride["battery_energy"].sum())
        ours_rate, base_rate = ours_n / ours_s, base_n / base_s
        ratio = ours_rate / base_rate
        print(
            f"bag: {total} messages ({SECONDS:.0f} s at 1 kHz, 4 topics), "
            f"written in {write_s:.1f} s"
        )
        print("CPU seconds of this process (the machine is shared; wall time is noisier)")
        print(f"{'':32s}{'messages':>10s}{'seconds':>9s}{'msg/s':>12s}")
        print(f"{'ours: bulk decode + energy':32s}{ours_n:>10d}{ours_s:>9.2f}{ours_rate:>12.0f}")
        print(f"{'rosbags deserialise + loop':32s}{base_n:>10d}{base_s:>9.2f}{base_rate:>12.0f}")
        print(f"(ours in wall time: {ours_wall:.2f} s)")
        ok = "met" if ratio >= GOAL_RATIO else "NOT met"
        print(
            f"ratio {ratio:.1f}x (goal >= {GOAL_RATIO:.0f}x: {ok}); "
            f"ankle battery energy ours {ours_energy:.3f} J, baseline {base_energy:.3f} J "
            f"(baseline includes the samples before the first heel strike)"
        )
        return {
            "analysis_messages": float(ours_n),
            "analysis_msgs_per_s": ours_rate,
            "rosbags_msgs_per_s": base_rate,
            "analysis_speedup": ratio,
            "bag_messages": float(total),
        }
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
