"""Controller parameters: one spec list per joint drives the node's declarations, the live
validation and `ControllerParams.from_mapping` (pure; errors name the field and its range).

Names are flat and dotted, as ROS 2 turns nested YAML maps into parameter names
(`push_off.stiffness_per_kg`). Impedance values are *per kg of body mass* and are multiplied by
`body_mass` and `assistance` (k = assistance x body_mass x stiffness_per_kg, same for damping and
feedforward): the table says what a biological ankle does per kg, `assistance` what share of it
the device supplies. The ankle defaults and their derivation: docs/controllers.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from exo_pantoe_control.common.params import ParamSpec, validate
from exo_pantoe_control.gait_phase.events import Phase

from .errors import ControllerParameterError
from .force_loop import ForceLoopGains
from .law import ImpedanceSet
from .toe import TRIGGERS, HoldServo, ToeTriggerParams

JOINT_NAMES: tuple[str, ...] = ("ankle", "toe")
# Parameter prefix of each gait phase's impedance entry.
PHASE_KEYS: dict[Phase, str] = {
    Phase.LOADING: "loading",
    Phase.MID_STANCE: "mid_stance",
    Phase.TERMINAL_STANCE: "terminal_stance",
    Phase.PUSH_OFF: "push_off",
    Phase.SWING: "swing",
}

# Per-kg impedance defaults (k [N m/(rad kg)], b [N m s/(rad kg)], theta_eq [rad],
# feedforward [N m/kg]) before assistance. Ankle: normative quasi-stiffness 5.1 (mid-stance) and
# 2.2 (push-off) N m/(kg rad) from the shipped normative curves (impedance_references.md), with
# the equilibrium angles that fit the normative moment in each phase (least squares over the
# phase; docs/controllers.md). Toe: no published MTP impedance exists; in stance a small preload
# keeps Spring 2 taut so the held nut stores energy from the first degree of bending, and the
# push-off entry is our choice (pulls the toe towards 0 rad with a plantarflexing feedforward).
ANKLE_TABLE: dict[str, tuple[float, float, float, float]] = {
    "loading": (1.0, 0.02, 0.0, 0.0),
    "mid_stance": (5.1, 0.02, 0.0, 0.0),
    "terminal_stance": (5.1, 0.02, 0.045, 0.0),
    "push_off": (2.2, 0.01, 0.387, 0.0),
    "swing": (0.1, 0.005, 0.0, 0.0),
}
TOE_TABLE: dict[str, tuple[float, float, float, float]] = {
    "loading": (0.0, 0.0, 0.0, -0.001),
    "mid_stance": (0.0, 0.0, 0.0, -0.001),
    "terminal_stance": (0.0, 0.0, 0.0, -0.001),
    "push_off": (0.0, 0.0, 0.0, -0.02),
    "swing": (0.0, 0.0, 0.0, -0.001),
}

# Joint-specific defaults of the scalar parameters: (ankle, toe).
_JOINT_DEFAULTS: dict[str, tuple[float, float]] = {
    "assistance": (0.1, 1.0),
    "torque_limit": (20.0, 3.0),
    "force_loop.kp": (0.02, 0.02),
    "force_loop.ki": (1.0, 1.0),
    "force_loop.kd": (0.0012, 0.0012),
    "force_loop.derivative_cutoff_hz": (150.0, 150.0),
    "force_loop.integrator_limit": (1.0, 0.5),
    "force_loop.current_limit": (8.0, 3.0),
    "force_loop.slack_force": (0.0, 1.0),
    "force_loop.slack_damping": (0.0, 0.002),
}


def specs(joint: str) -> list[ParamSpec]:
    """The parameter specs of `joint`'s controller, with that joint's defaults."""
    if joint not in JOINT_NAMES:
        raise ControllerParameterError(f"joint: {joint!r} is not one of {JOINT_NAMES}")
    j = JOINT_NAMES.index(joint)

    def d(name: str) -> float:
        return _JOINT_DEFAULTS[name][j]

    out = [
        ParamSpec(
            "clock",
            "realtime",
            "clock mode",
            choices=("realtime", "lockstep"),
            read_only=True,
        ),
        ParamSpec(
            "phase_stale_ticks",
            50,
            "realtime: phase older than this many ticks -> transparent [ticks]",
            min=1,
            max=100_000,
        ),
        ParamSpec(
            "nominal_period",
            0.001,
            "tick period assumed for the first sample [s]",
            min=1e-5,
            max=0.1,
        ),
        ParamSpec("body_mass", 75.0, "wearer's body mass [kg]", min=20.0, max=250.0),
        ParamSpec(
            "assistance",
            d("assistance"),
            "share of the per-kg table the device supplies [-]",
            min=0.0,
            max=1.5,
        ),
        ParamSpec("blend_time", 0.03, "parameter blend at a phase change [s]", min=0.0, max=0.5),
        ParamSpec(
            "torque_limit",
            d("torque_limit"),
            "|desired joint torque| bound [N m]",
            min=0.0,
            max=200.0,
        ),
        ParamSpec("force_loop.kp", d("force_loop.kp"), "proportional gain [A/N]", min=0.0, max=1.0),
        ParamSpec(
            "force_loop.ki", d("force_loop.ki"), "integral gain [A/(N s)]", min=0.0, max=100.0
        ),
        ParamSpec("force_loop.kd", d("force_loop.kd"), "derivative gain [A s/N]", min=0.0, max=0.1),
        ParamSpec(
            "force_loop.derivative_cutoff_hz",
            d("force_loop.derivative_cutoff_hz"),
            "derivative filter cut-off [Hz]",
            min=1.0,
            max=1000.0,
        ),
        ParamSpec(
            "force_loop.integrator_limit",
            d("force_loop.integrator_limit"),
            "bound on the integral current [A]",
            min=0.0,
            max=20.0,
        ),
        ParamSpec(
            "force_loop.current_limit",
            d("force_loop.current_limit"),
            "controller current set-point bound [A]",
            min=0.0,
            max=20.0,
        ),
        ParamSpec(
            "force_loop.screw_feedforward",
            1.0,
            "share of the screw-load feedforward [-]",
            min=0.0,
            max=1.5,
        ),
        ParamSpec(
            "force_loop.friction_feedforward",
            1.0,
            "share of the friction feedforward [-]",
            min=0.0,
            max=1.5,
        ),
        ParamSpec(
            "force_loop.friction_velocity",
            5.0,
            "motor speed scale of the friction feedforward's tanh [rad/s]",
            min=0.01,
            max=1000.0,
        ),
    ]
    out += [
        ParamSpec(
            "force_loop.slack_force",
            d("force_loop.slack_force"),
            "tension-only spring: slack below this force, no integral then (0 = off) [N]",
            min=0.0,
            max=100.0,
        ),
        ParamSpec(
            "force_loop.slack_damping",
            d("force_loop.slack_damping"),
            "motor-velocity damping while slack [A s/rad]",
            min=0.0,
            max=1.0,
        ),
    ]
    table = ANKLE_TABLE if joint == "ankle" else TOE_TABLE
    for key, (k, b, eq, ff) in table.items():
        out += [
            ParamSpec(
                f"{key}.stiffness_per_kg", k, f"{key}: k per kg [N m/(rad kg)]", min=0.0, max=20.0
            ),
            ParamSpec(
                f"{key}.damping_per_kg", b, f"{key}: b per kg [N m s/(rad kg)]", min=0.0, max=1.0
            ),
            ParamSpec(f"{key}.equilibrium_angle", eq, f"{key}: theta_eq [rad]", min=-1.6, max=1.6),
            ParamSpec(
                f"{key}.feedforward_per_kg",
                ff,
                f"{key}: feedforward per kg [N m/kg]",
                min=-2.0,
                max=2.0,
            ),
        ]
    if joint == "toe":
        out += [
            ParamSpec(
                "toe.trigger", "cycle_percent", "push-off trigger inside HO->TO", choices=TRIGGERS
            ),
            ParamSpec(
                "toe.cycle_percent", 58.0, "cycle_percent trigger point [%]", min=0.0, max=100.0
            ),
            ParamSpec(
                "toe.peak_drop",
                0.02,
                "angle_peak trigger: drop below the peak [rad]",
                min=0.0,
                max=0.5,
            ),
            ParamSpec(
                "toe.min_peak_angle",
                0.08,
                "angle_peak trigger: smallest peak that counts [rad]",
                min=0.0,
                max=1.6,
            ),
            ParamSpec(
                "toe.hold_kp", 0.5, "nut hold servo gain [A/rad of motor angle]", min=0.0, max=50.0
            ),
            ParamSpec("toe.hold_kd", 0.01, "nut hold servo damping [A s/rad]", min=0.0, max=5.0),
            ParamSpec(
                "toe.release_force",
                5.0,
                "after toe off the nut stays held until Spring 2 is down to this force [N]",
                min=0.0,
                max=500.0,
            ),
            ParamSpec(
                "toe.release_timeout",
                0.15,
                "... or for at most this long [s]",
                min=0.0,
                max=1.0,
            ),
            ParamSpec(
                "toe.hold_current_limit",
                1.2,
                "hold current bound: above it a back-drivable screw slips, so the motor "
                "stays inside its rating [A]",
                min=0.0,
                max=20.0,
            ),
        ]
    return out


def flatten(mapping: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested YAML-style maps -> dotted names (what ROS 2 does with a params file)."""
    out: dict[str, Any] = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


def cross_checks(values: Mapping[str, Any]) -> list[str]:
    """Checks that involve more than one field (also run on live changes)."""
    errors: list[str] = []
    il = values.get("force_loop.integrator_limit")
    cl = values.get("force_loop.current_limit")
    if isinstance(il, float) and isinstance(cl, float) and il > cl:
        errors.append(
            f"force_loop.integrator_limit: {il!r} must not exceed force_loop.current_limit ({cl!r})"
        )
    return errors


@dataclass(frozen=True)
class ControllerParams:
    joint: str
    values: Mapping[str, Any]  # every spec name -> validated value

    @classmethod
    def from_mapping(cls, joint: str, mapping: Mapping[str, Any] | None = None) -> ControllerParams:
        """Defaults overlaid with `mapping` (flat or nested); raises ControllerParameterError
        naming each bad field and its range, and each unknown name."""
        spec_list = specs(joint)
        given = flatten(mapping or {})
        known = {s.name for s in spec_list}
        errors = [
            f"{name}: unknown parameter of {joint}_controller"
            for name in given
            if name not in known
        ]
        errors += validate(spec_list, given)
        merged: dict[str, Any] = {s.name: s.default for s in spec_list}
        merged.update(given)
        for s in spec_list:  # ints where floats are expected are fine (YAML "1" vs "1.0")
            if isinstance(s.default, float) and isinstance(merged[s.name], int):
                merged[s.name] = float(merged[s.name])
        if not errors:
            errors += cross_checks(merged)
        if errors:
            raise ControllerParameterError("; ".join(errors))
        return cls(joint, merged)

    def replace(self, changes: Mapping[str, Any]) -> ControllerParams:
        return ControllerParams.from_mapping(self.joint, {**self.values, **changes})

    def __getitem__(self, name: str) -> Any:
        return self.values[name]

    def phase_set(self, phase: Phase) -> ImpedanceSet:
        """The phase's impedance in absolute units, times body mass and assistance."""
        key = PHASE_KEYS[phase]
        gain = self["assistance"] * self["body_mass"]
        return ImpedanceSet(
            self[f"{key}.stiffness_per_kg"],
            self[f"{key}.damping_per_kg"],
            self[f"{key}.equilibrium_angle"],
            self[f"{key}.feedforward_per_kg"],
        ).scaled(gain)

    def force_loop_gains(self) -> ForceLoopGains:
        return ForceLoopGains(
            kp=self["force_loop.kp"],
            ki=self["force_loop.ki"],
            kd=self["force_loop.kd"],
            derivative_cutoff_hz=self["force_loop.derivative_cutoff_hz"],
            integrator_limit=self["force_loop.integrator_limit"],
            current_limit=self["force_loop.current_limit"],
            screw_feedforward=self["force_loop.screw_feedforward"],
            friction_feedforward=self["force_loop.friction_feedforward"],
            friction_velocity=self["force_loop.friction_velocity"],
            slack_force=self["force_loop.slack_force"],
            slack_damping=self["force_loop.slack_damping"],
        )

    def toe_trigger(self) -> ToeTriggerParams:
        return ToeTriggerParams(
            trigger=self["toe.trigger"],
            cycle_percent=self["toe.cycle_percent"],
            peak_drop=self["toe.peak_drop"],
            min_peak_angle=self["toe.min_peak_angle"],
            release_force=self["toe.release_force"],
            release_timeout=self["toe.release_timeout"],
        )

    def hold_servo(self) -> HoldServo:
        return HoldServo(
            kp=self["toe.hold_kp"],
            kd=self["toe.hold_kd"],
            current_limit=self["toe.hold_current_limit"],
        )

    @property
    def torque_bounds(self) -> tuple[float, float]:
        """Desired-torque bounds; Spring 2 acts in tension only, so the toe's is <= 0."""
        limit = float(self["torque_limit"])
        high = 0.0 if self.joint == "toe" else limit
        if not math.isfinite(limit):
            raise ControllerParameterError(f"torque_limit: must be finite, got {limit!r}")
        return -limit, high


_FILE_HEADER = {
    "ankle": """\
# ankle_controller: every parameter with its default (docs/controllers.md explains each).
# Impedance entries are per kg of body mass and are multiplied by body_mass x assistance:
# k = assistance * body_mass * stiffness_per_kg (same for damping and feedforward). Angles in rad,
# ankle + = plantarflexion. The node refuses any value outside its range, naming the field; live
# changes are validated the same way and blend in over blend_time.
""",
    "toe": """\
# toe_controller: every parameter with its default (docs/controllers.md explains each).
# The paper's toe: held (passive, Spring 2 stores energy) from heel off, active push-off from the
# trigger to toe off, nut held again after toe off until Spring 2 has given its energy back, then
# neutral. Spring 2 pulls only: desired toe torque <= 0. Values per kg x body_mass x assistance.
""",
}


def render_params_file(joint: str) -> str:
    """The shipped params/<joint>_controller.yaml (a test keeps the file equal to this)."""
    lines = [_FILE_HEADER[joint].rstrip(), f"{joint}_controller:", "  ros__parameters:"]
    for s in specs(joint):
        v = s.default
        if isinstance(v, bool):
            text = "true" if v else "false"
        else:
            text = repr(v) if isinstance(v, float) else str(v)
        if s.choices:
            allowed = " (" + " | ".join(str(c) for c in s.choices) + ")"
        elif s.min is not None and s.max is not None:
            allowed = f" [{s.min:g}, {s.max:g}]"
        else:
            allowed = ""
        entry = f"    {s.name}: {text}"
        lines.append(f"{entry:<46}  # {s.description}{allowed}")
    return "\n".join(lines) + "\n"
