"""The bulk numpy decoder against rosbags' deserialiser, field by field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from exo_pantoe_control.recording import Bag, BagWriter, decode, layout_of
from exo_pantoe_control.recording.schema import message_definition

from .msgs import TOPICS, stream

PROJECT = {t: n for t, n in TOPICS.items() if n.startswith("exo_pantoe_msgs/")}


def _typestore():
    ts = get_typestore(Stores.EMPTY)
    for name in set(PROJECT.values()):
        ts.register(get_types_from_msg(message_definition(name), name))
    return ts


def test_every_project_type_matches_rosbags(tmp_path: Path) -> None:
    items = [i for i in stream(200) if i[0] in PROJECT]
    bag_dir = tmp_path / "b"
    with BagWriter(bag_dir, PROJECT, compression="lz4", chunk_size=4096) as w:
        for topic, _m, data, log in items:
            w.write(topic, data, log)
    ts = _typestore()
    checked = 0
    with Bag(bag_dir) as bag:
        for topic, type_name in PROJECT.items():
            layout = layout_of(bag.definition(topic), type_name)
            arr = decode(bag.raw(topic), layout)
            ref = [ts.deserialize_cdr(d, type_name) for t, _m, d, _l in items if t == topic]
            assert arr.size == len(ref) > 0
            for i, msg in enumerate(ref):
                stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                assert arr["stamp_ns"][i] == stamp
                for name in layout.names:
                    want = getattr(msg, name)
                    got = arr[name][i]
                    assert got == want or (np.isnan(got) and np.isnan(want)), (topic, name)
                    checked += 1
    assert checked > 5000


@given(
    frames=st.lists(st.text(max_size=19), min_size=1, max_size=30),
    values=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=30),
)
def test_any_frame_id_length(tmp_path_factory, frames: list[str], values: list[float]) -> None:
    """frame_id of any length (so every alignment residue) decodes to the right fields."""
    from rclpy.serialization import serialize_message

    from exo_pantoe_msgs.msg import GaitPhase, SeaState

    bag_dir = tmp_path_factory.mktemp("h") / "b"
    sent = []
    with BagWriter(
        bag_dir, {"/s": "exo_pantoe_msgs/msg/SeaState", "/g": "exo_pantoe_msgs/msg/GaitPhase"}
    ) as w:
        for i, frame in enumerate(frames):
            v = values[i % len(values)]
            s = SeaState(
                seq=i, tick=3 * i, bus_voltage=v, status=i, current_limit=-v, encoder_counts=-i
            )
            s.header.frame_id = frame
            g = GaitPhase(seq=i, tick=i, phase=i % 6, stride_count=i, cycle_percent=v, reason=frame)
            g.header.frame_id = frame[::-1]
            w.write("/s", serialize_message(s), i)
            w.write("/g", serialize_message(g), i)
            sent.append((s, g))
    with Bag(bag_dir) as bag:
        s_arr = decode(bag.raw("/s"), layout_of(bag.definition("/s")))
        g_arr = decode(bag.raw("/g"), layout_of(bag.definition("/g")))
    for i, (s, g) in enumerate(sent):
        assert (s_arr["seq"][i], s_arr["tick"][i], s_arr["status"][i]) == (i, 3 * i, i)
        assert s_arr["encoder_counts"][i] == -i
        np.testing.assert_equal(s_arr["bus_voltage"][i], s.bus_voltage)
        np.testing.assert_equal(s_arr["current_limit"][i], s.current_limit)
        assert (g_arr["phase"][i], g_arr["stride_count"][i]) == (g.phase, i)
        np.testing.assert_equal(g_arr["cycle_percent"][i], g.cycle_percent)


def test_unaligned_layout_matches_rosbags(tmp_path: Path) -> None:
    """sensor_msgs/Range starts with a uint8: its field offsets depend on frame_id's length."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Range

    name = "sensor_msgs/msg/Range"
    ts = get_typestore(Stores.EMPTY)
    ts.register(get_types_from_msg(message_definition(name), name))
    sent = []
    with BagWriter(tmp_path / "r", {"/r": name}, compression="none") as w:
        for i in range(40):
            m = Range(
                radiation_type=i % 2, field_of_view=0.1 * i, min_range=-1.0 * i, range=2.5 + i
            )
            m.header.frame_id = "x" * (i % 11)
            m.header.stamp.sec = i
            data = serialize_message(m)
            w.write("/r", data, i)
            sent.append(ts.deserialize_cdr(data, name))
    with Bag(tmp_path / "r") as bag:
        layout = layout_of(bag.definition("/r"), name)
        assert not layout.aligned8
        arr = decode(bag.raw("/r"), layout)
    for i, msg in enumerate(sent):
        assert arr["stamp_ns"][i] == i * 1_000_000_000
        for field in layout.names:
            assert arr[field][i] == getattr(msg, field), field
