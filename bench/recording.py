"""Recorder at 1 kHz with every stack topic (issue 6): is anything lost?

A publisher in this process holds 1 kHz with an absolute-deadline loop (next += period; sleep
to just before it; on overrun skip ahead and count) and publishes, per tick, what the stack
publishes: SeaState x2, FootSensors, GaitPhase, MotorCommand x2, ControllerState x2,
SimGroundTruth, JointState (10 messages), plus /diagnostics at 1 Hz and a latched /exo/estop.
The `recorder` executable (its own process, shipped defaults) records for SECONDS (60; env
EXO_BENCH_RECORDING_SECONDS overrides), is stopped with SIGINT, and its loss.yaml is compared
with what was published. Baseline in the same run: the same messages through BagWriter alone
(no DDS), i.e. the write path's capacity beside the 10 000 messages/s the stack needs; and
CPU us per BagWriter.write with its own chunk writer beside the mcap library's Writer
(`python bench/recording.py --write-cost` prints that alone, in seconds and without DDS).
Goal: zero lost messages.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
for p in (ROOT, ROOT / "src" / "exo_pantoe_control"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

import yaml  # noqa: E402

SECONDS = float(os.environ.get("EXO_BENCH_RECORDING_SECONDS", "60"))
RATE = 1000.0
# Publisher history depth: the stack's STATE_QOS unless overridden (to tell publisher-side
# drops, when the recorder is descheduled longer than depth/RATE, from recorder loss).
DEPTH = int(os.environ.get("EXO_BENCH_RECORDING_DEPTH", "0"))
RECORDER = ROOT / "install/exo_pantoe_control/lib/exo_pantoe_control/recorder"


def _messages() -> dict[str, Any]:
    from sensor_msgs.msg import JointState

    from exo_pantoe_control.common import topics as tp
    from exo_pantoe_msgs.msg import (
        ControllerState,
        FootSensors,
        GaitPhase,
        MotorCommand,
        SeaState,
        SimGroundTruth,
    )

    msgs: dict[str, Any] = {}
    for j in tp.JOINTS:
        s = SeaState(bus_voltage=24.0, bus_current=0.3, motor_current=1.0)
        s.header.frame_id = j
        msgs[tp.SEA_STATE[j]] = s
        c = MotorCommand(mode=1, current=0.5)
        c.header.frame_id = j
        msgs[tp.MOTOR_COMMAND[j]] = c
        cs = ControllerState(stiffness=5.0)
        cs.header.frame_id = j
        msgs[tp.CONTROLLER_STATE[j]] = cs
    msgs[tp.FOOT_SENSORS] = FootSensors(heel_force=100.0)
    msgs[tp.GAIT_PHASE] = GaitPhase(phase=1, reason="")
    msgs[tp.GROUND_TRUTH] = SimGroundTruth()
    msgs[tp.JOINT_STATES] = JointState(
        name=["ankle", "toe"], position=[0.0, 0.0], velocity=[0.0, 0.0], effort=[0.0, 0.0]
    )
    return msgs


def _stamp(msg: Any, tick: int) -> None:
    ns = tick * 1_000_000
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
    if hasattr(msg, "seq"):
        msg.seq = tick_seq[id(msg)]
        tick_seq[id(msg)] += 1
    if hasattr(msg, "tick"):
        msg.tick = tick
    elif hasattr(msg, "answers_tick"):
        msg.answers_tick = tick


tick_seq: dict[int, int] = {}


def writer_baseline(tmp: Path, seconds: float = 5.0) -> float:
    """messages/s through BagWriter alone (serialise excluded), same message mix."""
    from rclpy.serialization import serialize_message

    from exo_pantoe_control.recording import BagWriter

    msgs = _messages()
    types = {
        t: f"{type(m).__module__.split('.')[0]}/msg/{type(m).__name__}" for t, m in msgs.items()
    }
    data = {t: serialize_message(m) for t, m in msgs.items()}
    n = 0
    start = time.process_time()
    with BagWriter(tmp / "baseline", types, {"scenario": "bench"}) as w:
        while time.process_time() - start < seconds:
            for topic, d in data.items():
                w.write(topic, d, n)
                n += 1
    return n / (time.process_time() - start)


def write_cost(tmp: Path, rounds: int = 5, ticks: int = 2000) -> tuple[float, float, float]:
    """CPU us per BagWriter.write: (own chunk writer, mcap library Writer, loss counter alone).

    Both writers write the same message mix into a fresh bag (lz4, 1 MiB chunks, the
    recorder's defaults), rounds interleaved and the best round kept (the machine is shared).
    Both include the loss counter (each topic's write path binds its counters at
    registration), the same code either way; it is also timed on its own."""
    from rclpy.serialization import serialize_message

    from exo_pantoe_control.recording import BagWriter
    from exo_pantoe_control.recording import mcap_chunks as mc
    from exo_pantoe_control.recording import writer as writer_module

    msgs = _messages()
    types = {
        t: f"{type(m).__module__.split('.')[0]}/msg/{type(m).__name__}" for t, m in msgs.items()
    }
    items = [(t, serialize_message(m)) for t, m in msgs.items()]
    n = ticks * len(items)
    best = {"ours": float("inf"), "library": float("inf"), "loss": float("inf")}
    for r in range(rounds):
        for name, impl in (("ours", mc.ChunkedMcapWriter), ("library", mc.LibraryWriter)):
            writer_module.ChunkedMcapWriter = impl  # type: ignore[assignment,misc]
            try:
                w = BagWriter(tmp / f"cost_{name}_{r}", types, {"scenario": "bench"})
            finally:
                writer_module.ChunkedMcapWriter = mc.ChunkedMcapWriter  # type: ignore[misc]
            loss = w.loss
            start = time.process_time()
            for tick in range(ticks):
                log = tick * 1_000_000
                for topic, d in items:
                    w.write(topic, d, log)
            best[name] = min(best[name], (time.process_time() - start) / n * 1e6)
            w.close()
            start = time.process_time()
            for _ in range(ticks):
                for topic, d in items:
                    loss.observe(topic, d)
            best["loss"] = min(best["loss"], (time.process_time() - start) / n * 1e6)
    return best["ours"], best["library"], best["loss"]


def print_write_cost(tmp: Path) -> dict[str, float]:
    ours, library, loss = write_cost(tmp)
    print(f"{'':34s}{'value':>12s}{'baseline':>12s}{'ratio':>8s}")
    label = "write per message [us] (vs mcap)"
    print(f"{label:34s}{ours:>12.2f}{library:>12.2f}{library / ours:>8.1f}")
    print(f"{'loss counter per message [us]':34s}{loss:>12.2f}")
    return {
        "recording_write_us_per_msg": ours,
        "recording_write_us_per_msg_mcap_writer": library,
        "recording_loss_us_per_msg": loss,
    }


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main() -> dict[str, float]:
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.node import Node
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Bool

    from exo_pantoe_control.common.qos import DIAGNOSTICS_QOS, LATCHED_QOS, STATE_QOS
    from exo_pantoe_control.orchestration.lifecycle_client import LifecycleClient

    os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    tmp = Path(tempfile.mkdtemp(prefix="exo_bench_recording_"))
    proc = None
    rclpy.init()
    node = Node("bench_recording_publisher")
    try:
        costs = print_write_cost(tmp)
        baseline = writer_baseline(tmp)
        params = {
            "recorder": {
                "ros__parameters": {
                    "output_dir": str(tmp),
                    "bag_name": "bag",
                    "provenance": "{scenario: bench}",
                }
            }
        }
        (tmp / "params.yaml").write_text(yaml.safe_dump(params))
        shipped = ROOT / "src/exo_pantoe_control/params/recorder.yaml"
        proc = subprocess.Popen(
            [
                str(RECORDER),
                "--ros-args",
                "--params-file",
                str(shipped),
                "--params-file",
                str(tmp / "params.yaml"),
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        msgs = _messages()
        for m in msgs.values():
            tick_seq[id(m)] = 0
        qos = STATE_QOS
        if DEPTH:
            qos = QoSProfile(depth=DEPTH, reliability=qos.reliability, durability=qos.durability)
        pubs = {t: node.create_publisher(type(m), t, qos) for t, m in msgs.items()}
        diag = node.create_publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)
        estop = node.create_publisher(Bool, "/exo/estop", LATCHED_QOS)
        estop.publish(Bool(data=False))
        spin = lambda t: rclpy.spin_once(node, timeout_sec=t)  # noqa: E731
        client = LifecycleClient(node, spin)
        client.wait_ready("recorder", 30.0, lambda: proc is not None and proc.poll() is None)
        client.transition("recorder", "configure")
        client.transition("recorder", "activate")
        deadline = time.monotonic() + 20.0
        while any(p.get_subscription_count() == 0 for p in [*pubs.values(), diag]):
            if time.monotonic() > deadline:
                raise RuntimeError("recorder did not subscribe to every topic within 20 s")
            spin(0.05)
        cpu0 = _cpu_seconds(proc.pid)
        period = 1.0 / RATE
        ticks = int(SECONDS * RATE)
        overruns = 0
        published = 0
        start = time.perf_counter()
        next_t = start
        tick = 0
        while tick < ticks:
            for topic, m in msgs.items():
                _stamp(m, tick)
                pubs[topic].publish(m)
                published += 1
            if tick % 1000 == 0:
                d = DiagnosticArray(status=[DiagnosticStatus(name="bench", message="ok")])
                d.header.stamp = msgs["/joint_states"].header.stamp
                diag.publish(d)
                published += 1
            next_t += period
            now = time.perf_counter()
            if now > next_t + period:  # overrun: skip the ticks we cannot make (counted)
                skipped = int((now - next_t) / period)
                overruns += skipped
                next_t += skipped * period
                tick += skipped
            elif next_t - now > 0.0003:
                time.sleep(next_t - now - 0.0002)
            while time.perf_counter() < next_t:
                pass
            tick += 1
        wall = time.perf_counter() - start
        for p in pubs.values():
            p.wait_for_all_acked()
        time.sleep(0.5)
        cpu = _cpu_seconds(proc.pid) - cpu0
        os.killpg(proc.pid, signal.SIGINT)
        proc.communicate(timeout=60)
        loss = yaml.safe_load((tmp / "bag" / "loss.yaml").read_text())
        received = sum(t["received"] for name, t in loss["topics"].items() if name != "/exo/estop")
        short = 0
        for topic, m in msgs.items():
            info = loss["topics"].get(topic, {"received": 0})
            short += tick_seq[id(m)] - info["received"] if hasattr(m, "seq") else 0
        seq_lost = loss["lost_total"] + loss["lost_before_first_total"]
        lost = published - received  # the latched /exo/estop sample is outside both counts
        need = len(msgs) * RATE + 1
        print(
            f"{SECONDS:.0f} s at {RATE:.0f} Hz: {published} messages published on "
            f"{len(msgs) + 1} topics; publisher held {(published / wall):.0f} msg/s "
            f"({overruns} ticks skipped by the publisher: overruns, not loss)"
        )
        print(f"{'':34s}{'value':>12s}{'baseline':>12s}{'ratio':>8s}")
        print(
            f"{'recorded messages':34s}{received:>12d}{published:>12d}{received / published:>8.4f}"
        )
        print(
            f"{'write path capacity [msg/s]':34s}{baseline:>12.0f}{need:>12.0f}"
            f"{baseline / need:>8.1f}"
        )
        print(f"{'recorder CPU [s per s recorded]':34s}{cpu / wall:>12.2f}")
        lossy = {
            t: v.get("lost", 0) + v.get("lost_before_first", 0)
            for t, v in loss["topics"].items()
            if v.get("lost", 0) + v.get("lost_before_first", 0)
        }
        print(f"publisher history depth {qos.depth}; lost per topic: {lossy or 'none'}")
        print(
            f"lost: {lost} (seq gaps {seq_lost}, short at the end {short - seq_lost}); "
            f"goal zero: {'met' if lost == 0 else 'NOT met'}"
        )
        return {
            "recording_published": float(published),
            "recording_received": float(received),
            "recording_lost": float(lost),
            "recording_publisher_overruns": float(overruns),
            "recording_writer_capacity_msgs_per_s": baseline,
            "recording_cpu_per_s": cpu / wall,
            **costs,
        }
    finally:
        if proc is not None and proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        node.destroy_node()
        rclpy.try_shutdown()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    if sys.argv[1:] == ["--write-cost"]:  # the write path alone: no DDS, a few seconds
        scratch = Path(tempfile.mkdtemp(prefix="exo_bench_write_cost_"))
        try:
            print_write_cost(scratch)
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
    else:
        main()
