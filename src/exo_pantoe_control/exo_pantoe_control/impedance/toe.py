"""The toe schedule of the paper (Section III), pure.

"The toe joint is passive when bent, and active during TO": from heel off (HO) the toe bends up
(dorsiflexes) while the forefoot rolls; the motor *holds the nut*, so Spring 2 extends and stores
the energy of that bending. Just before the toe leaves the ground a push-off trigger fires (the
toe-angle peak, or a cycle percent: configurable) and the motor pulls through Spring 2: the
impedance set of PUSH_OFF then shapes a plantarflexing (negative) toe torque. In swing and in
early stance the toe goes back to neutral (its table entries; near-transparent in swing).

Modes:
- NEUTRAL: the phase's impedance set, like the ankle.
- HOLD: PUSH_OFF before the trigger: a motor-angle servo around the nut position latched at HO
  (the measured spring force is fed forward through the screw, so a back-drivable screw holds too).
- PUSH: PUSH_OFF after the trigger, until the phase leaves PUSH_OFF.
- RELEASE: from toe off, the nut is held again until Spring 2 is nearly relaxed (or a timeout):
  the spring then returns its energy to the toe as the toe comes back down, rather than
  unwinding into the motor. Then NEUTRAL (swing: near-transparent).
An UNKNOWN phase ends every mode at once (transparent).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from exo_pantoe_control.gait_phase.events import Phase

from .errors import ImpedanceError


class ToeMode(IntEnum):
    NEUTRAL = 0
    HOLD = 1
    PUSH = 2
    RELEASE = 3


# Modes in which the motor holds the nut (a motor-angle servo) instead of tracking a torque.
HOLDING_MODES: frozenset[ToeMode] = frozenset({ToeMode.HOLD, ToeMode.RELEASE})


TRIGGERS: tuple[str, ...] = ("angle_peak", "cycle_percent")


@dataclass(frozen=True)
class ToeTriggerParams:
    trigger: str  # "angle_peak" | "cycle_percent"
    cycle_percent: float  # fire at this cycle percent inside HO->TO [%]
    peak_drop: float  # fire once the toe angle fell this far below its peak in HO->TO [rad]
    min_peak_angle: float  # ignore peaks smaller than this (noise, a toe that never bent) [rad]
    release_force: float = 5.0  # RELEASE ends once Spring 2 is down to this force [N]
    release_timeout: float = 0.15  # ... or after this long in swing [s]

    def __post_init__(self) -> None:
        if self.trigger not in TRIGGERS:
            raise ImpedanceError(f"toe.trigger: {self.trigger!r} is not one of {TRIGGERS}")


class ToeSchedule:
    """Decides the toe mode per sample; owns the push-off trigger and the latched hold angle."""

    def __init__(self, params: ToeTriggerParams) -> None:
        self.params = params
        self.mode = ToeMode.NEUTRAL
        self.hold_motor_angle = 0.0
        self._peak = -math.inf

        self._release_start = 0.0

    def reset(self) -> None:
        self.mode = ToeMode.NEUTRAL
        self._peak = -math.inf

    def update(
        self,
        phase: Phase,
        toe_angle: float,
        motor_angle: float,
        cycle_percent: float,
        *,
        spring_force: float = 0.0,
        time: float = 0.0,
    ) -> ToeMode:
        if phase == Phase.SWING and self.mode in (ToeMode.HOLD, ToeMode.PUSH):
            # Toe off: hold the nut again, so that Spring 2 gives its energy back to the toe
            # as it comes down, instead of unwinding into the motor.
            self.mode = ToeMode.RELEASE
            self.hold_motor_angle = motor_angle
            self._release_start = time
        if self.mode == ToeMode.RELEASE and phase == Phase.SWING:
            p = self.params
            if spring_force > p.release_force and time - self._release_start < p.release_timeout:
                return self.mode
        if phase != Phase.PUSH_OFF:
            self.mode = ToeMode.NEUTRAL
            self._peak = -math.inf
            return self.mode
        if self.mode == ToeMode.NEUTRAL:  # heel off just happened: latch the nut where it is
            self.mode = ToeMode.HOLD
            self.hold_motor_angle = motor_angle
            self._peak = toe_angle
        if self.mode == ToeMode.HOLD and self._fires(toe_angle, cycle_percent):
            self.mode = ToeMode.PUSH
        return self.mode

    def _fires(self, toe_angle: float, cycle_percent: float) -> bool:
        p = self.params
        if p.trigger == "cycle_percent":
            # An unknown cycle percent never fires: the toe then stays held (passive) to TO.
            return math.isfinite(cycle_percent) and cycle_percent >= p.cycle_percent
        self._peak = max(self._peak, toe_angle)
        return self._peak >= p.min_peak_angle and toe_angle <= self._peak - p.peak_drop


@dataclass(frozen=True)
class HoldServo:
    """Motor-angle servo that holds the nut: current = kp (angle_hold - angle) - kd velocity."""

    kp: float  # [A/rad]
    kd: float  # [A s/rad]
    current_limit: float  # total hold current bound [A]

    def terms(
        self, hold_angle: float, motor_angle: float, motor_velocity: float
    ) -> tuple[float, float]:
        """(proportional, damping) current [A]."""
        return self.kp * (hold_angle - motor_angle), -self.kd * motor_velocity
