"""`SeaImpedanceController`: one SEA sample + the gait phase -> one motor current, pure.

The same object runs in the ankle/toe nodes, in the DDS-free fast mode and offline over a bag:
every decision is here, the node only converts messages. Per sample:
1. phase: UNKNOWN, missing, or older than `phase_stale_ticks` -> transparent (the impedance
   blends to zero torque; the force loop keeps the spring force at zero: it never holds the last
   command);
2. desired joint torque from the phase's impedance set, blended across changes, clamped to
   `torque_limit` (and to <= 0 for the tension-only toe spring); the toe's HOLD mode instead
   servos the motor to the nut position latched at heel off;
3. desired spring force = desired torque / the moment arm the sample carries;
4. force loop -> current, limited by the controller's and the HAL's current limits, and never
   in the sense that drives further past a range-of-motion end (the HAL would cut it).
A sample with a latched fault or a non-finite reading is answered DISABLED (`None`) and the
loop state is reset, so the first command after a fault reset starts clean.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from exo_pantoe_control.device import JointDescription
from exo_pantoe_control.gait_phase.events import Phase
from exo_pantoe_control.safety.status import LATCHED_FAULTS, Status

from .errors import ControllerParameterError
from .force_loop import ForceLoop, Transmission
from .law import TRANSPARENT, Blender, ImpedanceSet, clamp, holding_set
from .params import PHASE_KEYS, ControllerParams
from .toe import HOLDING_MODES, ToeMode, ToeSchedule


def transmission_for(joint: JointDescription) -> Transmission:
    """The feedforward constants of one joint of the device description."""
    return Transmission(
        torque_constant=joint.motor.torque_constant,
        lead=joint.lead,
        efficiency_forward=joint.screw_efficiency_forward,
        efficiency_backward=joint.backward_efficiency,  # 0 when the screw is self-locking
        friction_torque=joint.motor.friction_torque,
    )


_PHASE_VALUES = frozenset(int(p) for p in Phase)
# Phase by value without Phase(...)'s enum machinery (per tick).
_PHASE_BY_VALUE = {int(p): p for p in Phase}
_LATCHED = int(LATCHED_FAULTS)

# Below this |moment arm| [m] no spring force can make a torque: ask for none.
MIN_MOMENT_ARM = 1e-4


class SeaSampleLike(Protocol):
    """What the controller reads of a sample (the SeaState fields; `stamp_ns` = header stamp).
    `hardware.samples.JointSample` is one."""

    @property
    def tick(self) -> int: ...
    @property
    def stamp_ns(self) -> int: ...
    @property
    def motor_angle(self) -> float: ...
    @property
    def motor_velocity(self) -> float: ...
    @property
    def status(self) -> int: ...
    @property
    def joint_angle(self) -> float: ...
    @property
    def joint_velocity(self) -> float: ...
    @property
    def spring_force(self) -> float: ...
    @property
    def joint_torque(self) -> float: ...
    @property
    def moment_arm(self) -> float: ...
    @property
    def current_limit(self) -> float: ...


@dataclass(frozen=True, slots=True)
class SeaSample:
    """A plain sample with the SeaState fields the controller uses (tests, offline tools)."""

    tick: int
    stamp_ns: int  # HAL clock [ns]
    joint_angle: float
    joint_velocity: float
    spring_force: float
    joint_torque: float
    moment_arm: float
    motor_angle: float = 0.0
    motor_velocity: float = 0.0
    current_limit: float = math.inf
    status: int = int(Status.ENABLED)


@dataclass(frozen=True, slots=True)
class PhaseInfo:
    """The GaitPhase fields the controller uses."""

    tick: int
    phase: int
    cycle_percent: float = math.nan


@dataclass(frozen=True, slots=True)
class ControllerStateData:
    """The ControllerState message fields (without header/seq), plus the toe mode."""

    tick: int
    time: float
    phase: int
    transparent: bool
    phase_stale: bool
    assistance: float
    stiffness: float
    damping: float
    equilibrium_angle: float
    feedforward_torque: float
    joint_angle: float
    joint_velocity: float
    desired_torque: float
    measured_torque: float
    desired_spring_force: float
    measured_spring_force: float
    force_error: float
    p_term: float
    i_term: float
    d_term: float
    feedforward_current: float
    commanded_current: float
    saturated: bool
    mode: int  # ToeMode for the toe; 0 for the ankle


class SeaImpedanceController:
    def __init__(
        self,
        params: ControllerParams,
        transmission: Transmission,
        rom: tuple[float, float] = (-math.inf, math.inf),
    ) -> None:
        """`rom`: the joint angles beyond which the HAL cuts current that drives further out
        (range of motion minus the safety layer's margin); the controller does not ask for
        such a current, so nominal walking raises no ROM limit."""
        self.joint = params.joint
        self.transmission = transmission
        self.rom = rom
        self._loop = ForceLoop(params.force_loop_gains(), transmission)
        self._blender = Blender(TRANSPARENT, float(params["blend_time"]))
        self._toe = ToeSchedule(params.toe_trigger()) if self.joint == "toe" else None
        self._prev_time: float | None = None
        self._prev_mode = ToeMode.NEUTRAL
        self.set_params(params)

    @property
    def params(self) -> ControllerParams:
        return self._params

    def set_params(self, params: ControllerParams) -> None:
        """Apply (already validated) parameters; impedance changes blend in, never jump."""
        if params.joint != self.joint:
            raise ControllerParameterError(
                f"joint: params are for {params.joint!r}, controller is {self.joint!r}"
            )
        self._params = params
        self._sets: dict[Phase, ImpedanceSet] = {p: params.phase_set(p) for p in PHASE_KEYS}
        self._bounds = params.torque_bounds
        self._stale_ticks = int(params["phase_stale_ticks"])
        self._nominal_period = float(params["nominal_period"])
        self._assistance = float(params["assistance"])
        self._blender.blend_time = float(params["blend_time"])
        self._loop.gains = params.force_loop_gains()
        if self._toe is not None:
            self._toe.params = params.toe_trigger()
            self._hold = params.hold_servo()

    def update_params(self, changes: Mapping[str, Any]) -> None:
        """Validate `changes` against the current values and apply them (errors name the field)."""
        self.set_params(self._params.replace(changes))

    def reset(self) -> None:
        """Forget the loop state (on activate / after a fault)."""
        self._loop.reset()
        self._blender.reset(TRANSPARENT)
        self._prev_time = None
        self._prev_mode = ToeMode.NEUTRAL
        if self._toe is not None:
            self._toe.reset()

    def update(
        self, sample: SeaSampleLike, phase_info: PhaseInfo | None
    ) -> tuple[float | None, ControllerStateData]:
        """The answer to one sample: (current [A], or None for DISABLED; the state to publish)."""
        time = sample.stamp_ns * 1e-9
        dt = self._nominal_period
        if self._prev_time is not None and time > self._prev_time:
            dt = time - self._prev_time
        self._prev_time = time

        phase = Phase.UNKNOWN
        if phase_info is not None and phase_info.phase in _PHASE_VALUES:
            phase = _PHASE_BY_VALUE[phase_info.phase]  # an out-of-range value counts as UNKNOWN
        stale = phase_info is not None and sample.tick - phase_info.tick > self._stale_ticks
        transparent = phase == Phase.UNKNOWN or stale
        active_phase = Phase.UNKNOWN if transparent else phase
        cycle = math.nan if phase_info is None else phase_info.cycle_percent

        # A latched fault, or a reading the HAL could not derive (NaN: the linkage does not
        # close), is answered DISABLED: no torque can be computed from it.
        isfinite = math.isfinite
        faulted = bool(int(sample.status) & _LATCHED) or not (
            isfinite(sample.joint_angle)
            and isfinite(sample.joint_velocity)
            and isfinite(sample.spring_force)
            and isfinite(sample.joint_torque)
            and isfinite(sample.moment_arm)
            and isfinite(sample.motor_angle)
            and isfinite(sample.motor_velocity)
        )
        if faulted:
            self.reset()
            self._prev_time = time
            return None, self._disabled_state(sample, time, phase, stale)

        mode = ToeMode.NEUTRAL
        if self._toe is not None:
            mode = self._toe.update(
                active_phase,
                sample.joint_angle,
                sample.motor_angle,
                cycle,
                spring_force=sample.spring_force,
                time=time,
            )
        target = TRANSPARENT if transparent else self._sets[phase]

        hold_current: float | None = None
        hold_p = hold_d = 0.0
        if mode in HOLDING_MODES and self._toe is not None:
            # The held nut: the torque is whatever Spring 2 stores; later blends start from it.
            desired = sample.joint_torque
            self._blender.reset(holding_set(desired))
            hold_p, hold_d = self._hold.terms(
                self._toe.hold_motor_angle, sample.motor_angle, sample.motor_velocity
            )
            hold_current = hold_p + hold_d
        elif self._prev_mode in HOLDING_MODES:
            self._blender.restart_from(holding_set(sample.joint_torque), target, time)
        else:
            self._blender.retarget(target, time)
        self._prev_mode = mode
        imp = self._blender.value(time)
        if hold_current is None:
            desired = imp.torque(sample.joint_angle, sample.joint_velocity)
        desired, _ = clamp(desired, *self._bounds)

        arm = sample.moment_arm
        desired_force = desired / arm if abs(arm) >= MIN_MOMENT_ARM else 0.0
        hal_limit = sample.current_limit if math.isfinite(sample.current_limit) else math.inf
        if hold_current is None:
            terms = self._loop.update(
                desired_force, sample.spring_force, sample.motor_velocity, dt, hal_limit
            )
            current, saturated, ff = terms.current, terms.saturated, terms.feedforward_current
            p_term, i_term, d_term = terms.p_term, terms.i_term, terms.d_term
        else:
            # Holding the nut: the servo plus the current that holds the measured spring force.
            self._loop.reset()
            limit = min(self._loop.gains.current_limit, hal_limit, self._hold.current_limit)
            ff = self._loop.feedforward(sample.spring_force, sample.motor_velocity)
            current, saturated = clamp(ff + hold_current, -limit, limit)
            p_term, i_term, d_term = hold_p, 0.0, hold_d
        # Range of motion: no current whose torque drives further past an end (as the HAL).
        sense = current * arm
        if (sample.joint_angle >= self.rom[1] and sense > 0.0) or (
            sample.joint_angle <= self.rom[0] and sense < 0.0
        ):
            current = 0.0
            if hold_current is None:
                self._loop.hold_integrator()
        state = ControllerStateData(
            tick=int(sample.tick),
            time=time,
            phase=int(phase),
            transparent=transparent,
            phase_stale=stale,
            assistance=self._assistance,
            stiffness=imp.stiffness,
            damping=imp.damping,
            equilibrium_angle=imp.equilibrium_angle,
            feedforward_torque=imp.feedforward_torque,
            joint_angle=sample.joint_angle,
            joint_velocity=sample.joint_velocity,
            desired_torque=desired,
            measured_torque=sample.joint_torque,
            desired_spring_force=desired_force,
            measured_spring_force=sample.spring_force,
            force_error=desired_force - sample.spring_force,
            p_term=p_term,
            i_term=i_term,
            d_term=d_term,
            feedforward_current=ff,
            commanded_current=current,
            saturated=saturated,
            mode=int(mode),
        )
        return current, state

    def _disabled_state(
        self, sample: SeaSampleLike, time: float, phase: Phase, stale: bool
    ) -> ControllerStateData:
        nan = math.nan
        return ControllerStateData(
            tick=int(sample.tick),
            time=time,
            phase=int(phase),
            transparent=True,
            phase_stale=stale,
            assistance=self._assistance,
            stiffness=0.0,
            damping=0.0,
            equilibrium_angle=0.0,
            feedforward_torque=0.0,
            joint_angle=sample.joint_angle,
            joint_velocity=sample.joint_velocity,
            desired_torque=0.0,
            measured_torque=sample.joint_torque,
            desired_spring_force=0.0,
            measured_spring_force=sample.spring_force,
            force_error=nan,
            p_term=0.0,
            i_term=0.0,
            d_term=0.0,
            feedforward_current=0.0,
            commanded_current=0.0,
            saturated=False,
            mode=int(ToeMode.NEUTRAL),
        )


def for_joint(
    params: ControllerParams, joint: JointDescription, rom_margin: float = math.radians(1.0)
) -> SeaImpedanceController:
    """A controller for one joint of the device description (the HAL's default ROM margin)."""
    return SeaImpedanceController(
        params,
        transmission_for(joint),
        (joint.angle_min + rom_margin, joint.angle_max - rom_margin),
    )
