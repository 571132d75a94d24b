"""The realtime HAL loop at 1 kHz beside a plain rclpy `create_timer(0.001)` loop, same run.

HAL: `hardware_node` in realtime (mirror backend), spun by a SingleThreadedExecutor as in
production, its deadline loop in its own thread. Baseline: a plain node whose 1 ms rclpy timer
does the same per-tick work (HalCore step + sample, SeaState x2, FootSensors, JointState
published, commands taken by subscriptions). An echo controller for both joints runs in a child
process through both phases, so commands arrive over DDS as in the stack. Figures: achieved
rate, p50/p99 period error, overruns / skipped ticks, fraction of periods on time (error
< 0.5 ms, no skipped tick; goal >= 99.9 %), command latency and misses.

The machine's own ceiling, measured in the same run: the same DeadlineLoop with an empty tick
(no ROS, same priority), and `stall_probe.c` (clock_nanosleep to absolute deadlines, no Python),
compiled with `cc` when there is one. A loop cannot be more punctual than these; on the shared
2-core VM they miss periods too (the vCPU is stalled for tens of milliseconds at a time).

    python bench/hal.py [--duration 10] [--priority 0] [--spin-us 250]
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench import ceiling

GOAL_ON_TIME = 0.999
JOINTS = ("ankle", "toe")


def _echo(domain: int, stop: Any) -> None:
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    import rclpy

    from exo_pantoe_control.common import topics
    from exo_pantoe_control.common.qos import COMMAND_QOS, STATE_QOS
    from exo_pantoe_msgs.msg import MotorCommand, SeaState

    rclpy.init()
    node = rclpy.create_node("hal_bench_echo")
    for j in JOINTS:
        pub = node.create_publisher(MotorCommand, topics.MOTOR_COMMAND[j], COMMAND_QOS)

        def on_state(msg: SeaState, pub: Any = pub) -> None:
            pub.publish(MotorCommand(answers_tick=msg.tick, mode=0, current=0.0))

        node.create_subscription(SeaState, topics.SEA_STATE[j], on_state, STATE_QOS)
    while not stop.is_set():
        rclpy.spin_once(node, timeout_sec=0.05)
    node.destroy_node()
    rclpy.try_shutdown()


def _wait_matched(pubs: list[Any], timeout: float = 20.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end and not all(p.get_subscription_count() > 0 for p in pubs):
        time.sleep(0.05)
    time.sleep(1.0)  # and the echo's publishers our subscriptions


def _hal_run(duration: float, priority: int, spin_us: int) -> dict[str, float]:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from exo_pantoe_control.hardware.node import HardwareNode

    rclpy.init()
    node = HardwareNode(
        parameter_overrides=[
            Parameter("backend", value="mirror"),
            Parameter("clock", value="realtime"),
            Parameter("command_timeout", value=0.05),  # the bench measures timing, not faults
            Parameter("realtime_priority", value=priority),
            Parameter("spin_us", value=spin_us),
        ]
    )
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    try:
        node.trigger_configure()
        _wait_matched([node._pubs[j].handle for j in JOINTS])
        node.trigger_activate()
        time.sleep(duration)
        stats = node.loop_stats()
        assert node._core is not None
        diag = node._diagnostic_statuses(node._core)[0][3]
        node.trigger_deactivate()
    finally:
        executor.shutdown(timeout_sec=2.0)
        spin.join(timeout=2.0)
        node.finalize()
        node.destroy_node()
        rclpy.try_shutdown()
    for key in ("latency_p50_ms", "latency_p99_ms", "misses_ankle", "misses_toe"):
        value = diag.get(key)
        stats[key] = float(value) if isinstance(value, int | float) else float("nan")
    return stats


def _timer_run(duration: float) -> dict[str, float]:
    """The same tick (HalCore step + sample, every message published, the echo's commands
    taken by subscriptions on the same node) driven by a 1 ms rclpy timer."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    from exo_pantoe_control.common import topics
    from exo_pantoe_control.common.publish import CountingPublisher
    from exo_pantoe_control.common.qos import COMMAND_QOS, STATE_QOS
    from exo_pantoe_control.device import DEVICE
    from exo_pantoe_control.hardware import convert
    from exo_pantoe_control.hardware.backend import load_backend
    from exo_pantoe_control.hardware.core import HalCommand, HalCore
    from exo_pantoe_control.hardware.loop import LoopStats
    from exo_pantoe_msgs.msg import FootSensors, MotorCommand, SeaState

    rclpy.init()
    node = rclpy.create_node("hal_bench_timer")
    pubs = {j: CountingPublisher(node, SeaState, topics.SEA_STATE[j], STATE_QOS) for j in JOINTS}
    foot = CountingPublisher(node, FootSensors, topics.FOOT_SENSORS, STATE_QOS)
    joint_states = node.create_publisher(JointState, topics.JOINT_STATES, STATE_QOS)
    backend = load_backend("mirror")
    backend.configure({})
    core = HalCore(
        backend, DEVICE, rate_hz=1000.0, command_timeout=0.05, expected_commands=list(JOINTS)
    )
    inbox: dict[str, HalCommand] = {}
    for j in JOINTS:

        def on_command(msg: MotorCommand, j: str = j) -> None:
            inbox[j] = HalCommand(msg.mode, msg.current, msg.answers_tick)

        node.create_subscription(MotorCommand, topics.MOTOR_COMMAND[j], on_command, COMMAND_QOS)
    stats = LoopStats(1_000_000)
    start = [0]

    def publish() -> None:
        s = core.sample()
        for j in JOINTS:
            pubs[j].publish(convert.sea_state(s.joints[j]))
        foot.publish(convert.foot_sensors(s.foot))
        joint_states.publish(convert.joint_state(s))

    def tick() -> None:
        now = time.monotonic_ns()
        slot = round((now - start[0]) / 1e6)
        prev = -1 if stats.last_ns is None else round((stats.last_ns - start[0]) / 1e6)
        slots = max(1, slot - prev)
        if prev >= 0 and slots > 1:
            stats.overruns += 1
            stats.skipped_slots += slots - 1
        stats.record(now, slots)
        commands = dict(inbox)
        inbox.clear()
        core.step(commands, ticks=slots)
        publish()

    executor = SingleThreadedExecutor()
    executor.add_node(node)
    _wait_matched([p.handle for p in pubs.values()])
    core.sample()
    core.activate()
    start[0] = time.monotonic_ns()
    publish()
    node.create_timer(0.001, tick)
    end = time.monotonic() + duration
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()
    backend.close()
    return stats.summary()


ROWS = (
    ("achieved_rate_hz", "achieved rate [Hz]"),
    ("period_error_p50_ms", "period error p50 [ms]"),
    ("period_error_p99_ms", "period error p99 [ms]"),
    ("period_error_max_ms", "period error max [ms]"),
    ("overruns", "overruns [-]"),
    ("skipped_ticks", "skipped ticks [-]"),
    ("fraction_on_time", "periods on time [-]"),
)


def main(argv: list[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="seconds per loop")
    parser.add_argument("--priority", type=int, default=0, help="HAL realtime_priority")
    parser.add_argument("--spin-us", type=int, default=250, help="HAL spin_us")
    args = parser.parse_args(argv if argv is not None else [])
    os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 80))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    ctx = mp.get_context("spawn")
    stop = ctx.Event()
    child = ctx.Process(target=_echo, args=(int(os.environ["ROS_DOMAIN_ID"]), stop), daemon=True)
    child.start()
    try:
        hal = _hal_run(args.duration, args.priority, args.spin_us)
        timer = _timer_run(args.duration)
    finally:
        stop.set()
        child.join(timeout=5.0)
    bare = ceiling.empty_loop(args.duration, args.priority, args.spin_us * 1000, 1_000_000)
    probe = ceiling.c_probe(args.duration, args.priority, 1_000_000)
    nan = float("nan")
    c = probe if probe is not None else dict.fromkeys(bare, nan)
    print(
        f"HAL realtime loop vs rclpy create_timer(0.001), and the machine's ceiling (empty "
        f"deadline loop; C probe), {args.duration:g} s each, 1 kHz"
    )
    print(
        f"{'figure':<26}{'HAL loop':>10}{'rclpy timer':>13}{'empty loop':>12}{'C probe':>10}"
        f"{'HAL/timer':>11}{'HAL/empty':>11}"
    )
    for key, label in ROWS:
        a, b, e = hal[key], timer[key], bare[key]
        print(
            f"{label:<26}{a:>10.4g}{b:>13.4g}{e:>12.4g}{c[key]:>10.4g}"
            f"{_ratio(a, b):>11.3g}{_ratio(a, e):>11.3g}"
        )
    print(f"{'command latency p50 [ms]':<26}{hal['latency_p50_ms']:>12.4g}")
    print(f"{'command latency p99 [ms]':<26}{hal['latency_p99_ms']:>12.4g}")
    print(f"{'misses ankle / toe [-]':<26}{hal['misses_ankle']:>6.0f} /{hal['misses_toe']:>4.0f}")
    met = hal["fraction_on_time"] >= GOAL_ON_TIME
    print(
        f"goal: >= {GOAL_ON_TIME:.1%} of periods on time: "
        f"{'met' if met else 'NOT met'} ({hal['fraction_on_time']:.3%}; "
        f"rclpy timer {timer['fraction_on_time']:.3%}; realtime_priority {args.priority})"
    )
    best = min(bare["fraction_on_time"], c["fraction_on_time"])
    if not met and best < GOAL_ON_TIME:
        print(
            f"  the machine itself is below the goal in this run: an empty deadline loop "
            f"{bare['fraction_on_time']:.3%}, the C probe {c['fraction_on_time']:.3%} on time"
        )
    out = {f"hal_{k}": v for k, v in hal.items()}
    out.update({f"timer_{k}": v for k, v in timer.items()})
    out.update({f"empty_{k}": v for k, v in bare.items()})
    out.update({f"cprobe_{k}": v for k, v in c.items()})
    out["on_time_ratio"] = hal["fraction_on_time"] / timer["fraction_on_time"]
    out["on_time_vs_empty"] = hal["fraction_on_time"] / bare["fraction_on_time"]
    return out


def _ratio(a: float, b: float) -> float:
    return a / b if b != 0.0 and not math.isnan(b) else float("nan")


if __name__ == "__main__":
    main(sys.argv[1:])
