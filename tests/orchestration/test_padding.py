"""Fast mode's CDR padding zeroer: same message, same bytes, still decodable."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

rclpy_serialization = pytest.importorskip("rclpy.serialization")
from sensor_msgs.msg import JointState  # noqa: E402

from exo_pantoe_control.orchestration.padding import PaddingZeroer, padding_ranges  # noqa: E402
from exo_pantoe_msgs.msg import ControllerState, GaitPhase, MotorCommand, SeaState  # noqa: E402

serialize = rclpy_serialization.serialize_message
deserialize = rclpy_serialization.deserialize_message


@given(
    frame=st.text(alphabet="abcdefgh", max_size=9),
    reason=st.text(alphabet="xyz ", max_size=13),
    tick=st.integers(0, 2**40),
    x=st.floats(allow_nan=False),
)
def test_zeroed_bytes_decode_to_the_same_message(frame: str, reason: str, tick: int, x: float):
    z = PaddingZeroer()
    msgs: list[Any] = [
        SeaState(tick=tick, joint_angle=x),
        GaitPhase(tick=tick, reason=reason, cycle_percent=x),
        MotorCommand(answers_tick=tick, mode=1, current=x),
        ControllerState(tick=tick, saturated=True, desired_torque=x),
    ]
    for msg in msgs:
        msg.header.frame_id = frame
        raw = serialize(msg)
        out = z.zero(msg, raw)
        assert len(out) % 4 == 0
        assert len(out) - len(raw) < 4
        assert deserialize(out, type(msg)) == msg
        for a, b in padding_ranges(type(msg), raw):
            assert out[a:b] == bytes(b - a)
        assert z.zero(msg, out) == out  # idempotent


def test_known_layout_of_sea_state() -> None:
    msg = SeaState()
    msg.header.frame_id = "ankle"
    # 4 encapsulation + 8 stamp + 4 length + "ankle\0" = 22; seq (uint64) aligns to 28.
    assert padding_ranges(SeaState, serialize(msg))[0] == (22, 28)


def test_sequences_of_strings_and_doubles() -> None:
    msg = JointState(name=["ankle", "toe"], position=[1.0, 2.0], velocity=[3.0, 4.0])
    msg.effort = [5.0, 6.0]
    z = PaddingZeroer()
    out = z.zero(msg, serialize(msg))
    assert deserialize(out, JointState) == msg
