"""A scripted backend for the HAL tests: readings set by the test, every write recorded.

Quasi-static like `mirror`: the spring deflection follows the measured current through the
screw (F = 2 pi eta k_M i / lead), with the joint held where the test puts it; the measured
current follows the command with a first-order lag.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.hardware.backend import (
    JOINTS,
    Feedback,
    FootReading,
    JointCommand,
    RawJointReading,
)


class ScriptedBackend:
    name = "scripted"

    def __init__(self, encoder_offset: int = 0, deflection_offset: float = 0.0) -> None:
        self.time = 0.0
        self.encoder_offset = encoder_offset
        self.deflection_offset = deflection_offset
        self.motor_angle = {j: 0.0 for j in JOINTS}  # true rotor angle [rad]
        self.velocity = {j: 0.0 for j in JOINTS}
        self.current = {j: 0.0 for j in JOINTS}
        self.writes: list[tuple[dict[str, float | None], float]] = []
        self.frozen = False
        self.closed = False
        self.configured: Mapping[str, Any] = {}

    def configure(self, params: Mapping[str, Any]) -> None:
        self.configured = dict(params)

    def set_joint_angle(self, joint: str, angle: float) -> None:
        """Put the joint at `angle` with the spring at rest (via the device's inverse)."""
        desc = DEVICE.joint(joint)
        self.motor_angle[joint] = desc.motor_angle_for_nut(desc.nut_for_zero_deflection(angle))

    def _deflection(self, joint: str) -> float:
        desc = DEVICE.joint(joint)
        force = (
            2
            * math.pi
            * desc.screw_efficiency_forward
            * desc.motor.torque_constant
            * self.current[joint]
            / desc.lead
        )
        return force / desc.spring_stiffness

    def read(self) -> Feedback:
        joints = {}
        for j in JOINTS:
            desc = DEVICE.joint(j)
            counts = round(self.motor_angle[j] * desc.counts_per_rev / (2 * math.pi))
            joints[j] = RawJointReading(
                encoder_counts=counts + self.encoder_offset,
                motor_velocity=self.velocity[j],
                spring_deflection=self._deflection(j) + self.deflection_offset,
                motor_current=self.current[j],
                motor_voltage=0.0,
                bus_voltage=24.0,
                bus_current=0.0,
                winding_temperature=math.nan,
            )
        foot = FootReading(1.0, 2.0, 3.0, 6.0)
        return Feedback(time=self.time, joints=joints, foot=foot, feedback_frozen=self.frozen)

    def write(self, commands: Mapping[str, JointCommand], dt: float) -> None:
        assert dt > 0
        self.writes.append(({j: c.current for j, c in commands.items()}, dt))
        # The current (and so the spring) follows with a 20 ms lag, so that the derived joint
        # velocity stays physical (a step in deflection would read as a huge velocity).
        alpha = min(1.0, dt / 0.02)
        for j, c in commands.items():
            target = 0.0 if c.current is None else c.current
            self.current[j] += alpha * (target - self.current[j])
        self.time += dt

    def close(self) -> None:
        self.closed = True


def frozen(fb: Feedback) -> Feedback:
    return replace(fb, feedback_frozen=True)
