"""Parameters of the simulated wearer and the speed model (see docs/wearer.md).

Validation names the field and its allowed range (`WearerParameterError`). The speed model
(stride time, stance fraction, GRF and moment amplitude against speed) is stated here with the
source or the word "assumption" beside each number.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from exo_pantoe_sim.foot import (
    ANKLE_FROM_HEEL,
    ANKLE_HEIGHT,
    TOE_JOINT_FROM_HEEL,
    TOE_SEGMENT_LENGTH,
)
from exo_pantoe_sim.gait_data import REFERENCE_SPEED, REFERENCE_STRIDE_TIME, TOE_OFF
from exo_pantoe_sim.wearer_errors import WearerParameterError

JOINT_NAMES = ("ankle", "toe")

# --- Speed model (assumptions, see docs/wearer.md) --------------------------------------------
CADENCE_EXPONENT = 0.5  # stride frequency ~ speed^0.5 (stride length and cadence share the rise)
STANCE_SLOPE_PER_MPS = -0.04  # stance fraction falls 4 % of the cycle per m/s ...
STANCE_RANGE = (0.60, 0.66)  # ... clipped here (also keeps the phase warp monotonic)
GRF_DEVIATION_EXPONENT = 2.0  # GRF peaks/valley depart from 1 BW ~ speed^2 ...
# ... with the gain sigma clipped so that G0 -> G stays monotonic on 0..1.2 BW (below ~0.72 m/s
# the shape stops flattening, above ~1.68 m/s the peaks stop growing).
GRF_GAIN_RANGE = (0.35, 1.9)
MOMENT_EXPONENT = 0.3  # ankle moment amplitude ~ speed^0.3

# --- Anthropometry (Winter, Biomechanics and Motor Control of Human Movement, Table 4.1) ------
FOOT_MASS_FRACTION = 0.0145  # foot mass / body mass
FOOT_GYRATION_PROXIMAL = 0.690  # radius of gyration about the ankle / segment length
# Winter's foot segment is lateral malleolus -> 2nd metatarsal head; from Table I:
FOOT_SEGMENT_LENGTH = math.hypot(TOE_JOINT_FROM_HEEL - ANKLE_FROM_HEEL, ANKLE_HEIGHT)  # 0.144 m
TOE_MASS_FRACTION_OF_FOOT = 0.1  # assumption: phalanges ~ 10 % of the foot mass

# Parameter ranges: (low, high) per numeric field, used by validation and in error messages.
RANGES: dict[str, tuple[float, float]] = {
    "body_mass": (30.0, 200.0),
    "speed": (0.4, 2.0),
    "stride_cv": (0.0, 0.1),
    "amplitude_cv": (0.0, 0.2),
    "ankle_stiffness": (0.0, 5000.0),
    "ankle_damping": (0.0, 100.0),
    "toe_stiffness": (0.0, 1000.0),
    "toe_damping": (0.0, 20.0),
}
CADENCE_RANGE = (60.0, 160.0)  # steps/min, or 0 = from the speed relation


def nominal_stride_time(speed: float) -> float:
    """Stride time [s] at a speed [m/s]: S1's 1.091 s at 1.22 m/s, frequency ~ speed^0.5."""
    return REFERENCE_STRIDE_TIME * (REFERENCE_SPEED / speed) ** CADENCE_EXPONENT


def stance_fraction(speed: float) -> float:
    """Stance time / stride time at a speed: S1's 0.632 at 1.22 m/s, -0.04 per m/s, clipped."""
    s = TOE_OFF + STANCE_SLOPE_PER_MPS * (speed - REFERENCE_SPEED)
    return min(max(s, STANCE_RANGE[0]), STANCE_RANGE[1])


@dataclass(frozen=True)
class WearerParams:
    """The simulated wearer. Defaults: the paper's subject walking at 1.1 m/s.

    Joint impedance defaults (assumptions, stated in docs/wearer.md): ankle K = 400 N m/rad,
    about the normative mid-stance quasi-stiffness (5.1 N m/(kg rad), impedance_references.md)
    at 75 kg and above the 170-290 N m/rad of Sup et al. 2009's stance impedances ("stiff by
    default"); B = 3 N m s/rad (damping ratio ~0.7 with the foot inertia). Toe K = 20 N m/rad,
    B = 0.1 N m s/rad: no published toe impedance exists; chosen soft, damping ratio ~0.7.
    stride_cv: coefficient of variation of the stride time; amplitude_cv: of the stride's moment
    demand and vertical-GRF gain (both seeded). speed_schedule: (time s, speed m/s) breakpoints,
    piecewise-linear, held before the first and after the last; empty = constant `speed`.
    cadence: steps/min at `speed` (0 = from the speed relation: 104.5 at 1.1 m/s); under a
    schedule the stride frequency still scales as speed^0.5 from there.
    """

    body_mass: float = 75.0
    speed: float = 1.1
    speed_schedule: tuple[tuple[float, float], ...] = ()
    cadence: float = 0.0
    stride_cv: float = 0.02
    amplitude_cv: float = 0.03
    ankle_stiffness: float = 400.0
    ankle_damping: float = 3.0
    toe_stiffness: float = 20.0
    toe_damping: float = 0.1
    free_limb: bool = False

    def __post_init__(self) -> None:
        for name, (lo, hi) in RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise WearerParameterError(
                    f"{name} must be a number in [{lo}, {hi}], got {value!r}"
                )
            if not (math.isfinite(value) and lo <= value <= hi):
                raise WearerParameterError(f"{name} must be in [{lo}, {hi}], got {value!r}")
        if not isinstance(self.free_limb, bool):
            raise WearerParameterError(f"free_limb must be a bool, got {self.free_limb!r}")
        if isinstance(self.cadence, bool) or not isinstance(self.cadence, int | float):
            raise WearerParameterError(f"cadence must be a number, got {self.cadence!r}")
        if not (self.cadence == 0.0 or CADENCE_RANGE[0] <= self.cadence <= CADENCE_RANGE[1]):
            raise WearerParameterError(
                f"cadence must be 0 (from speed) or in [{CADENCE_RANGE[0]}, {CADENCE_RANGE[1]}] "
                f"steps/min, got {self.cadence!r}"
            )
        lo, hi = RANGES["speed"]
        last_t = -math.inf
        for i, point in enumerate(self.speed_schedule):
            if len(point) != 2:
                raise WearerParameterError(
                    f"speed_schedule[{i}] must be a (time s, speed m/s) pair, got {point!r}"
                )
            t, v = point
            if not (math.isfinite(t) and t >= 0.0 and t > last_t):
                raise WearerParameterError(
                    f"speed_schedule[{i}] time must be >= 0 and increasing, got {t!r}"
                )
            if not (math.isfinite(v) and lo <= v <= hi):
                raise WearerParameterError(
                    f"speed_schedule[{i}] speed must be in [{lo}, {hi}] m/s, got {v!r}"
                )
            last_t = t

    def limb_inertia(self, joint: str) -> float:
        """Wearer segment inertia about the joint [kg m^2]; 0 in free-limb mode (no wearer).

        ankle: the foot about the ankle, Winter's foot (mass 0.0145 M, radius of gyration 0.690
        of the segment length about the proximal end) with the segment length from Table I
        (ankle to toe joint, 0.144 m): 0.0108 kg m^2 at 75 kg. toe: the phalanges about the
        toe joint as a uniform rod of Table I's 79 mm, mass 10 % of the foot (assumption):
        2.3e-4 kg m^2 at 75 kg.
        """
        check_joint(joint)
        if self.free_limb:
            return 0.0
        foot_mass = FOOT_MASS_FRACTION * self.body_mass
        if joint == "ankle":
            return foot_mass * (FOOT_GYRATION_PROXIMAL * FOOT_SEGMENT_LENGTH) ** 2
        toe_mass = TOE_MASS_FRACTION_OF_FOOT * foot_mass
        return toe_mass * TOE_SEGMENT_LENGTH**2 / 3.0

    def nominal_stride_time(self, speed: float) -> float:
        """Stride time [s] before variability at a speed, honouring `cadence` if set."""
        if self.cadence == 0.0:
            return nominal_stride_time(speed)
        return 120.0 / self.cadence * (self.speed / speed) ** CADENCE_EXPONENT

    def speed_at(self, t: float) -> float:
        """Scheduled speed at time t: piecewise-linear, held outside the breakpoints."""
        sched = self.speed_schedule
        if not sched:
            return self.speed
        if t <= sched[0][0]:
            return sched[0][1]
        if t >= sched[-1][0]:
            return sched[-1][1]
        i = bisect.bisect_right(sched, t, key=lambda point: point[0])
        (t0, v0), (t1, v1) = sched[i - 1], sched[i]
        return v0 + (v1 - v0) * (t - t0) / (t1 - t0)

    @classmethod
    def from_mapping(cls, m: Mapping[str, Any]) -> WearerParams:
        """Build from a parameter mapping (unknown keys and bad values raise, naming the key).

        `speed_schedule` may be a sequence of pairs or a flat [t0, v0, t1, v1, ...] list (the
        form a ROS double-array parameter takes).
        """
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(m) - known)
        if unknown:
            raise WearerParameterError(
                f"unknown wearer parameter(s) {unknown}; allowed: {sorted(known)}"
            )
        kwargs: dict[str, Any] = {}
        for key, value in m.items():
            if key == "free_limb":
                if not isinstance(value, bool):
                    raise WearerParameterError(f"free_limb must be a bool, got {value!r}")
                kwargs[key] = value
            elif key == "speed_schedule":
                kwargs[key] = parse_schedule(value)
            else:
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise WearerParameterError(f"{key} must be a number, got {value!r}")
                kwargs[key] = float(value)
        return cls(**kwargs)


def parse_schedule(value: Any) -> tuple[tuple[float, float], ...]:
    try:
        items = list(value)
        if items and all(isinstance(x, int | float) and not isinstance(x, bool) for x in items):
            if len(items) % 2:
                raise WearerParameterError(
                    f"speed_schedule as a flat list needs an even length, got {len(items)}"
                )
            return tuple((float(items[i]), float(items[i + 1])) for i in range(0, len(items), 2))
        return tuple((float(t), float(v)) for t, v in items)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, WearerParameterError):
            raise
        raise WearerParameterError(
            f"speed_schedule must be (time s, speed m/s) pairs, got {value!r}"
        ) from exc


def check_joint(joint: str) -> None:
    if joint not in JOINT_NAMES:
        raise WearerParameterError(f"joint must be one of {JOINT_NAMES}, got {joint!r}")
