"""Known message streams for the recording tests (rclpy message classes, no DDS needed)."""

from __future__ import annotations

import math
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool

from exo_pantoe_msgs.msg import (
    ControllerState,
    FootSensors,
    GaitPhase,
    MotorCommand,
    SeaState,
    SimGroundTruth,
)

TOPICS: dict[str, str] = {
    "/exo/ankle/sea_state": "exo_pantoe_msgs/msg/SeaState",
    "/exo/toe/sea_state": "exo_pantoe_msgs/msg/SeaState",
    "/exo/foot_sensors": "exo_pantoe_msgs/msg/FootSensors",
    "/exo/gait_phase": "exo_pantoe_msgs/msg/GaitPhase",
    "/exo/ankle/motor_command": "exo_pantoe_msgs/msg/MotorCommand",
    "/exo/ankle/controller_state": "exo_pantoe_msgs/msg/ControllerState",
    "/exo/sim/ground_truth": "exo_pantoe_msgs/msg/SimGroundTruth",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/exo/estop": "std_msgs/msg/Bool",
}


def _stamp(msg: Any, tick: int, frame: str, dt: float = 0.001) -> None:
    ns = tick * int(dt * 1e9)
    msg.header.stamp.sec = ns // 1_000_000_000
    msg.header.stamp.nanosec = ns % 1_000_000_000
    msg.header.frame_id = frame


def fill_numeric(msg: Any, seed: float) -> Any:
    """Give every float/int/bool field of a flat message a distinct value."""
    for i, (name, kind) in enumerate(msg.get_fields_and_field_types().items()):
        if name in ("header", "seq", "tick", "answers_tick"):
            continue
        if kind in ("double", "float"):
            setattr(msg, name, math.sin(seed + i) * 10.0 ** (i % 5 - 2))
        elif kind == "boolean":
            setattr(msg, name, (int(seed) + i) % 2 == 0)
        elif kind in ("uint8", "octet"):
            setattr(msg, name, (int(seed) + i) % 6)
        elif kind in ("uint32", "uint64"):
            setattr(msg, name, (int(seed) * 7 + i) % 4000)
        elif kind in ("int64", "int32"):
            setattr(msg, name, (int(seed) * 13 - 5000 + i) % 100000 - 50000)
        elif kind == "string":
            setattr(msg, name, "r" * (int(seed) % 7))
    return msg


def messages_for_tick(tick: int) -> list[tuple[str, Any]]:
    """One message per topic for this tick (estop and diagnostics less often)."""
    out: list[tuple[str, Any]] = []
    for topic, type_name in TOPICS.items():
        cls = {
            "SeaState": SeaState,
            "FootSensors": FootSensors,
            "GaitPhase": GaitPhase,
            "MotorCommand": MotorCommand,
            "ControllerState": ControllerState,
            "SimGroundTruth": SimGroundTruth,
        }.get(type_name.rsplit("/", 1)[1])
        if cls is not None:
            msg = fill_numeric(cls(), tick + len(topic))
            _stamp(msg, tick, topic.split("/")[2] * (1 + tick % 3))  # frame_id length varies
            msg.seq = tick
            if hasattr(msg, "tick"):
                msg.tick = tick
            else:
                msg.answers_tick = tick
            out.append((topic, msg))
        elif type_name.endswith("JointState"):
            js = JointState()
            _stamp(js, tick, "")
            js.name = ["ankle", "toe"]
            js.position = [0.001 * tick, -0.002 * tick]
            js.velocity = [1.0, 2.0]
            js.effort = [3.0, float(tick)]
            out.append((topic, js))
        elif type_name.endswith("DiagnosticArray") and tick % 100 == 0:
            d = DiagnosticArray()
            _stamp(d, tick, "")
            d.status = [
                DiagnosticStatus(
                    level=b"\x00",
                    name="hal",
                    message="ok",
                    values=[KeyValue(key="tick", value=str(tick))],
                )
            ]
            out.append((topic, d))
        elif type_name.endswith("Bool") and tick % 250 == 0:
            out.append((topic, Bool(data=tick % 500 == 0)))
    return out


def stream(ticks: int) -> list[tuple[str, Any, bytes, int]]:
    """(topic, message, CDR bytes, log time ns) for `ticks` ticks at 1 kHz."""
    return [
        (topic, msg, serialize_message(msg), tick * 1_000_000)
        for tick in range(ticks)
        for topic, msg in messages_for_tick(tick)
    ]
