"""The safety layer end to end on explicit feedback (no backend, no ROS)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.safety import (
    LATCHED_FAULTS,
    MODE_CURRENT,
    MODE_DISABLED,
    CommandRequest,
    JointFeedback,
    ResetRefusedError,
    SafetyLayer,
    Status,
)

from .conftest import DEG, make_limits

DT = 0.001
TIMEOUT = 0.005


def layer(expected: tuple[str, ...] = ("ankle", "toe"), **changes: float) -> SafetyLayer:
    lims = {
        "ankle": make_limits("ankle", **changes),
        "toe": make_limits("toe", angle_min=0.0, angle_max=90 * DEG, **changes),
    }
    return SafetyLayer(lims, TIMEOUT, expected)


def fb(
    angle: float = 0.0,
    velocity: float = 0.0,
    deflection: float = 0.0,
    arm: float = 0.05,
    current: float = 0.0,
) -> JointFeedback:
    return JointFeedback(angle, velocity, deflection, arm, current)


def cmd(current: float, t: float, mode: int = MODE_CURRENT) -> CommandRequest:
    return CommandRequest(mode=mode, current=current, answered_time=t)


def test_no_current_unless_enabled() -> None:
    s = layer()
    out = s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT)
    assert out.command.current is None
    assert not out.status & Status.ENABLED
    s.enable(0.0)
    out = s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT)
    assert out.command.current == 1.0
    assert out.status & Status.ENABLED
    s.disable()
    out = s.apply("ankle", None, fb(), DT, DT)
    assert out.command.current is None  # deactivate zeroes current, the held command is dropped


def test_joint_not_expected_is_held_open_circuit() -> None:
    s = layer(expected=("ankle",))
    s.enable(0.0)
    out = s.apply("toe", cmd(1.0, 0.0), fb(), 0.0, DT)
    assert out.command.current is None
    assert out.status & Status.DISABLED_BY_CONFIG
    assert not out.status & Status.ENABLED


def test_held_command_then_watchdog_latches_until_reset() -> None:
    s = layer(expected=("ankle",))
    s.enable(0.0)
    assert s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT).command.current == 1.0
    trip_tick = None
    for k in range(1, 20):
        out = s.apply("ankle", None, fb(), k * DT, DT)
        if out.command.current is None:
            trip_tick = k
            break
        assert out.command.current == 1.0  # held while fresh
    assert trip_tick == round(TIMEOUT / DT) + 1
    assert out.status & Status.FAULT_WATCHDOG
    # Commands come back: still latched until reset.
    t = 30 * DT
    out = s.apply("ankle", cmd(1.0, t), fb(), t, DT)
    assert out.command.current is None
    s.reset(t)
    out = s.apply("ankle", cmd(1.0, t), fb(), t, DT)
    assert out.command.current == 1.0
    assert s.counters("ankle")["watchdog_trips"] == 1


def test_reset_refused_while_commands_stay_stale() -> None:
    s = layer(expected=("ankle",))
    s.enable(0.0)
    s.apply("ankle", None, fb(), 0.01, DT)
    with pytest.raises(ResetRefusedError, match="ankle"):
        s.reset(0.01)


def test_command_answering_an_old_sample_is_stale() -> None:
    s = layer(expected=("ankle",))
    s.enable(0.0)
    out = s.apply("ankle", cmd(1.0, 0.0), fb(), 0.02, DT)
    assert out.status & Status.FAULT_WATCHDOG
    assert out.command.current is None


def test_disabled_is_a_valid_answer() -> None:
    s = layer(expected=("ankle",))
    s.enable(0.0)
    for k in range(20):
        out = s.apply("ankle", cmd(0.0, k * DT, MODE_DISABLED), fb(), k * DT, DT)
        assert out.command.current is None
        assert out.status & Status.ENABLED


def test_estop_latches_all_joints_and_needs_reset() -> None:
    s = layer()
    s.enable(0.0)
    s.set_estop_input(True)
    for j in ("ankle", "toe"):
        out = s.apply(j, cmd(1.0, 0.0), fb(), 0.0, DT)
        assert out.command.current is None
        assert out.status & Status.FAULT_ESTOP
    with pytest.raises(ResetRefusedError, match="e-stop"):
        s.reset(0.0)
    s.set_estop_input(False)
    assert s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT).command.current is None
    s.reset(0.0)
    assert s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT).command.current == 1.0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 41.0])
def test_bad_command_rejected_counted_open_circuit(bad: float) -> None:
    s = layer()
    s.enable(0.0)
    s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT)
    out = s.apply("ankle", cmd(bad, DT), fb(), DT, DT)
    assert out.command.current is None
    assert out.status & Status.COMMAND_REJECTED
    assert s.counters("ankle")["rejected_commands"] == 1
    # The rejected command does not feed the watchdog, and is not held.
    out = s.apply("ankle", None, fb(), 2 * DT, DT)
    assert out.command.current is None
    assert not out.status & Status.COMMAND_REJECTED


def test_unknown_mode_and_future_tick_rejected() -> None:
    s = layer()
    s.enable(0.0)
    assert s.apply("ankle", cmd(1.0, 0.0, mode=7), fb(), 0.0, DT).status & Status.COMMAND_REJECTED
    assert s.apply("ankle", cmd(1.0, 1.0), fb(), 0.0, DT).status & Status.COMMAND_REJECTED
    assert s.counters("ankle")["rejected_commands"] == 2


def test_current_clipped_to_limit() -> None:
    s = layer()
    s.enable(0.0)
    out = s.apply("ankle", cmd(-12.0, 0.0), fb(), 0.0, DT)
    assert out.command.current == -8.0
    assert out.status & Status.LIMIT_CURRENT
    assert not out.status & Status.LIMIT_THERMAL


def test_hot_winding_derates_and_flags_thermal() -> None:
    s = layer()
    s.enable(0.0)
    hot = JointFeedback(0.0, 0.0, 0.0, 0.05, 0.0, winding_temperature=390.0)
    out = s.apply("ankle", cmd(8.0, 0.0), hot, 0.0, DT)
    assert out.current_limit < 8.0
    assert out.command.current == pytest.approx(out.current_limit)
    assert out.status & Status.LIMIT_THERMAL


@pytest.mark.parametrize(
    ("feedback", "why"),
    [(fb(velocity=11.0), "velocity"), (fb(deflection=0.02), "deflection")],
)
def test_velocity_and_overdeflection_latch_fault_limit(feedback: JointFeedback, why: str) -> None:
    s = layer()
    s.enable(0.0)
    out = s.apply("ankle", cmd(1.0, 0.0), feedback, 0.0, DT)
    assert out.command.current is None
    assert out.status & Status.FAULT_LIMIT
    with pytest.raises(ResetRefusedError, match=why):
        s.reset(0.0)
    s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT)
    s.reset(0.0)
    assert s.apply("ankle", cmd(1.0, 0.0), fb(), 0.0, DT).command.current == 1.0


@pytest.mark.parametrize(
    ("angle", "arm", "current", "cut"),
    [
        (27 * DEG, 0.05, 1.0, True),  # at the upper end, + arm: + current pushes further
        (27 * DEG, 0.05, -1.0, False),  # drives back
        (27 * DEG, -0.05, 1.0, False),  # negative arm: + current drives back
        (30 * DEG, -0.05, -1.0, True),  # past the end
        (-16 * DEG, 0.05, -1.0, True),
        (-16 * DEG, 0.05, 1.0, False),
        (0.0, 0.05, 5.0, False),  # mid-range: untouched
    ],
)
def test_rom_rule(angle: float, arm: float, current: float, cut: bool) -> None:
    s = layer()
    s.enable(0.0)
    out = s.apply("ankle", cmd(current, 0.0), fb(angle=angle, arm=arm), 0.0, DT)
    assert (out.command.current == 0.0) is cut
    assert bool(out.status & Status.LIMIT_ROM) is cut


def test_rom_rule_looks_ahead_at_the_present_speed() -> None:
    s = layer(rom_lookahead=0.03)
    s.enable(0.0)
    # 10 deg short of the upper end, moving at 7 rad/s: there in 25 ms. Cut.
    moving = JointFeedback(17 * DEG, 7.0, 0.0, 0.05, 0.0)
    out = s.apply("ankle", cmd(1.0, 0.0), moving, 0.0, DT)
    assert out.command.current == 0.0
    assert out.status & Status.LIMIT_ROM
    # The same place at rest: untouched; and current braking the motion is allowed.
    assert s.apply("ankle", cmd(1.0, 0.0), fb(angle=17 * DEG), 0.0, DT).command.current == 1.0
    assert s.apply("ankle", cmd(-1.0, 0.0), moving, 0.0, DT).command.current == -1.0


# Most requests answer a sample inside the command timeout (fresh enough to be applied), a few
# one older than it (the watchdog latches) or from the future (rejected).
_answered = st.integers(0, 9).flatmap(
    lambda k: st.floats(-0.01, 0.01) if k == 9 else st.floats(-TIMEOUT, 0.0)
)
# Mostly current mode (a few DISABLED, one in ten the invalid mode 3), mostly a finite current
# (one in ten any float: NaN, inf, beyond reject_current).
_mode = st.integers(0, 9).map(lambda k: 3 if k == 9 else MODE_DISABLED if k >= 7 else MODE_CURRENT)
_current = st.integers(0, 9).flatmap(
    lambda k: st.floats(allow_nan=True, allow_infinity=True) if k == 9 else st.floats(-50, 50)
)
request = st.one_of(
    st.none(),
    st.builds(CommandRequest, mode=_mode, current=_current, answered_time=_answered),
)


@given(
    st.floats(-40, 40),  # the first request: fresh, within reject_current: current flows
    st.lists(
        st.tuples(request, st.floats(-1.0, 1.0), st.sampled_from([-0.05, 0.05])),
        min_size=10,
        max_size=200,
    ),
)
def test_random_streams_never_exceed_current_or_push_past_rom(
    first: float, stream: list[tuple[CommandRequest | None, float, float]]
) -> None:
    """Whatever the requests and the feedback, the set-point is finite, within the (derated)
    limit, and never drives further past a ROM end. A latched fault is reset as soon as the
    layer allows it (as an operator would), so that most ticks test the applied current."""
    s = layer()
    s.enable(0.0)
    lim = s.limits("ankle")
    applied = 0
    for k, (req, angle, arm) in enumerate([(cmd(first, 0.0), 0.0, 0.05), *stream]):
        t = k * DT
        shifted = None
        if req is not None:
            shifted = CommandRequest(req.mode, req.current, t + req.answered_time)
        if s.status("ankle") & LATCHED_FAULTS and not s.causes(t):
            s.reset(t)
        out = s.apply("ankle", shifted, fb(angle=angle, arm=arm), t, DT)
        i = out.command.current
        if i is None:
            continue
        applied += 1
        assert math.isfinite(i)
        assert abs(i) <= out.current_limit <= lim.peak_current
        if angle >= lim.angle_max - lim.rom_margin:
            assert i * arm <= 0.0
        if angle <= lim.angle_min + lim.rom_margin:
            assert i * arm >= 0.0
    assert applied > 0


@given(st.lists(st.floats(-50, 50), min_size=1, max_size=400), st.sampled_from([-0.05, 0.05]))
def test_random_streams_never_move_a_toy_joint_past_its_range(currents: list, arm: float) -> None:
    """A toy joint whose velocity follows the device torque: the ROM cut keeps it inside."""
    s = layer()
    s.enable(0.0)
    lim = s.limits("ankle")
    angle, gain = 0.0, 0.002  # rad per (A m) per tick; < rom_margin / (peak * |arm|)
    for k, req in enumerate(currents):
        t = k * DT
        out = s.apply("ankle", cmd(req, t), fb(angle=angle, arm=arm), t, DT)
        angle += gain * (out.command.current or 0.0) * arm / abs(arm)
        assert lim.angle_min <= angle <= lim.angle_max
