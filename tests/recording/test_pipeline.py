"""The recorder's write path without DDS: log times, sources drained, everything written."""

from __future__ import annotations

from collections import deque
from pathlib import Path

from rclpy.serialization import serialize_message
from std_msgs.msg import Bool

from exo_pantoe_control.recording import Bag, BagWriter, message_definition
from exo_pantoe_control.recording.pipeline import RecordingPipeline

from .msgs import stream


def _run(tmp: Path, log_time: str) -> dict[str, list[int]]:
    items = [i for i in stream(30) if i[0] in ("/exo/ankle/sea_state", "/joint_states")]
    pipe = RecordingPipeline(BagWriter(tmp, {}), log_time)
    for topic, type_name in (
        ("/exo/ankle/sea_state", "exo_pantoe_msgs/msg/SeaState"),
        ("/joint_states", "sensor_msgs/msg/JointState"),
        ("/exo/estop", "std_msgs/msg/Bool"),
    ):
        pipe.add_topic(topic, type_name, message_definition(type_name))
    sea = [data for t, _m, data, _l in items if t == "/exo/ankle/sea_state"]
    pending: deque[tuple[bytes, int]] = deque((data, 10_000 + i) for i, data in enumerate(sea))
    pipe.add_source("/exo/ankle/sea_state", lambda: pending.popleft() if pending else None)
    pipe.start()
    push = pipe.callback("/joint_states")
    for topic, _m, data, _l in items:
        if topic == "/joint_states":
            push(data)
    pipe.stop()  # drains sources and the queue
    pipe.callback("/exo/estop")(serialize_message(Bool(data=True)))
    pipe.stop()
    pipe.writer.close()
    out: dict[str, list[int]] = {}
    with Bag(tmp) as bag:
        for topic, log, _data in bag.messages():
            out.setdefault(topic, []).append(log)
    return out


def test_header_stamps_are_log_times(tmp_path: Path) -> None:
    logs = _run(tmp_path / "h", "header")
    assert logs["/exo/ankle/sea_state"] == [i * 1_000_000 for i in range(30)]
    assert sorted(logs["/joint_states"]) == [i * 1_000_000 for i in range(30)]
    # no stamp of its own: the newest stamp seen
    assert logs["/exo/estop"] == [29 * 1_000_000]


def test_receive_time_option(tmp_path: Path) -> None:
    logs = _run(tmp_path / "r", "receive")
    assert logs["/exo/ankle/sea_state"] == [10_000 + i for i in range(30)]
