"""The safety layer: the last stage between controllers and the backend (DESIGN.md "Safety lives
in the last stage"). Pure: time, feedback and requests come in as arguments.

Per tick and joint, `apply()` turns the newest request into the set-point the backend gets:
  1. a new request is validated (mode, finite, |current| <= reject_current, not answering the
     future); a bad one is rejected, counted, and the joint is open-circuited this tick;
  2. the winding temperature is advanced on the *measured* current;
  3. while enabled: velocity / spring over-deflection and the watchdog latch their faults;
  4. no current unless enabled (HAL ACTIVE), expected, and free of latched faults;
  5. the set-point is clipped to the (thermally derated) current limit;
  6. near or past a range-of-motion end, current whose joint torque drives further past it is
     cut (+ current -> + spring force -> joint torque of the sign of the moment arm); current
     that drives back is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

from exo_pantoe_control.hardware.backend import JointCommand

from .errors import ResetRefusedError
from .estop import EStop
from .limits import JointSafetyLimits
from .status import LATCHED_FAULTS, Status
from .thermal import ThermalModel
from .watchdog import Watchdog

MODE_DISABLED = 0  # = MotorCommand.MODE_DISABLED
MODE_CURRENT = 1  # = MotorCommand.MODE_CURRENT
OPEN_CIRCUIT = JointCommand(current=None)

# Plain ints on the per-tick path: IntFlag arithmetic costs microseconds per operation.
_ENABLED = int(Status.ENABLED)
_FAULT_WATCHDOG = int(Status.FAULT_WATCHDOG)
_FAULT_ESTOP = int(Status.FAULT_ESTOP)
_FAULT_LIMIT = int(Status.FAULT_LIMIT)
_LIMIT_CURRENT = int(Status.LIMIT_CURRENT)
_LIMIT_THERMAL = int(Status.LIMIT_THERMAL)
_LIMIT_ROM = int(Status.LIMIT_ROM)
_COMMAND_REJECTED = int(Status.COMMAND_REJECTED)
_DISABLED_BY_CONFIG = int(Status.DISABLED_BY_CONFIG)
_LATCHED = int(LATCHED_FAULTS)
# Status(bits) by value: the enum call costs ~0.3 us; a few distinct values ever occur.
_STATUS_CACHE: dict[int, Status] = {}


def _status(bits: int) -> Status:
    status = _STATUS_CACHE.get(bits)
    if status is None:
        status = _STATUS_CACHE[bits] = Status(bits)
    return status


@dataclass(frozen=True, slots=True)
class CommandRequest:
    """A controller's answer, as the HAL received it."""

    mode: int  # MODE_DISABLED | MODE_CURRENT
    current: float  # [A], ignored when DISABLED
    answered_time: float  # HAL time of the sample it answers [s]; inf/NaN = unknown tick


class JointReadings(Protocol):
    """What the safety layer reads of the newest sample (calibrated, derived): JointFeedback,
    or any record with these fields. The HAL passes its JointSample itself, which has them all,
    rather than copying six of them into a JointFeedback per joint and tick."""

    @property
    def joint_angle(self) -> float: ...  # [rad]
    @property
    def joint_velocity(self) -> float: ...  # [rad/s]
    @property
    def spring_deflection(self) -> float: ...  # [m]
    @property
    def moment_arm(self) -> float: ...  # joint torque per spring force [m], signed
    @property
    def motor_current(self) -> float: ...  # measured [A]
    @property
    def winding_temperature(self) -> float: ...  # the backend's estimate [K], NaN if none


@dataclass(frozen=True, slots=True)
class JointFeedback:
    """What the safety layer looks at, from the newest sample (calibrated, derived)."""

    joint_angle: float  # [rad]
    joint_velocity: float  # [rad/s]
    spring_deflection: float  # [m]
    moment_arm: float  # joint torque per spring force [m], signed
    motor_current: float  # measured [A]
    winding_temperature: float = math.nan  # the backend's estimate [K], NaN if it has none


@dataclass(frozen=True, slots=True)
class SafetyOutcome:
    command: JointCommand  # what the backend is to hold
    status: Status  # latched faults + ENABLED + this tick's limit/reject bits
    current_limit: float  # in force this tick after thermal derating [A]


@dataclass
class _JointState:
    limits: JointSafetyLimits
    thermal: ThermalModel
    watchdog: Watchdog
    expected: bool
    held: CommandRequest | None = None
    latched: int = 0  # Status bits
    reasons: dict[Status, str] = field(default_factory=dict)
    last_feedback: JointReadings | None = None
    last_time: float = math.nan
    rejected: int = 0
    watchdog_trips: int = 0
    limit_trips: int = 0
    rom_cuts: int = 0
    current_clips: int = 0


class SafetyLayer:
    def __init__(
        self,
        limits: Mapping[str, JointSafetyLimits],
        command_timeout: float,
        expected: Iterable[str],
    ) -> None:
        expected_set = set(expected)
        unknown = expected_set - set(limits)
        if unknown:
            raise ValueError(
                f"expected_commands: {sorted(unknown)} not among the joints {sorted(limits)}"
            )
        self._joints = {
            name: _JointState(
                limits=lim,
                thermal=ThermalModel(lim),
                watchdog=Watchdog(command_timeout),
                expected=name in expected_set,
            )
            for name, lim in limits.items()
        }
        self.estop = EStop()
        self.enabled = False

    # ---- lifecycle gating -------------------------------------------------------------------
    def enable(self, t: float) -> None:
        """HAL ACTIVE: current may flow; every expected joint owes a command within the timeout."""
        self.enabled = True
        for js in self._joints.values():
            js.held = None
            js.watchdog.arm(t)

    def disable(self) -> None:
        """HAL leaves ACTIVE: open circuit from the next apply on."""
        self.enabled = False
        for js in self._joints.values():
            js.held = None

    # ---- faults -----------------------------------------------------------------------------
    def trigger_estop(self, reason: str) -> None:
        self.estop.trigger(reason)

    def set_estop_input(self, active: bool) -> None:
        self.estop.set_input(active)

    def latch(self, joint: str | None, fault: Status, reason: str) -> None:
        """Latch `fault` on one joint (None: every joint), e.g. FAULT_LOCKSTEP from the node."""
        for name, js in self._joints.items():
            if joint is None or name == joint:
                self._latch(js, int(fault), reason)

    @staticmethod
    def _latch(js: _JointState, fault: int, reason: str) -> None:
        if not js.latched & fault:
            js.reasons[Status(fault)] = reason
            if fault == _FAULT_WATCHDOG:
                js.watchdog_trips += 1
            elif fault == _FAULT_LIMIT:
                js.limit_trips += 1
        js.latched |= int(fault)

    def causes(self, t: float | None = None) -> list[str]:
        """Why a reset would be refused now (empty: it would succeed)."""
        out: list[str] = []
        estop = self.estop.cause()
        if self.estop.latched and estop:
            out.append(estop)
        for name, js in self._joints.items():
            now = js.last_time if t is None else t
            if js.latched & _FAULT_LIMIT and js.last_feedback is not None:
                why = _limit_violation(js.limits, js.last_feedback)
                if why:
                    out.append(f"{name}: {why}")
            if js.latched & _FAULT_WATCHDOG and self.enabled and js.expected:
                age = js.watchdog.age(now)
                if age > js.watchdog.timeout:
                    out.append(
                        f"{name}: newest command answers a sample {age:.4g} s old "
                        f"(command_timeout {js.watchdog.timeout:g} s)"
                    )
        return out

    def reset(self, t: float | None = None) -> None:
        """Clear every latched fault, or raise ResetRefusedError naming each persisting cause."""
        causes = self.causes(t)
        if causes:
            raise ResetRefusedError("reset refused: " + "; ".join(causes))
        self.estop.reset()
        for js in self._joints.values():
            js.latched = 0
            js.reasons.clear()
            js.held = None

    def fault_reasons(self) -> dict[str, dict[str, str]]:
        out = {
            name: {flag.name or str(int(flag)): why for flag, why in js.reasons.items()}
            for name, js in self._joints.items()
        }
        if self.estop.latched:
            for d in out.values():
                d["FAULT_ESTOP"] = self.estop.reason
        return out

    # ---- status and counters ----------------------------------------------------------------
    def status(self, joint: str) -> Status:
        return Status(self.status_bits(joint))

    def status_bits(self, joint: str) -> int:
        """`status()` as a plain int (the per-tick path)."""
        js = self._joints[joint]
        bits = js.latched
        if self.estop.latched:
            bits |= _FAULT_ESTOP
        if not js.expected:
            bits |= _DISABLED_BY_CONFIG
        elif self.enabled and not bits & _LATCHED:
            bits |= _ENABLED
        return bits

    def counters(self, joint: str) -> dict[str, int]:
        js = self._joints[joint]
        return {
            "rejected_commands": js.rejected,
            "watchdog_trips": js.watchdog_trips,
            "limit_trips": js.limit_trips,
            "rom_cuts": js.rom_cuts,
            "current_clips": js.current_clips,
            "estops": self.estop.count,
        }

    def newest_answer_time(self, joint: str) -> float:
        """HAL time of the newest sample a valid command of `joint` answered (the activation
        time before the first one; NaN before activation) [s]."""
        return self._joints[joint].watchdog.newest

    def temperature(self, joint: str) -> float:
        return self._joints[joint].thermal.temperature

    def current_limit(self, joint: str) -> float:
        return self._joints[joint].thermal.current_limit()

    def limits(self, joint: str) -> JointSafetyLimits:
        return self._joints[joint].limits

    def joints(self) -> tuple[str, ...]:
        return tuple(self._joints)

    # ---- the per-tick stage -----------------------------------------------------------------
    def apply(
        self,
        joint: str,
        request: CommandRequest | None,
        feedback: JointReadings,
        t: float,
        dt: float,
    ) -> SafetyOutcome:
        """The set-point for `joint` this tick. `request` is a newly received command (None:
        nothing new; the previous valid one is held), `t` the HAL time now, `dt` until the next
        tick (for the thermal model)."""
        js = self._joints[joint]
        lim = js.limits
        transient = 0
        js.last_feedback = feedback
        js.last_time = t

        if request is not None:
            if _plausible(request, lim, t):
                js.held = request
                js.watchdog.feed(request.answered_time)
            else:
                js.rejected += 1
                js.held = None
                transient |= _COMMAND_REJECTED

        # The winding heats on what flows, whatever the HAL commands (the backend's own estimate,
        # when it has one, is honoured too: the hotter of the two sets the derating).
        js.thermal.update(feedback.motor_current, dt)
        temperature = js.thermal.temperature
        if math.isfinite(feedback.winding_temperature):
            temperature = max(temperature, feedback.winding_temperature)
        current_limit = js.thermal.current_limit(temperature, dt)

        if self.enabled and js.expected:
            why = _limit_violation(lim, feedback)
            if why:
                self._latch(js, _FAULT_LIMIT, why)
            if js.watchdog.expired(t):
                age = js.watchdog.age(t)
                self._latch(
                    js,
                    _FAULT_WATCHDOG,
                    f"no command answering a sample younger than {js.watchdog.timeout:g} s "
                    f"(newest is {age:.4g} s old)",
                )

        status = self.status_bits(joint) | transient

        if not (status & _ENABLED) or transient & _COMMAND_REJECTED:
            return SafetyOutcome(OPEN_CIRCUIT, _status(status), current_limit)
        held = js.held
        if held is None or held.mode == MODE_DISABLED:
            return SafetyOutcome(OPEN_CIRCUIT, _status(status), current_limit)

        current = held.current
        extra = 0
        if abs(current) > current_limit:
            current = math.copysign(current_limit, current)
            js.current_clips += 1
            extra |= _LIMIT_CURRENT
            if current_limit < lim.peak_current:
                extra |= _LIMIT_THERMAL
        if _drives_past_rom(lim, feedback, current):
            current = 0.0
            js.rom_cuts += 1
            extra |= _LIMIT_ROM
        return SafetyOutcome(JointCommand(current=current), _status(status | extra), current_limit)


def _plausible(request: CommandRequest, lim: JointSafetyLimits, t: float) -> bool:
    if request.mode not in (MODE_DISABLED, MODE_CURRENT):
        return False
    # A command answering a sample from the future (or an unknown one) is garbage.
    if not (math.isfinite(request.answered_time) and request.answered_time <= t + 1e-9):
        return False
    if request.mode == MODE_DISABLED:
        return True
    return math.isfinite(request.current) and abs(request.current) <= lim.reject_current


def _limit_violation(lim: JointSafetyLimits, fb: JointReadings) -> str | None:
    if not math.isfinite(fb.joint_velocity) or abs(fb.joint_velocity) > lim.max_joint_velocity:
        return (
            f"joint velocity {fb.joint_velocity:.4g} rad/s beyond "
            f"+/-{lim.max_joint_velocity:g} rad/s"
        )
    d = fb.spring_deflection
    if not (math.isfinite(d) and lim.deflection_min <= d <= lim.deflection_max):
        return (
            f"spring deflection {d:.4g} m outside "
            f"[{lim.deflection_min:g}, {lim.deflection_max:g}] m"
        )
    return None


def _drives_past_rom(lim: JointSafetyLimits, fb: JointReadings, current: float) -> bool:
    """True when `current` makes joint torque that pushes further past (or into) a ROM end."""
    if current == 0.0:
        return False
    angle, arm = fb.joint_angle, fb.moment_arm
    if not (math.isfinite(angle) and math.isfinite(arm)):
        return True  # cannot tell where the joint is: no current
    torque_sense = current * arm  # sign of the joint torque this current builds up
    # Where the joint will be in rom_lookahead at its present speed: cutting the drive only at
    # the margin lets the spring's stored energy carry a fast joint far past the end.
    velocity = fb.joint_velocity if math.isfinite(fb.joint_velocity) else 0.0
    ahead = angle + velocity * lim.rom_lookahead
    if max(angle, ahead) >= lim.angle_max - lim.rom_margin and torque_sense > 0.0:
        return True
    return min(angle, ahead) <= lim.angle_min + lim.rom_margin and torque_sense < 0.0
