"""Write FootSensors + SeaState samples into an MCAP rosbag2 with rosbags' Writer (tests only)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from exo_pantoe_control.gait_phase.detector import DetectorInput

MSG_DIR = Path(__file__).resolve().parents[2] / "src/exo_pantoe_msgs/msg"


def stamp_of(t: float) -> tuple[int, int]:
    sec = math.floor(t)
    return int(sec), min(round((t - sec) * 1e9), 999_999_999)


def via_stamp(samples: list[DetectorInput]) -> list[DetectorInput]:
    """The samples with their times as a header stamp carries them (ns), as node and bag see."""
    out = []
    for s in samples:
        sec, ns = stamp_of(s.time)
        out.append(replace(s, time=float(sec) + 1e-9 * float(ns)))
    return out


def typestore() -> Any:
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    for name in ("FootSensors", "SeaState"):
        text = (MSG_DIR / f"{name}.msg").read_text()
        types.update(get_types_from_msg(text, f"exo_pantoe_msgs/msg/{name}"))
    store.register(types)
    return store


def write_bag(path: Path, samples: list[DetectorInput], joint_first_every: int = 3) -> None:
    """Per tick a FootSensors and an ankle SeaState (the SeaState first on every n-th tick)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = typestore()
    Foot = store.types["exo_pantoe_msgs/msg/FootSensors"]
    Sea = store.types["exo_pantoe_msgs/msg/SeaState"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        foot_c = w.add_connection("/exo/foot_sensors", Foot.__msgtype__, typestore=store)
        sea_c = w.add_connection("/exo/ankle/sea_state", Sea.__msgtype__, typestore=store)
        for i, s in enumerate(samples):
            sec, ns = stamp_of(s.time)
            log_ns = sec * 1_000_000_000 + ns
            foot = Foot(
                header=Header(stamp=Time(sec=sec, nanosec=ns), frame_id="foot"),
                seq=i,
                tick=s.tick,
                heel_force=s.heel,
                forefoot_force=s.forefoot,
                toe_force=s.toe,
                vertical_load=s.vertical_load,
            )
            sea = Sea(
                header=Header(stamp=Time(sec=sec, nanosec=ns), frame_id="ankle"),
                seq=i,
                tick=s.tick,
                encoder_counts=0,
                motor_angle=0.0,
                motor_velocity=0.0,
                spring_deflection=0.0,
                motor_current=0.0,
                motor_voltage=0.0,
                bus_voltage=24.0,
                bus_current=0.0,
                winding_temperature=300.0,
                status=1,
                joint_angle=s.ankle_angle,
                joint_velocity=0.0,
                spring_force=0.0,
                joint_torque=0.0,
                moment_arm=0.0,
                current_limit=0.0,
            )
            msgs = [(foot_c, foot, Foot), (sea_c, sea, Sea)]
            if i % joint_first_every == 0:
                msgs.reverse()
            for conn, msg, cls in msgs:
                w.write(conn, log_ns, store.serialize_cdr(msg, cls.__msgtype__))
