"""The HAL's CDR packers give exactly the bytes DDS delivers for the message objects."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

rclpy_serialization = pytest.importorskip("rclpy.serialization")
from exo_pantoe_control.hardware import convert  # noqa: E402
from exo_pantoe_control.hardware.backend import GroundTruth  # noqa: E402
from exo_pantoe_control.hardware.samples import FootSample, JointSample, TickSamples  # noqa: E402
from exo_pantoe_control.hardware.wire import FixedCodec  # noqa: E402
from exo_pantoe_control.orchestration.padding import PaddingZeroer  # noqa: E402
from exo_pantoe_msgs.msg import GaitPhase  # noqa: E402

serialize = rclpy_serialization.serialize_message
ZERO = PaddingZeroer()
floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
ints = st.integers(0, 2**62)
stamps = st.integers(0, 2**31 * 10**9 - 1)  # builtin_interfaces/Time.sec is an int32


def _same_bits(a: bytes, b: bytes) -> bool:
    return a == b  # NaN payloads are copied bit for bit by both paths


@given(joint=st.sampled_from(["ankle", "toe"]), stamp=stamps, seq=ints, x=floats, n=ints)
def test_sea_state(joint: str, stamp: int, seq: int, x: float, n: int) -> None:
    sample = JointSample(
        joint, n, stamp, -n, x, -x, x, 2.0, 3.0, 24.0, x, 300.0, n % 4096, x, -x, x, 1.5, -0.03, 8.0
    )
    msg = convert.sea_state(sample, seq)
    assert _same_bits(convert.pack_sea_state(sample, seq), ZERO.zero(msg, serialize(msg)))


@given(stamp=stamps, seq=ints, x=floats, n=ints)
def test_foot_sensors(stamp: int, seq: int, x: float, n: int) -> None:
    foot = FootSample(n, stamp, x, math.nan, -x, 700.0)
    msg = convert.foot_sensors(foot, seq)
    assert _same_bits(convert.pack_foot_sensors(foot, seq), ZERO.zero(msg, serialize(msg)))


@given(stamp=stamps, seq=ints, x=floats, n=st.integers(0, 2**31), phase=st.integers(0, 5))
def test_ground_truth(stamp: int, seq: int, x: float, n: int, phase: int) -> None:
    gt = GroundTruth(phase, phase, n, x, 1.1, 1.15, x, x, x, x, x, x, x, x, x, 735.0, 0.1)
    samples = TickSamples(n, stamp, {}, FootSample(n, stamp, 0.0, 0.0, 0.0, 0.0), gt, False)
    msg = convert.ground_truth(samples, seq)
    assert msg is not None
    assert _same_bits(
        convert.pack_ground_truth(samples, seq) or b"", ZERO.zero(msg, serialize(msg))
    )


def test_strings_are_refused() -> None:
    with pytest.raises(TypeError, match="reason: string is not a fixed-size primitive"):
        FixedCodec(GaitPhase, "foot")
