"""Shared fixtures: explicit limits (the safety layer is tested without the device)."""

from __future__ import annotations

import math

import pytest

from exo_pantoe_control.safety import JointSafetyLimits

DEG = math.pi / 180.0


def make_limits(joint: str = "ankle", **changes: float) -> JointSafetyLimits:
    base = JointSafetyLimits(
        joint=joint,
        angle_min=-16 * DEG,
        angle_max=27 * DEG,
        rom_margin=1 * DEG,
        max_joint_velocity=10.0,
        deflection_min=-0.01,
        deflection_max=0.01,
        peak_current=8.0,
        reject_current=40.0,
        winding_resistance=1.63,
        thermal_resistance=8.5,
        thermal_time_constant=50.0,
        ambient_temperature=298.15,
        derate_temperature=373.15,
        max_winding_temperature=398.15,
    )
    return base.with_changes(**changes) if changes else base


@pytest.fixture
def limits() -> JointSafetyLimits:
    return make_limits()
