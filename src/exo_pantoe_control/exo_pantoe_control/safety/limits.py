"""Per-joint safety limits: one validated record, built from the device description.

The safety layer never invents a number: every limit comes from `exo_pantoe_control.device`
(Table I range of motion, motor and spring constants), through `from_device()`, or is given
explicitly (tests, a bench rig). `validate()` names each bad field and its allowed range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import cached_property
from typing import Any

from .errors import LimitsError

ZERO_CELSIUS = 273.15  # [K]


@dataclass(frozen=True)
class JointSafetyLimits:
    """Everything the safety layer enforces on one joint (SI units)."""

    joint: str
    angle_min: float  # range of motion, lower end [rad]
    angle_max: float  # range of motion, upper end [rad]
    rom_margin: float  # current driving further past a ROM end is cut this close to it [rad]
    max_joint_velocity: float  # |joint velocity| above this latches FAULT_LIMIT [rad/s]
    deflection_min: float  # spring deflection below this latches FAULT_LIMIT [m]
    deflection_max: float  # spring deflection above this latches FAULT_LIMIT [m]
    peak_current: float  # set-points are clipped to +/- this (cold winding) [A]
    reject_current: float  # |set-point| above this is not a plausible command: rejected [A]
    winding_resistance: float  # [ohm]
    thermal_resistance: float  # winding to ambient [K/W]
    thermal_time_constant: float  # first-order winding model [s]
    ambient_temperature: float  # [K]
    derate_temperature: float  # derating of the current limit starts here [K]
    max_winding_temperature: float  # the derated limit holds the winding at or below this [K]
    rated_continuous_current: float = math.inf  # the motor's rating, if below the thermal one [A]
    rom_lookahead: float = 0.0  # the ROM rule also looks this far ahead at the present speed [s]

    def __post_init__(self) -> None:
        errors = validate(self)
        if errors:
            raise LimitsError(f"safety limits of {self.joint!r}: " + "; ".join(errors))

    @cached_property  # the record is frozen; the thermal derating asks every tick
    def continuous_current(self) -> float:
        """The current whose steady-state copper loss holds the winding at its maximum."""
        rise = self.max_winding_temperature - self.ambient_temperature
        thermal = math.sqrt(rise / (self.winding_resistance * self.thermal_resistance))
        return min(thermal, self.rated_continuous_current)

    def with_changes(self, **changes: Any) -> JointSafetyLimits:
        return replace(self, **changes)


_POSITIVE = (
    "rom_margin",
    "rom_lookahead",
    "max_joint_velocity",
    "peak_current",
    "reject_current",
    "winding_resistance",
    "thermal_resistance",
    "thermal_time_constant",
    "ambient_temperature",
)


def validate(limits: JointSafetyLimits) -> list[str]:
    """Each refused field, named with its allowed range."""
    errors: list[str] = []
    for f in fields(limits):
        value = getattr(limits, f.name)
        if f.name == "rated_continuous_current":
            if not value > 0:
                errors.append(f"{f.name}: {value!r} is outside the allowed range (0, inf]")
        elif isinstance(value, float | int) and not math.isfinite(value):
            errors.append(f"{f.name}: must be finite, got {value!r}")
    if errors:
        return errors
    for name in _POSITIVE:
        value = getattr(limits, name)
        zero_ok = name in ("rom_margin", "rom_lookahead")
        lower_ok = value >= 0 if zero_ok else value > 0
        if not lower_ok:
            bound = "[0, inf)" if zero_ok else "(0, inf)"
            errors.append(f"{name}: {value!r} is outside the allowed range {bound}")
    if limits.angle_min >= limits.angle_max:
        errors.append(
            f"angle_min: {limits.angle_min!r} must be below angle_max ({limits.angle_max!r})"
        )
    if limits.deflection_min >= limits.deflection_max:
        errors.append(
            f"deflection_min: {limits.deflection_min!r} must be below deflection_max "
            f"({limits.deflection_max!r})"
        )
    if limits.reject_current < limits.peak_current:
        errors.append(
            f"reject_current: {limits.reject_current!r} is outside the allowed range "
            f"[peak_current={limits.peak_current!r}, inf)"
        )
    if not (
        limits.ambient_temperature < limits.derate_temperature < limits.max_winding_temperature
    ):
        errors.append(
            "derate_temperature: must lie in (ambient_temperature, max_winding_temperature) = "
            f"({limits.ambient_temperature!r}, {limits.max_winding_temperature!r}), "
            f"got {limits.derate_temperature!r}"
        )
    return errors


def from_device(
    description: Any,
    *,
    rom_margin: float = math.radians(1.0),
    rom_lookahead: float = 0.0,
    ambient_temperature: float = ZERO_CELSIUS + 25.0,
    derate_band: float = 25.0,
    reject_factor: float = 2.0,
) -> JointSafetyLimits:
    """The limits of one joint from its `exo_pantoe_control.device.JointDescription`.

    rom_margin: cut current driving past a ROM end this close to it [rad]; rom_lookahead: and
    when the joint will be that close within this time at its present speed [s] (off by default:
    30 ms cut the active toe's push-off, 775 ticks in 20 strides of nominal walking, as the toe
    returns flat at 5 rad/s); derate_band: the
    thermal derating starts this many kelvin below the winding maximum; reject_factor: a
    set-point above this many peak currents is garbage, not a request to clip.
    """
    motor = description.motor
    return JointSafetyLimits(
        joint=description.name,
        angle_min=float(description.angle_min),
        angle_max=float(description.angle_max),
        rom_margin=rom_margin,
        max_joint_velocity=float(description.velocity_limit),
        deflection_min=float(description.deflection_min),
        deflection_max=float(description.deflection_max),
        peak_current=float(motor.peak_current),
        reject_current=reject_factor * float(motor.peak_current),
        winding_resistance=float(motor.resistance),
        thermal_resistance=float(motor.thermal_resistance),
        thermal_time_constant=float(motor.thermal_time_constant),
        ambient_temperature=ambient_temperature,
        derate_temperature=float(motor.max_winding_temperature) - derate_band,
        max_winding_temperature=float(motor.max_winding_temperature),
        rated_continuous_current=float(motor.continuous_current),
        rom_lookahead=rom_lookahead,
    )
