"""SeaImpedanceController on synthetic samples: transparency, staleness, faults, signs, toe."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.gait_phase.events import Phase
from exo_pantoe_control.impedance.controller import (
    PhaseInfo,
    SeaImpedanceController,
    SeaSample,
    transmission_for,
)
from exo_pantoe_control.impedance.errors import ControllerParameterError
from exo_pantoe_control.impedance.params import ControllerParams
from exo_pantoe_control.impedance.toe import ToeMode
from exo_pantoe_control.safety.status import Status

ANKLE_ARM = -0.05  # tension dorsiflexes the ankle (device description: arm < 0)
TOE_ARM = -0.018


def make(joint: str, **overrides: object) -> SeaImpedanceController:
    params = ControllerParams.from_mapping(joint, dict(overrides))
    return SeaImpedanceController(params, transmission_for(DEVICE.joint(joint)))


def sample(
    tick: int,
    angle: float,
    *,
    arm: float = ANKLE_ARM,
    force: float = 0.0,
    velocity: float = 0.0,
    motor_angle: float = 0.0,
    status: int = 1,
) -> SeaSample:
    return SeaSample(
        tick=tick,
        stamp_ns=tick * 1_000_000,
        joint_angle=angle,
        joint_velocity=velocity,
        spring_force=force,
        joint_torque=arm * force,
        moment_arm=arm,
        motor_angle=motor_angle,
        status=status,
    )


def test_stance_dorsiflexion_asks_plantarflexion_torque_via_compression() -> None:
    c = make("ankle", blend_time=0.0)
    _, st_ = c.update(sample(0, -0.15), PhaseInfo(0, int(Phase.MID_STANCE)))
    assert st_.desired_torque > 0.0  # plantarflexing assistance
    assert st_.desired_spring_force < 0.0  # through a negative moment arm: compression
    assert st_.commanded_current < 0.0
    assert not st_.transparent


def test_unknown_phase_is_transparent_not_hold_last() -> None:
    c = make("ankle", blend_time=0.02)
    for n in range(100):
        c.update(sample(n, -0.15), PhaseInfo(n, int(Phase.MID_STANCE)))
    _, held = c.update(sample(100, -0.15), PhaseInfo(100, int(Phase.MID_STANCE)))
    assert held.desired_torque > 5.0
    out = None
    for n in range(101, 140):
        _, out = c.update(sample(n, -0.15), PhaseInfo(n, int(Phase.UNKNOWN)))
    assert out is not None and out.transparent
    assert out.desired_torque == 0.0
    assert out.stiffness == 0.0


def test_missing_phase_is_transparent() -> None:
    c = make("ankle", blend_time=0.0)
    _, st_ = c.update(sample(0, -0.15), None)
    assert st_.transparent and st_.desired_torque == 0.0


def test_stale_phase_goes_transparent() -> None:
    c = make("ankle", blend_time=0.0, phase_stale_ticks=50)
    _, fresh = c.update(sample(50, -0.15), PhaseInfo(0, int(Phase.MID_STANCE)))
    assert not fresh.phase_stale and fresh.desired_torque > 0.0
    _, stale = c.update(sample(51, -0.15), PhaseInfo(0, int(Phase.MID_STANCE)))
    assert stale.phase_stale and stale.transparent and stale.desired_torque == 0.0


def test_latched_fault_answers_disabled() -> None:
    c = make("ankle")
    current, st_ = c.update(
        sample(0, -0.1, status=int(Status.FAULT_WATCHDOG)), PhaseInfo(0, int(Phase.MID_STANCE))
    )
    assert current is None
    assert st_.commanded_current == 0.0


@given(
    angle=st.floats(-0.25, 0.45),
    velocity=st.floats(-3.0, 3.0),
    phases=st.lists(st.sampled_from(list(Phase)), min_size=2, max_size=6),
)
def test_desired_torque_never_jumps(angle: float, velocity: float, phases: list[Phase]) -> None:
    c = make("ankle", blend_time=0.03)
    prev = None
    tick = 0
    # Per-tick change bound: the biggest torque difference between two sets at this state,
    # spread over blend_time / dt = 30 ticks, times 2 (a retarget mid-blend restarts from
    # the value in force, so two blends can overlap).
    sets = [c.params.phase_set(p) for p in Phase if p != Phase.UNKNOWN]
    torques = [s.torque(angle, velocity) for s in sets] + [0.0]
    bound = 2.0 * (max(torques) - min(torques)) / 30.0 + 1e-9
    for phase in phases:
        for _ in range(20):
            _, s = c.update(sample(tick, angle, velocity=velocity), PhaseInfo(tick, int(phase)))
            if prev is not None:
                assert abs(s.desired_torque - prev) <= bound
            prev = s.desired_torque
            tick += 1


def test_torque_limit_clamps() -> None:
    c = make("ankle", blend_time=0.0, torque_limit=5.0, assistance=1.0)
    _, st_ = c.update(sample(0, -0.2), PhaseInfo(0, int(Phase.MID_STANCE)))
    assert st_.desired_torque == 5.0


def test_live_change_blends_and_bad_one_is_refused() -> None:
    c = make("ankle", blend_time=0.05)
    for n in range(100):
        _, before = c.update(sample(n, -0.1), PhaseInfo(n, int(Phase.MID_STANCE)))
    c.update_params({"assistance": 0.2})
    _, after = c.update(sample(100, -0.1), PhaseInfo(100, int(Phase.MID_STANCE)))
    assert after.desired_torque == pytest.approx(before.desired_torque, rel=0.05)
    for n in range(101, 200):
        _, late = c.update(sample(n, -0.1), PhaseInfo(n, int(Phase.MID_STANCE)))
    assert late.desired_torque == pytest.approx(2.0 * before.desired_torque, rel=1e-6)
    with pytest.raises(ControllerParameterError, match="blend_time"):
        c.update_params({"blend_time": -1.0})
    assert c.params["assistance"] == 0.2


def run_toe_push_off(c: SeaImpedanceController) -> list:
    """A synthetic HO->TO: the toe bends up to 0.5 rad and comes back; Spring 2 extends."""
    states = []
    tick = 0
    for _ in range(50):  # terminal stance, toe flat
        _, s = c.update(sample(tick, 0.0, arm=TOE_ARM), PhaseInfo(tick, int(Phase.TERMINAL_STANCE)))
        tick += 1
    for n in range(200):  # HO -> TO
        angle = 0.5 * math.sin(math.pi * n / 200)
        force = 1.8e4 * 0.018 * angle  # the held nut: the spring stretches with the toe
        _, s = c.update(
            sample(tick, angle, arm=TOE_ARM, force=force, velocity=0.0),
            PhaseInfo(tick, int(Phase.PUSH_OFF), cycle_percent=45 + 18 * n / 200),
        )
        states.append(s)
        tick += 1
    for _ in range(50):
        _, s = c.update(sample(tick, 0.1, arm=TOE_ARM), PhaseInfo(tick, int(Phase.SWING)))
        states.append(s)
        tick += 1
    return states


@pytest.mark.parametrize("trigger", ["angle_peak", "cycle_percent"])
def test_toe_holds_then_pushes_then_neutral(trigger: str) -> None:
    c = make("toe", **{"toe.trigger": trigger, "toe.cycle_percent": 56.0})
    states = run_toe_push_off(c)
    modes = [s.mode for s in states]
    assert modes[0] == ToeMode.HOLD
    first_push = modes.index(ToeMode.PUSH)
    assert 0 < first_push < 200
    assert all(m == ToeMode.HOLD for m in modes[:first_push])
    assert all(m == ToeMode.PUSH for m in modes[first_push:200])
    assert all(m == ToeMode.NEUTRAL for m in modes[200:])
    if trigger == "angle_peak":
        # 0.02 rad below the 0.5 rad peak at n = 100: sin = 0.96 -> n = 118
        assert 115 <= first_push <= 121
    # Spring 2 acts in tension only: never a positive desired toe torque.
    assert max(s.desired_torque for s in states) <= 0.0


def test_toe_push_off_starts_from_the_held_torque() -> None:
    c = make("toe")
    states = run_toe_push_off(c)
    k = [s.mode for s in states].index(ToeMode.PUSH)
    assert states[k].desired_torque == pytest.approx(states[k - 1].measured_torque, abs=0.05)


def test_toe_hold_servo_resists_nut_motion() -> None:
    c = make("toe")
    run_toe_push_off(c)
    c.reset()
    c.update(sample(0, 0.0, arm=TOE_ARM), PhaseInfo(0, int(Phase.PUSH_OFF)))  # latch at 0
    _, s = c.update(
        sample(1, 0.1, arm=TOE_ARM, motor_angle=-1.0), PhaseInfo(1, int(Phase.PUSH_OFF))
    )
    assert s.mode == ToeMode.HOLD
    assert s.p_term > 0.0  # the nut was pulled back (- motor angle): drive it forward


def test_out_of_range_phase_value_is_transparent() -> None:
    c = make("ankle", blend_time=0.0)
    _, s = c.update(sample(0, -0.15), PhaseInfo(0, 42))
    assert s.transparent and s.desired_torque == 0.0


def test_nan_reading_answers_disabled_and_recovers() -> None:
    c = make("ankle", blend_time=0.0)
    current, s = c.update(sample(0, math.nan), PhaseInfo(0, int(Phase.MID_STANCE)))
    assert current is None and s.commanded_current == 0.0
    current, s = c.update(sample(1, -0.15), PhaseInfo(1, int(Phase.MID_STANCE)))
    assert current is not None and s.desired_torque > 0.0


def test_rom_guard_cuts_current_driving_past_an_end() -> None:
    c = make("ankle", blend_time=0.0, assistance=1.0, **{"push_off.equilibrium_angle": 1.0})
    lo, _ = c.rom
    assert math.isinf(lo)  # make() builds without the device ROM
    guarded = SeaImpedanceController(c.params, c.transmission, rom=(-0.27, 0.45))
    # Past the dorsiflexion end the law asks for plantarflexion (away from the end): allowed.
    current, _ = guarded.update(sample(0, -0.30), PhaseInfo(0, int(Phase.MID_STANCE)))
    assert current is not None and current != 0.0
    # Past the plantarflexion end with the equilibrium further out: the law asks for more
    # plantarflexion, the guard cuts the current.
    current, s = guarded.update(sample(1, 0.46), PhaseInfo(1, int(Phase.PUSH_OFF)))
    assert s.desired_torque > 0.0
    assert current == 0.0
    unguarded, _ = c.update(sample(1, 0.46), PhaseInfo(1, int(Phase.PUSH_OFF)))
    assert unguarded is not None and unguarded != 0.0
