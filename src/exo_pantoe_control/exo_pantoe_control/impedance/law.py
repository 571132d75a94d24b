"""The phase-scheduled impedance law, pure: tau = k (theta_eq - theta) - b theta_dot + tau_ff.

Per joint and per gait phase an `ImpedanceSet` holds stiffness k [N m/rad], damping
b [N m s/rad], equilibrium angle theta_eq [rad] and a feedforward torque [N m], in the joint's own
sign convention (ankle + = plantarflexion, toe + = toe dorsiflexion). When the target set changes
(a phase boundary, a live parameter change, going transparent) a `Blender` moves the parameters
linearly in time from the values in force at that instant to the new ones over `blend_time`
(linear in k, k theta_eq, b and feedforward, so the torque is the same linear blend of the two
laws). Since theta and theta_dot are continuous, the desired torque is then continuous too: it
never jumps, whatever the two sets are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ImpedanceError


@dataclass(frozen=True, slots=True)
class ImpedanceSet:
    stiffness: float  # k [N m/rad], >= 0
    damping: float  # b [N m s/rad], >= 0
    equilibrium_angle: float  # theta_eq [rad]
    feedforward_torque: float = 0.0  # [N m]

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping", "equilibrium_angle", "feedforward_torque"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ImpedanceError(f"ImpedanceSet.{name}: must be finite, got {value!r}")
        if self.stiffness < 0.0:
            raise ImpedanceError(f"ImpedanceSet.stiffness: must be >= 0, got {self.stiffness}")
        if self.damping < 0.0:
            raise ImpedanceError(f"ImpedanceSet.damping: must be >= 0, got {self.damping}")

    def torque(self, angle: float, velocity: float) -> float:
        """Desired joint torque [N m] at joint angle [rad] and velocity [rad/s]."""
        return (
            self.stiffness * (self.equilibrium_angle - angle)
            - self.damping * velocity
            + self.feedforward_torque
        )

    def scaled(self, gain: float) -> ImpedanceSet:
        """k, b and feedforward times `gain` (assistance x body mass); theta_eq unchanged."""
        if not (math.isfinite(gain) and gain >= 0.0):
            raise ImpedanceError(f"scale gain: must be finite and >= 0, got {gain!r}")
        return ImpedanceSet(
            self.stiffness * gain,
            self.damping * gain,
            self.equilibrium_angle,
            self.feedforward_torque * gain,
        )


# Zero interaction torque: what UNKNOWN or stale phases blend to.
TRANSPARENT = ImpedanceSet(0.0, 0.0, 0.0, 0.0)


def lerp_sets(a: ImpedanceSet, b: ImpedanceSet, w: float) -> ImpedanceSet:
    """Blend at weight w in [0, 1], linear in k, k theta_eq, b and feedforward, so the torque
    itself is exactly (1 - w) tau_a + w tau_b at any state (no overshoot between the two)."""
    v = 1.0 - w
    k = v * a.stiffness + w * b.stiffness
    moment = v * a.stiffness * a.equilibrium_angle + w * b.stiffness * b.equilibrium_angle
    eq = moment / k if k > 0.0 else v * a.equilibrium_angle + w * b.equilibrium_angle
    return ImpedanceSet(
        k,
        v * a.damping + w * b.damping,
        eq,
        v * a.feedforward_torque + w * b.feedforward_torque,
    )


def holding_set(torque: float) -> ImpedanceSet:
    """A set whose torque is `torque` whatever the state: the start of a blend out of a mode
    that was not an impedance (the toe's held nut)."""
    return ImpedanceSet(0.0, 0.0, 0.0, torque)


class Blender:
    """Linear-in-time blend from the set in force to a new target (see module docstring)."""

    def __init__(self, initial: ImpedanceSet, blend_time: float) -> None:
        if not (math.isfinite(blend_time) and blend_time >= 0.0):
            raise ImpedanceError(f"blend_time: must be >= 0 s, got {blend_time!r}")
        self.blend_time = blend_time
        self._start = initial
        self._target = initial
        self._t0 = -math.inf

    @property
    def target(self) -> ImpedanceSet:
        return self._target

    def weight(self, time: float) -> float:
        """Progress of the blend at `time` [s], 0..1."""
        if self.blend_time <= 0.0:
            return 1.0
        return min(1.0, max(0.0, (time - self._t0) / self.blend_time))

    def value(self, time: float) -> ImpedanceSet:
        w = self.weight(time)
        if w >= 1.0:
            return self._target
        return lerp_sets(self._start, self._target, w)

    def retarget(self, target: ImpedanceSet, time: float) -> None:
        """Blend from what is in force at `time` to `target`; no-op when unchanged."""
        # identity first: the per-tick case, without comparing four fields
        if target is self._target or target == self._target:
            return
        self._start = self.value(time)
        self._target = target
        self._t0 = time

    def restart_from(self, start: ImpedanceSet, target: ImpedanceSet, time: float) -> None:
        """Blend from an explicit `start` (e.g. `holding_set(measured torque)`)."""
        self._start = start
        self._target = target
        self._t0 = time

    def reset(self, value: ImpedanceSet) -> None:
        self._start = value
        self._target = value
        self._t0 = -math.inf


def clamp(value: float, low: float, high: float) -> tuple[float, bool]:
    """(value clipped to [low, high], whether it was clipped)."""
    if value < low:
        return low, True
    if value > high:
        return high, True
    return value, False
