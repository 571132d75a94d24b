"""The device description: one joint = motor + driver + ball screw + spring + linkage + limits.

`DEVICE` holds the defaults (Table I, data/actuators.md and the assumptions of docs/device.md);
`DeviceDescription.from_mapping` / `with_overrides` build a variant from a params file and
validate it (each error names the field and its allowed range). The per-tick method `derive` is
plain floats + math (a few microseconds), because the HAL calls it every 1 ms tick per joint.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from exo_pantoe_control.device.errors import DeviceError
from exo_pantoe_control.device.linkage import AnkleGuideBar, ToeLever
from exo_pantoe_control.device.motor import (
    ANKLE_MOTOR,
    DRIVER,
    TOE_MOTOR,
    DriverConstants,
    MotorConstants,
)

TWO_PI = 2.0 * math.pi
Linkage = AnkleGuideBar | ToeLever


class DerivedJoint(NamedTuple):
    """What the HAL derives from one joint's calibrated readings (SI, DESIGN.md signs)."""

    joint_angle: float  # [rad]
    joint_velocity: float  # [rad/s]
    spring_force: float  # [N], + = tension
    joint_torque: float  # device torque on the joint [N m]
    moment_arm: float  # joint torque per spring force [m], signed


@dataclass(frozen=True)
class JointDescription:
    """One series-elastic joint. Angles [rad], lengths [m], forces [N]."""

    name: str
    motor: MotorConstants
    driver: DriverConstants
    linkage: Linkage
    lead: float = 0.004  # ball-screw lead [m/rev]
    screw_efficiency_forward: float = 0.9  # motor drives the load [-]
    screw_efficiency_backward: float = 0.8  # load drives the motor [-] (if not self-locking)
    self_locking: bool = False  # True: the load cannot back-drive the screw
    spring_stiffness: float = 3.0e4  # [N/m]
    tension_only: bool = False  # draw springs: force = k max(x, 0)
    counts_per_rev: int = 2048  # encoder counts per motor revolution (quadrature)
    angle_min: float = math.radians(-16.0)
    angle_max: float = math.radians(27.0)
    velocity_limit: float = 8.0  # joint velocity limit [rad/s]
    deflection_min: float = -0.020  # spring over-deflection limits [m]
    deflection_max: float = 0.020
    nut_min: float = -0.040  # ball-screw travel [m]
    nut_max: float = 0.040
    deflection_resolution: float = 5e-6  # spring-deflection sensor quantum [m]
    provenance: dict[str, str] = field(default_factory=dict, compare=False, hash=False)

    # ---- convenience --------------------------------------------------------------------
    @property
    def bus_voltage(self) -> float:
        """Driver supply voltage [V]."""
        return self.driver.bus_voltage

    @property
    def backward_efficiency(self) -> float:
        """Efficiency in force when the load back-drives the screw (0 when self-locking)."""
        return 0.0 if self.self_locking else self.screw_efficiency_backward

    @property
    def screw_ratio(self) -> float:
        """Nut travel per motor angle, lead / 2 pi [m/rad]."""
        return self.lead / TWO_PI

    # ---- kinematics ---------------------------------------------------------------------
    def motor_angle(self, encoder_counts: int) -> float:
        """Rotor angle [rad] from calibrated encoder counts."""
        return TWO_PI * encoder_counts / self.counts_per_rev

    def nut_position(self, motor_angle: float) -> float:
        """Nut position along the screw [m]; + extends the spring when the joint is held."""
        return self.lead * motor_angle / TWO_PI

    def motor_angle_for_nut(self, nut: float) -> float:
        """Inverse of `nut_position` [rad]."""
        return TWO_PI * nut / self.lead

    def spring_force(self, deflection: float) -> float:
        """Spring force [N] (+ = tension); a tension-only spring carries none when slack."""
        if self.tension_only and deflection < 0.0:
            return 0.0
        return self.spring_stiffness * deflection

    def joint_angle(self, motor_angle: float, spring_deflection: float) -> float:
        """Joint angle [rad] from motor angle and spring deflection; NaN if the linkage
        cannot close (an impossible reading)."""
        return self.linkage.joint_angle(self.lead * motor_angle / TWO_PI, spring_deflection)

    def spring_deflection_for(self, joint_angle: float, motor_angle: float) -> float:
        """Inverse of `joint_angle`: the deflection [m] at this joint and motor angle."""
        return self.linkage.partials(joint_angle, self.lead * motor_angle / TWO_PI)[0]

    def spring_geometry(self, joint_angle: float, motor_angle: float) -> tuple[float, float, float]:
        """(x [m], dx/d joint angle [m/rad], dx/d motor angle [m/rad]) at this pose."""
        x, dx_dth, dx_dnut = self.linkage.partials(joint_angle, self.lead * motor_angle / TWO_PI)
        return x, dx_dth, dx_dnut * self.lead / TWO_PI

    def moment_arm(self, joint_angle: float, motor_angle: float) -> float:
        """Joint torque per spring force [m] (virtual work: -d deflection / d joint angle)."""
        return -self.linkage.partials(joint_angle, self.lead * motor_angle / TWO_PI)[1]

    def derive(
        self,
        motor_angle: float,
        motor_velocity: float,
        spring_deflection: float,
        spring_deflection_rate: float,
    ) -> DerivedJoint:
        """Joint quantities from calibrated readings. Joint velocity from the implicit
        relation x = X(theta, s): dtheta = (dx - dX/ds ds) / (dX/dtheta)."""
        ratio = self.lead / TWO_PI
        nut = ratio * motor_angle
        linkage = self.linkage
        theta = linkage.joint_angle(nut, spring_deflection)
        if math.isnan(theta):  # NaN: the linkage does not close for these readings
            return DerivedJoint(theta, theta, theta, theta, theta)
        _, dx_dth, dx_dnut = linkage.partials(theta, nut)
        omega = (spring_deflection_rate - dx_dnut * ratio * motor_velocity) / dx_dth
        if self.tension_only and spring_deflection < 0.0:
            force = 0.0
        else:
            force = self.spring_stiffness * spring_deflection
        arm = -dx_dth
        return DerivedJoint(theta, omega, force, arm * force, arm)

    # ---- construction -------------------------------------------------------------------
    def replace(self, **changes: Any) -> JointDescription:
        """A validated copy with some fields changed."""
        joint = dataclasses.replace(self, **changes)
        joint.validate()
        return joint

    def validate(self) -> None:
        """Raise DeviceError naming the first field out of its range."""
        prefix = self.name
        _check_fields(prefix, self, _JOINT_RANGES)
        _check_fields(f"{prefix}.motor", self.motor, _MOTOR_RANGES)
        _check_fields(f"{prefix}.driver", self.driver, _DRIVER_RANGES)
        ranges = _ANKLE_RANGES if isinstance(self.linkage, AnkleGuideBar) else _TOE_RANGES
        _check_fields(f"{prefix}.linkage", self.linkage, ranges)
        for lo, hi in (
            ("angle_min", "angle_max"),
            ("deflection_min", "deflection_max"),
            ("nut_min", "nut_max"),
        ):
            if not getattr(self, lo) < getattr(self, hi):
                raise DeviceError(f"{prefix}.{lo} must be < {prefix}.{hi}")
        if not self.motor.continuous_current <= self.motor.peak_current:
            raise DeviceError(f"{prefix}.motor.continuous_current must be <= peak_current")
        # The linkage must close, with a finite moment arm, over the whole range of motion
        # at zero deflection, with the nut inside its travel.
        for deg in range(
            math.floor(math.degrees(self.angle_min)), 1 + int(math.degrees(self.angle_max))
        ):
            theta = min(max(math.radians(deg), self.angle_min), self.angle_max)
            nut = self._nut_for_zero_deflection(theta)
            if nut is None or not self.nut_min <= nut <= self.nut_max:
                raise DeviceError(
                    f"{prefix}: the linkage cannot reach joint angle {math.degrees(theta):.1f} deg"
                    " at zero spring deflection within nut travel"
                    f" [{self.nut_min}, {self.nut_max}] m;"
                    " change the linkage or nut_min/nut_max"
                )

    def _nut_for_zero_deflection(self, theta: float) -> float | None:
        """Nut position where the spring is at rest for this joint angle (bisection)."""
        lo, hi = self.nut_min - 0.05, self.nut_max + 0.05
        f_lo = self.linkage.partials(theta, lo)[0]
        f_hi = self.linkage.partials(theta, hi)[0]
        if f_lo * f_hi > 0.0:
            return None
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            f_mid = self.linkage.partials(theta, mid)[0]
            if (f_mid < 0.0) == (f_lo < 0.0):
                lo, f_lo = mid, f_mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def nut_for_zero_deflection(self, joint_angle: float) -> float:
        """Nut position [m] at which the spring is at rest for this joint angle."""
        nut = self._nut_for_zero_deflection(joint_angle)
        if nut is None:
            raise DeviceError(
                f"{self.name}: no nut position relaxes the spring at {joint_angle} rad"
            )
        return nut


def _check_fields(prefix: str, obj: Any, ranges: Mapping[str, tuple[float, float]]) -> None:
    for name, (lo, hi) in ranges.items():
        value = getattr(obj, name)
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise DeviceError(f"{prefix}.{name} must be a number in [{lo}, {hi}], got {value!r}")
        if not (math.isfinite(value) and lo <= value <= hi):
            raise DeviceError(f"{prefix}.{name} must be in [{lo}, {hi}], got {value!r}")


_JOINT_RANGES: dict[str, tuple[float, float]] = {
    "lead": (0.0005, 0.02),
    "screw_efficiency_forward": (0.05, 1.0),
    "screw_efficiency_backward": (0.0, 1.0),
    "spring_stiffness": (100.0, 1e7),
    "counts_per_rev": (1, 1 << 24),
    "angle_min": (-math.pi / 2, math.pi / 2),
    "angle_max": (-math.pi / 2, math.pi),
    "velocity_limit": (0.1, 100.0),
    "deflection_min": (-0.1, 0.0),
    "deflection_max": (0.0, 0.1),
    "nut_min": (-0.2, 0.0),
    "nut_max": (0.0, 0.2),
    "deflection_resolution": (0.0, 1e-3),
}
_MOTOR_RANGES: dict[str, tuple[float, float]] = {
    "torque_constant": (1e-4, 1.0),
    "resistance": (1e-3, 1e3),
    "inductance": (1e-7, 1e-1),
    "rotor_inertia": (1e-9, 1e-2),
    "friction_torque": (0.0, 1.0),
    "viscous_friction": (0.0, 1e-2),
    "continuous_current": (1e-3, 100.0),
    "peak_current": (1e-3, 200.0),
    "thermal_resistance": (0.01, 1e3),
    "thermal_time_constant": (0.01, 1e5),
    "max_winding_temperature": (280.0, 600.0),
    "max_speed": (1.0, 1e5),
}
_DRIVER_RANGES: dict[str, tuple[float, float]] = {
    "bus_voltage": (1.0, 100.0),
    "pwm_frequency": (100.0, 1e6),
    "on_resistance": (0.0, 10.0),
    "switching_time": (0.0, 1e-5),
    "quiescent_power": (0.0, 50.0),
    "max_duty": (0.1, 1.0),
    "diode_drop": (0.0, 5.0),
}
_ANKLE_RANGES: dict[str, tuple[float, float]] = {
    "heel_distance": (0.01, 0.3),
    "ankle_height": (0.01, 0.3),
    "slider_home": (0.02, 0.6),
    "bar_rest_length": (0.02, 1.0),
}
_TOE_RANGES: dict[str, tuple[float, float]] = {
    "lever_length": (0.002, 0.2),
    "lever_angle_at_zero": (-math.pi, 0.0),
    "anchor_distance": (0.005, 0.5),
    "anchor_height": (-0.2, 0.2),
    "spring_rest_length": (0.005, 1.0),
}
_SUB = {"motor": _MOTOR_RANGES, "driver": _DRIVER_RANGES}


@dataclass(frozen=True)
class DeviceDescription:
    """The whole device: the ankle and toe joints (plus the foot geometry of Table I)."""

    ankle: JointDescription
    toe: JointDescription
    foot_length: float = 0.265  # L1, Table I [m]
    forefoot_length: float = 0.079  # L2, Table I [m]

    @property
    def joints(self) -> tuple[JointDescription, JointDescription]:
        """(ankle, toe)."""
        return (self.ankle, self.toe)

    def joint(self, name: str) -> JointDescription:
        """The joint called `name` ("ankle" | "toe")."""
        if name == "ankle":
            return self.ankle
        if name == "toe":
            return self.toe
        raise DeviceError(f"joint must be one of ('ankle', 'toe'), got {name!r}")

    def validate(self) -> None:
        """Raise DeviceError naming the first bad field."""
        self.ankle.validate()
        self.toe.validate()

    def with_overrides(self, overrides: Mapping[str, Any]) -> DeviceDescription:
        """A validated copy. Keys are dotted paths: "ankle.spring_stiffness",
        "toe.motor.rotor_inertia", "ankle.linkage.slider_home", "driver.bus_voltage" (both)."""
        per_joint: dict[str, dict[str, dict[str, Any]]] = {"ankle": {}, "toe": {}}
        for key, value in overrides.items():
            parts = key.split(".")
            if parts[0] == "driver" and len(parts) == 2:
                for j in per_joint.values():
                    j.setdefault("driver", {})[parts[1]] = value
                continue
            if parts[0] not in per_joint or len(parts) not in (2, 3):
                raise DeviceError(
                    f"device parameter {key!r}: expected 'ankle.<field>', 'toe.<field>',"
                    " '<joint>.motor|driver|linkage.<field>' or 'driver.<field>'"
                )
            group = parts[1] if len(parts) == 3 else ""
            per_joint[parts[0]].setdefault(group, {})[parts[-1]] = value
        device = dataclasses.replace(
            self,
            ankle=_apply(self.ankle, per_joint["ankle"]),
            toe=_apply(self.toe, per_joint["toe"]),
        )
        device.validate()
        return device

    @classmethod
    def from_mapping(
        cls, mapping: Mapping[str, Any], base: DeviceDescription | None = None
    ) -> DeviceDescription:
        """Build from a params mapping: nested ({"ankle": {"motor": {...}}}) or dotted keys."""
        flat: dict[str, Any] = {}

        def walk(prefix: str, node: Mapping[str, Any]) -> None:
            for key, value in node.items():
                path = f"{prefix}.{key}" if prefix else str(key)
                if isinstance(value, Mapping):
                    walk(path, value)
                else:
                    flat[path] = value

        walk("", mapping)
        return (base or DEVICE).with_overrides(flat)


def _apply(joint: JointDescription, groups: Mapping[str, Mapping[str, Any]]) -> JointDescription:
    changes: dict[str, Any] = {}
    for group, values in groups.items():
        if group == "":
            allowed = {f.name for f in dataclasses.fields(JointDescription)} - {
                "name",
                "motor",
                "driver",
                "linkage",
                "provenance",
            }
            target = joint.name
        elif group in ("motor", "driver", "linkage"):
            sub = getattr(joint, group)
            allowed = {f.name for f in dataclasses.fields(sub) if f.init} - {"model", "provenance"}
            target = f"{joint.name}.{group}"
        else:
            raise DeviceError(
                f"{joint.name}.{group}: unknown group; expected motor, driver or linkage"
            )
        unknown = set(values) - allowed
        if unknown:
            raise DeviceError(
                f"{target}: unknown field(s) {sorted(unknown)}; known: {sorted(allowed)}"
            )
        if group == "":
            for key, value in values.items():
                if isinstance(getattr(joint, key), bool) and not isinstance(value, bool):
                    raise DeviceError(f"{target}.{key} must be true or false, got {value!r}")
            changes.update(values)
        else:
            try:
                changes[group] = dataclasses.replace(getattr(joint, group), **values)
            except TypeError as exc:  # pragma: no cover - guarded by `allowed`
                raise DeviceError(f"{target}: {exc}") from exc
    return dataclasses.replace(joint, **changes)


ANKLE = JointDescription(
    name="ankle",
    motor=ANKLE_MOTOR,
    driver=DRIVER,
    linkage=AnkleGuideBar(),
    spring_stiffness=3.0e4,
    tension_only=False,
    angle_min=math.radians(-16.0),
    angle_max=math.radians(27.0),
    velocity_limit=8.0,
    deflection_min=-0.020,
    deflection_max=0.020,
    nut_min=-0.040,
    nut_max=0.040,
    provenance={
        "geometry": "paper Table I (L3 = 68 mm, H1 = 83 mm) and Eqs. 15-17",
        "slider_home": "assumed: |AB| = 200 mm at nut 0 (shank-mounted screw)",
        "lead": "paper: 4 mm pitch, single start assumed (lead = pitch)",
        "screw_efficiency_forward": "secondary: ~90 % ball screw (Thomson Linear)",
        "screw_efficiency_backward": "assumed: 80 % (back-drivable; paper says self-locking)",
        "spring_stiffness": "paper: Spring 1 about 300 N/cm",
        "range": "paper Table I: -16 .. +27 deg",
        "velocity_limit": "assumed: 8 rad/s, 1.5-2x normal walking's peak ankle speed (3.8 rad/s"
        " Winter natural cadence, 5.2 rad/s Bovi 2011 S1: exo_pantoe_sim/data curves)",
        "counts_per_rev": "assumed: 512-line encoder, quadrature",
        "deflection limits": "assumed: +-20 mm (+-600 N)",
        "nut travel": "assumed: +-40 mm",
    },
)

TOE = JointDescription(
    name="toe",
    motor=TOE_MOTOR,
    driver=DRIVER,
    linkage=ToeLever(),
    spring_stiffness=1.8e4,
    tension_only=True,
    angle_min=0.0,
    angle_max=math.radians(90.0),
    velocity_limit=12.0,
    deflection_min=-0.020,
    deflection_max=0.035,
    nut_min=-0.035,
    nut_max=0.030,
    provenance={
        "geometry": "assumed: lever 20 mm, anchor 80 mm behind / 20 mm below the toe joint",
        "lead": "assumed: 4 mm like the ankle (the paper gives no toe pitch)",
        "screw_efficiency_forward": "secondary: ~90 % ball screw (Thomson Linear)",
        "screw_efficiency_backward": "assumed: 80 % (back-drivable)",
        "spring_stiffness": "paper: Spring 2 = four draw springs, 180 N/cm, tension only",
        "range": "paper Table I: 0 .. 90 deg",
        "counts_per_rev": "assumed: 512-line encoder, quadrature",
        "deflection limits": "assumed: -20 mm (slack, sensor range) .. +35 mm (630 N)",
        "nut travel": "assumed: -35 .. +30 mm (-35 mm relaxes Spring 2 at 90 deg)",
    },
)

DEVICE = DeviceDescription(ankle=ANKLE, toe=TOE)
