"""Messages <-> the controller's plain data (message types only, no node): the nodes and the
DDS-free fast mode convert through these, so both publish the same messages for the same
inputs."""

from __future__ import annotations

from typing import Any

from exo_pantoe_msgs.msg import ControllerState, MotorCommand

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
