"""The committed reference bag (bags/README.md): other tools read it, and it analyses sanely."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from rosbags.highlevel import AnyReader

from exo_pantoe_control.analysis import analyse

BAG = Path(__file__).resolve().parents[2] / "bags" / "reference" / "active_toe_seed1"
STACK_TOPICS = {
    "/exo/ankle/sea_state",
    "/exo/toe/sea_state",
    "/exo/foot_sensors",
    "/exo/gait_phase",
    "/exo/ankle/motor_command",
    "/exo/toe/motor_command",
    "/exo/ankle/controller_state",
    "/exo/toe/controller_state",
    "/exo/sim/ground_truth",
    "/joint_states",
    "/diagnostics",
}


@pytest.fixture(scope="module")
def messages() -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = {}
    with AnyReader([BAG]) as reader:
        for conn, _t, raw in reader.messages():
            out.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    return out


def test_rosbags_reads_every_stack_topic_without_loss(messages: dict[str, list[Any]]) -> None:
    assert set(messages) == STACK_TOPICS
    for topic, items in messages.items():
        if hasattr(items[0], "seq"):
            assert [m.seq for m in items] == list(range(len(items))), topic
    ticks = len(messages["/exo/ankle/sea_state"])
    assert ticks > 4000  # 4 strides of ~1.15 s at 1 kHz
    assert len(messages["/exo/gait_phase"]) == ticks  # lockstep: one phase per tick


def test_mcap_ros2_reader_decodes_it_too() -> None:
    from mcap_ros2.reader import read_ros2_messages

    mcap = next(BAG.glob("*.mcap"))
    n = sum(1 for m in read_ros2_messages(str(mcap), topics=["/exo/foot_sensors"]))
    assert n > 4000


def test_energy_per_stride_is_physical() -> None:
    result = analyse(BAG)
    ankle = result.joints["ankle"]
    assert ankle.n_strides == 3
    battery, sd = ankle.mean_sd("battery_energy")
    copper, _ = ankle.mean_sd("copper_loss")
    positive, _ = ankle.mean_sd("joint_work_positive")
    negative, _ = ankle.mean_sd("joint_work_negative")
    assert math.isfinite(battery) and battery > 0.0
    assert sd < 0.2 * battery  # strides of one seeded walk are alike
    assert 0.0 < copper < battery  # the loss is part of what the battery gives
    assert positive > -negative > 0.0  # the ankle assists: net positive work on the wearer
    assert battery > positive  # and no motor gives more than it draws
