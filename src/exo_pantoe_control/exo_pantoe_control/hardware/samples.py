"""What one HAL tick produces, as plain dataclasses (no ROS types): the node and the DDS-free
fast mode both turn these into messages through `hardware.convert`, so both publish the same
bytes."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from exo_pantoe_control.hardware.backend import GroundTruth


@dataclass(frozen=True, slots=True)
class JointSample:
    """Every field of `exo_pantoe_msgs/SeaState` except header.seq (see the .msg for meanings)."""

    joint: str
    tick: int
    stamp_ns: int  # HAL clock [ns]
    encoder_counts: int  # calibrated [counts]
    motor_angle: float  # [rad]
    motor_velocity: float  # [rad/s]
    spring_deflection: float  # calibrated [m]
    motor_current: float  # [A]
    motor_voltage: float  # [V]
    bus_voltage: float  # [V]
    bus_current: float  # [A]
    winding_temperature: float  # [K]
    status: int  # Status bits
    joint_angle: float  # [rad]
    joint_velocity: float  # [rad/s]
    spring_force: float  # [N]
    joint_torque: float  # [N m]
    moment_arm: float  # [m]
    current_limit: float  # [A]


@dataclass(frozen=True, slots=True)
class FootSample:
    tick: int
    stamp_ns: int
    heel_force: float  # [N]
    forefoot_force: float  # [N]
    toe_force: float  # [N]
    vertical_load: float  # [N]


@dataclass(frozen=True, slots=True)
class TickSamples:
    """Everything published for one tick."""

    tick: int
    stamp_ns: int  # HAL clock [ns]
    joints: Mapping[str, JointSample]
    foot: FootSample
    ground_truth: GroundTruth | None
    feedback_frozen: bool

    @property
    def time(self) -> float:
        return self.stamp_ns * 1e-9

    def joint_states(self) -> tuple[list[str], list[float], list[float], list[float]]:
        """(names, positions [rad], velocities [rad/s], efforts [N m]) for /joint_states."""
        names = list(self.joints)
        js = [self.joints[n] for n in names]
        return (
            names,
            [j.joint_angle for j in js],
            [j.joint_velocity for j in js],
            [j.joint_torque for j in js],
        )
