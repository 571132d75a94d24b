"""TickSamples -> ROS messages (message types only, no node): used by the HAL node and the
DDS-free fast mode alike, so both publish byte-identical messages. The per-tick SeaState,
FootSensors and ground truth go out through the `pack_*` functions (packed CDR); their
message-object forms are the definition the packers are tested against. `seq` is left to the
publisher (common.publish.CountingPublisher) unless given."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from operator import attrgetter

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from exo_pantoe_control.hardware.backend import GroundTruth
from exo_pantoe_control.hardware.core import HalCommand
from exo_pantoe_control.hardware.samples import FootSample, JointSample, TickSamples
from exo_pantoe_control.hardware.wire import FixedCodec, JointStateCodec, decode
from exo_pantoe_msgs.msg import FootSensors, MotorCommand, SeaState, SimGroundTruth

_NS = 1_000_000_000

# Fields copied one to one from JointSample into SeaState.
_SEA_FIELDS = (
    "tick",
    "encoder_counts",
    "motor_angle",
    "motor_velocity",
    "spring_deflection",
    "motor_current",
    "motor_voltage",
    "bus_voltage",
    "bus_current",
    "winding_temperature",
    "status",
    "joint_angle",
    "joint_velocity",
    "spring_force",
    "joint_torque",
    "moment_arm",
    "current_limit",
)
_GT_FIELDS = GroundTruth._fields
# The same fields read in one C call each (a getattr generator costs ~1 us per message). Both
# lists are long, so attrgetter returns a tuple (with one name it would return the bare value).
assert len(_SEA_FIELDS) > 1 and len(_GT_FIELDS) > 1
_SEA_VALUES = attrgetter(*_SEA_FIELDS)


def stamp(stamp_ns: int) -> Time:
    return Time(sec=stamp_ns // _NS, nanosec=stamp_ns % _NS)


def header(stamp_ns: int, frame_id: str = "") -> Header:
    return Header(stamp=stamp(stamp_ns), frame_id=frame_id)


def sea_state(sample: JointSample, seq: int = 0) -> SeaState:
    msg = SeaState(header=header(sample.stamp_ns, sample.joint), seq=seq)
    for name in _SEA_FIELDS:
        setattr(msg, name, getattr(sample, name))
    return msg


def foot_sensors(sample: FootSample, seq: int = 0) -> FootSensors:
    return FootSensors(
        header=header(sample.stamp_ns, "foot"),
        seq=seq,
        tick=sample.tick,
        heel_force=sample.heel_force,
        forefoot_force=sample.forefoot_force,
        toe_force=sample.toe_force,
        vertical_load=sample.vertical_load,
    )


def ground_truth(samples: TickSamples, seq: int = 0) -> SimGroundTruth | None:
    gt = samples.ground_truth
    if gt is None:
        return None
    msg = SimGroundTruth(header=header(samples.stamp_ns), seq=seq, tick=samples.tick)
    for name in _GT_FIELDS:
        setattr(msg, name, getattr(gt, name))
    return msg


# CDR packers for the per-tick messages (hardware/wire.py says why); byte-identical to what DDS
# delivers for the message objects above.
_SEA_CODECS = {j: FixedCodec(SeaState, j) for j in ("ankle", "toe")}
_FOOT_CODEC = FixedCodec(FootSensors, "foot")
_GT_CODEC = FixedCodec(SimGroundTruth, "")


def pack_sea_state(sample: JointSample, seq: int) -> bytes:
    return _SEA_CODECS[sample.joint].pack(sample.stamp_ns, (seq, *_SEA_VALUES(sample)))


def pack_foot_sensors(sample: FootSample, seq: int) -> bytes:
    return _FOOT_CODEC.pack(
        sample.stamp_ns,
        (
            seq,
            sample.tick,
            sample.heel_force,
            sample.forefoot_force,
            sample.toe_force,
            sample.vertical_load,
        ),
    )


def pack_ground_truth(samples: TickSamples, seq: int) -> bytes | None:
    gt = samples.ground_truth
    if gt is None:
        return None
    return _GT_CODEC.pack(samples.stamp_ns, (seq, samples.tick, *gt))


def joint_state(samples: TickSamples) -> JointState:
    names, pos, vel, eff = samples.joint_states()
    return JointState(
        header=header(samples.stamp_ns), name=names, position=pos, velocity=vel, effort=eff
    )


def command_from_cdr(data: bytes) -> HalCommand:
    """A MotorCommand's CDR bytes as the HAL applies them, without building the message object
    (on lockstep's critical path). Payloads other than little-endian plain CDR, which no
    publisher on this machine sends, are decoded by rclpy instead."""
    if data[:4] != b"\x00\x01\x00\x00":
        msg = deserialize_message(data, MotorCommand)
        return HalCommand(int(msg.mode), float(msg.current), int(msg.answers_tick))
    _, (_seq, answers_tick, mode, current), _ = decode(MotorCommand, data)
    return HalCommand(mode, current, answers_tick)


_JS_CODECS: dict[tuple[str, ...], JointStateCodec] = {}


def pack_joint_state(samples: TickSamples) -> bytes:
    """The CDR bytes of `joint_state(samples)` (as DDS delivers them), without the object."""
    names, pos, vel, eff = samples.joint_states()
    key = tuple(names)
    codec = _JS_CODECS.get(key)
    if codec is None:
        codec = _JS_CODECS[key] = JointStateCodec("", key)
    return codec.pack(samples.stamp_ns, pos, vel, eff)


def clock(samples: TickSamples) -> Clock:
    return Clock(clock=stamp(samples.stamp_ns))


def diagnostics(
    stamp_ns: int, statuses: Sequence[tuple[str, int, str, Mapping[str, object]]]
) -> DiagnosticArray:
    """statuses: (name, level (DiagnosticStatus.OK/WARN/ERROR/STALE), message, key/values)."""
    out = DiagnosticArray(header=header(stamp_ns))
    for name, level, message, values in statuses:
        out.status.append(
            DiagnosticStatus(
                level=bytes([level]),
                name=name,
                message=message,
                hardware_id="exo_pantoe",
                values=[KeyValue(key=k, value=_fmt(v)) for k, v in values.items()],
            )
        )
    return out


def _fmt(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
