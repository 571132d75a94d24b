"""Messages <-> the controller's plain data (message types only, no node).

The node and the DDS-free fast mode both go through the packed-CDR half below
(`sample_from_cdr`, `phase_from_cdr`, `pack_command`, `pack_state`), so both produce the same
bytes for the same inputs. The message-object half (`*_msg`) is the readable definition those
packers must equal byte for byte (tests/hardware/test_wire.py), and what tools use."""

from __future__ import annotations

from operator import attrgetter
from typing import Any

from exo_pantoe_control.hardware.wire import FixedCodec, decode
from exo_pantoe_msgs.msg import ControllerState, GaitPhase, MotorCommand, SeaState

from .controller import ControllerStateData, PhaseInfo, SeaSample

_NS = 1_000_000_000
# ControllerState fields copied one to one from ControllerStateData.
_STATE_FIELDS = tuple(
    f for f in ControllerStateData.__dataclass_fields__ if f not in ("time", "mode")
)


def sample_from_msg(msg: Any) -> SeaSample:
    """SeaState -> the controller's plain sample."""
    return SeaSample(
        tick=int(msg.tick),
        stamp_ns=int(msg.header.stamp.sec) * _NS + int(msg.header.stamp.nanosec),
        joint_angle=float(msg.joint_angle),
        joint_velocity=float(msg.joint_velocity),
        spring_force=float(msg.spring_force),
        joint_torque=float(msg.joint_torque),
        moment_arm=float(msg.moment_arm),
        motor_angle=float(msg.motor_angle),
        motor_velocity=float(msg.motor_velocity),
        current_limit=float(msg.current_limit),
        status=int(msg.status),
    )


def phase_from_msg(msg: Any) -> PhaseInfo:
    return PhaseInfo(int(msg.tick), int(msg.phase), float(msg.cycle_percent))


def command_msg(joint: str, stamp: Any, tick: int, current: float | None) -> Any:
    msg = MotorCommand()
    msg.header.stamp = stamp
    msg.header.frame_id = joint
    msg.answers_tick = tick
    if current is None:
        msg.mode = MotorCommand.MODE_DISABLED
        msg.current = 0.0
    else:
        msg.mode = MotorCommand.MODE_CURRENT
        msg.current = float(current)
    return msg


def state_msg(joint: str, stamp: Any, data: ControllerStateData) -> Any:
    msg = ControllerState()
    msg.header.stamp = stamp
    msg.header.frame_id = joint
    for name in _STATE_FIELDS:
        value = getattr(data, name)
        setattr(msg, name, float(value) if isinstance(value, float) else value)
    return msg


# Packed CDR (hardware/wire.py says why): the node subscribes raw and publishes bytes, fast mode
# writes the same bytes; byte-identical to the message objects above (tests/hardware/test_wire.py).
_SEA_INDEX = {name: i for i, name in enumerate(FixedCodec(SeaState, "ankle").fields)}
_CMD_CODECS: dict[str, FixedCodec] = {}
_STATE_CODECS: dict[str, FixedCodec] = {}


def sample_from_cdr(data: bytes) -> SeaSample:
    """SeaState bytes -> the controller's plain sample (what `sample_from_msg` gives)."""
    stamp_ns, v, _ = decode(SeaState, data)
    i = _SEA_INDEX
    return SeaSample(
        tick=int(v[i["tick"]]),
        stamp_ns=stamp_ns,
        joint_angle=float(v[i["joint_angle"]]),
        joint_velocity=float(v[i["joint_velocity"]]),
        spring_force=float(v[i["spring_force"]]),
        joint_torque=float(v[i["joint_torque"]]),
        moment_arm=float(v[i["moment_arm"]]),
        motor_angle=float(v[i["motor_angle"]]),
        motor_velocity=float(v[i["motor_velocity"]]),
        current_limit=float(v[i["current_limit"]]),
        status=int(v[i["status"]]),
    )


_PHASE_INDEX = {name: i for i, name in enumerate(FixedCodec(GaitPhase, "").fields)}


def phase_from_cdr(data: bytes) -> PhaseInfo:
    _, v, _ = decode(GaitPhase, data)
    i = _PHASE_INDEX
    return PhaseInfo(int(v[i["tick"]]), int(v[i["phase"]]), float(v[i["cycle_percent"]]))


def _codec(cache: dict[str, FixedCodec], msg_type: Any, joint: str) -> FixedCodec:
    codec = cache.get(joint)
    if codec is None:
        codec = cache[joint] = FixedCodec(msg_type, joint)
    return codec


def pack_command(joint: str, stamp_ns: int, tick: int, current: float | None, seq: int) -> bytes:
    """`command_msg(...)` with `seq`, packed."""
    if current is None:
        mode, value = MotorCommand.MODE_DISABLED, 0.0
    else:
        mode, value = MotorCommand.MODE_CURRENT, float(current)
    return _codec(_CMD_CODECS, MotorCommand, joint).pack(stamp_ns, (seq, tick, mode, value))


# The ControllerState fields after `seq`, read in one call (a getattr loop costs ~5 us a tick).
_STATE_VALUES = attrgetter(*FixedCodec(ControllerState, "").fields[1:])


def pack_state(joint: str, stamp_ns: int, data: ControllerStateData, seq: int) -> bytes:
    """`state_msg(...)` with `seq`, packed."""
    codec = _codec(_STATE_CODECS, ControllerState, joint)
    # No float() per value as `state_msg` needs (rclpy refuses float subclasses such as
    # numpy.float64): struct's 'd' packs a float subclass as its float value, the same bytes.
    return codec.pack(stamp_ns, (seq, *_STATE_VALUES(data)))
