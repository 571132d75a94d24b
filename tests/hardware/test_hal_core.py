"""HalCore: the pure tick (calibration, derivation, safety, backend write), no ROS."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.hardware.calibration import Calibration
from exo_pantoe_control.hardware.core import HalCommand, HalCore
from exo_pantoe_control.hardware.errors import CalibrationError, HalError
from exo_pantoe_control.safety import LATCHED_FAULTS, ResetRefusedError, Status

from .hal_fakes import ScriptedBackend

CUR = 1  # MotorCommand.MODE_CURRENT
OFF = 0


def core(expected: tuple[str, ...] = ("ankle", "toe"), **kw: object) -> HalCore:
    backend = ScriptedBackend(**kw)  # type: ignore[arg-type]
    return HalCore(
        backend, DEVICE, rate_hz=1000.0, command_timeout=0.005, expected_commands=expected
    )


def test_lockstep_tick_stamps_are_tick_times() -> None:
    c = core()
    s0 = c.sample()
    assert s0.tick == 0
    assert s0.stamp_ns == 0
    c.activate()
    c.step({"ankle": HalCommand(CUR, 0.5, 0), "toe": HalCommand(OFF, 0.0, 0)})
    s1 = c.sample()
    assert s1.tick == 1
    assert s1.stamp_ns == 1_000_000
    assert s1.joints["ankle"].stamp_ns == s1.foot.stamp_ns == 1_000_000


def test_long_realtime_step_is_written_in_pieces() -> None:
    c = core()
    c.sample()
    c.step({}, ticks=180)  # a 180 ms overrun
    backend = c.backend
    assert isinstance(backend, ScriptedBackend)
    dts = [dt for _, dt in backend.writes]
    assert max(dts) <= 0.05
    assert sum(dts) == pytest.approx(0.18)
    assert c.tick == 180


def test_step_before_sample_refused() -> None:
    with pytest.raises(HalError, match="sample"):
        core().step({})


def test_current_reaches_backend_only_when_active() -> None:
    c = core()
    c.sample()
    c.step({"ankle": HalCommand(CUR, 0.5, 0)})
    backend = c.backend
    assert isinstance(backend, ScriptedBackend)
    assert backend.writes[-1][0]["ankle"] is None
    c.sample()
    c.activate()
    c.step({"ankle": HalCommand(CUR, 0.5, 1), "toe": HalCommand(OFF, 0.0, 1)})
    assert backend.writes[-1][0] == {"ankle": 0.5, "toe": None}
    c.deactivate()
    assert backend.writes[-1][0] == {"ankle": None, "toe": None}


def test_sample_derives_through_the_device() -> None:
    """Expected values from the backend's truth (the motor angle it holds, the current it
    measures) through the device's own functions, not from the sample's outputs."""
    c = core()
    backend = c.backend
    assert isinstance(backend, ScriptedBackend)
    ankle = DEVICE.joint("ankle")
    pose = math.radians(10.0)
    backend.set_joint_angle("ankle", pose)  # spring at rest
    motor = backend.motor_angle["ankle"]
    quantum = 2 * math.pi / ankle.counts_per_rev  # the encoder's resolution
    s = c.sample().joints["ankle"]
    assert s.motor_angle == pytest.approx(motor, abs=quantum)
    assert s.joint_angle == pytest.approx(pose, abs=1e-3)
    assert s.moment_arm == pytest.approx(ankle.moment_arm(pose, motor), rel=1e-3)
    # docs/conventions.md: + spring tension on the ankle makes dorsiflexing (-) torque.
    assert s.moment_arm < 0.0
    assert s.spring_force == 0.0
    # 1.5 A measured: the spring carries the screw force F = 2 pi eta k_M i / lead (~80 N).
    backend.current["ankle"] = 1.5
    force = 2 * math.pi * ankle.screw_efficiency_forward * ankle.motor.torque_constant * 1.5
    force /= ankle.lead
    s = c.sample().joints["ankle"]
    assert s.spring_deflection == pytest.approx(force / ankle.spring_stiffness)
    assert s.spring_force == pytest.approx(force)
    angle = ankle.joint_angle(motor, force / ankle.spring_stiffness)  # the spring stretched
    assert angle > pose + math.radians(1.0)
    assert s.joint_angle == pytest.approx(angle, abs=1e-3)
    arm = ankle.moment_arm(angle, motor)
    assert s.moment_arm == pytest.approx(arm, rel=1e-3)
    assert s.joint_torque == pytest.approx(arm * force, rel=1e-3)
    assert s.joint_torque < 0.0
    assert s.status & Status.NOT_CALIBRATED


def test_calibration_removes_offsets_and_round_trips(tmp_path: Path) -> None:
    c = core(encoder_offset=1234, deflection_offset=0.002)
    raw = c.sample().joints["ankle"]
    assert raw.encoder_counts == 1234
    cal = c.calibrate()
    s = c.sample().joints["ankle"]
    assert s.encoder_counts == 0
    assert s.spring_deflection == pytest.approx(0.0)
    assert not s.status & Status.NOT_CALIBRATED
    path = tmp_path / "cal.yaml"
    cal.save(path)
    loaded = Calibration(("ankle", "toe"))
    loaded.load(path)
    assert loaded.offsets == cal.offsets
    assert loaded.calibrated


def test_calibration_at_a_known_pose() -> None:
    c = core(encoder_offset=-777)
    backend = c.backend
    assert isinstance(backend, ScriptedBackend)
    pose = math.radians(12.0)
    backend.set_joint_angle("ankle", pose)
    c.calibrate({"ankle": pose, "toe": 0.0})
    assert c.calibration.offsets["ankle"].encoder_counts == -777
    assert c.sample().joints["ankle"].joint_angle == pytest.approx(pose, abs=2e-3)


def test_bad_calibration_file_names_the_problem(tmp_path: Path) -> None:
    path = tmp_path / "cal.yaml"
    path.write_text("format: exo_pantoe calibration v1\noffsets: {ankle: {}}\n")
    with pytest.raises(CalibrationError, match="offsets"):
        Calibration(("ankle", "toe")).load(path)
    with pytest.raises(CalibrationError, match="calibration_file"):
        Calibration(("ankle", "toe")).load(tmp_path / "missing.yaml")


def test_unexpected_joint_held_open_and_flagged() -> None:
    c = core(expected=("ankle",))
    c.sample()
    c.activate()
    c.step({"ankle": HalCommand(CUR, 0.5, 0), "toe": HalCommand(CUR, 0.5, 0)})
    s = c.sample()
    assert c.applied["toe"].current is None
    assert s.joints["toe"].status & Status.DISABLED_BY_CONFIG
    assert s.joints["ankle"].status & Status.ENABLED


def test_watchdog_counts_ticks_of_stale_answers() -> None:
    """Answers keep coming but for an old tick: trips after timeout/dt + 1 ticks."""
    c = core(expected=("ankle",))
    c.sample()
    c.activate()
    for _ in range(10):
        c.step({"ankle": HalCommand(CUR, 0.2, c.tick)})
        c.sample()
    last_fresh = c.tick - 1
    tripped_at = None
    for _ in range(20):
        c.step({"ankle": HalCommand(CUR, 0.2, last_fresh)})
        s = c.sample()
        if s.joints["ankle"].status & Status.FAULT_WATCHDOG:
            tripped_at = s.tick
            break
    assert tripped_at is not None
    # the step at tick k judges age (k - last_fresh) dt; the sample after it shows the fault
    assert tripped_at - last_fresh <= round(0.005 / 0.001) + 2
    assert c.applied["ankle"].current is None


def test_frozen_feedback_flagged() -> None:
    c = core()
    assert isinstance(c.backend, ScriptedBackend)
    c.backend.frozen = True
    s = c.sample()
    assert all(j.status & Status.FEEDBACK_FROZEN for j in s.joints.values())


def test_feedback_whose_clock_stands_still_is_flagged_frozen() -> None:
    c = core()
    backend = c.backend
    assert isinstance(backend, ScriptedBackend)
    c.sample()
    c.step({})
    assert not c.sample().feedback_frozen
    real_write = backend.write
    backend.write = lambda commands, dt: None  # type: ignore[method-assign]
    c.step({})
    s = c.sample()
    assert s.feedback_frozen
    assert s.joints["toe"].status & Status.FEEDBACK_FROZEN
    backend.write = real_write  # type: ignore[method-assign]


def test_transient_bits_show_on_the_next_sample_only() -> None:
    c = core()
    c.sample()
    c.activate()
    c.step({"ankle": HalCommand(CUR, math.nan, 0), "toe": HalCommand(OFF, 0.0, 0)})
    assert c.sample().joints["ankle"].status & Status.COMMAND_REJECTED
    c.step({"ankle": HalCommand(CUR, 0.1, 1), "toe": HalCommand(OFF, 0.0, 1)})
    assert not c.sample().joints["ankle"].status & Status.COMMAND_REJECTED
    assert c.safety.counters("ankle")["rejected_commands"] == 1


# Mostly plausible set-points (clipped to the 8 A peak, never rejected), one in ten garbage
# beyond reject_current (16 A): rejected, the joint open this tick. The integer comes first so
# that hypothesis's simplest draw (0) is a plausible current.
_plausible_current = st.floats(-12.0, 12.0)
_garbage_current = st.tuples(st.floats(16.5, 100.0), st.sampled_from([-1.0, 1.0])).map(
    lambda mag_sign: mag_sign[0] * mag_sign[1]
)
_current = st.integers(0, 9).flatmap(lambda k: _garbage_current if k == 9 else _plausible_current)


@given(
    st.floats(-18.0, 29.0),  # start: every ROM edge (-16 / +27 deg, 1 deg margin) is reachable
    _plausible_current,  # the first tick's set-point: every example applies some current
    st.lists(st.tuples(_current, st.floats(-0.4, 0.4)), min_size=20, max_size=60),
)
def test_random_commands_never_exceed_limits_through_the_core(
    start_deg: float, first: float, stream: list[tuple[float, float]]
) -> None:
    """Random set-points against a joint that walks through its range: whatever reaches the
    backend is within the peak current and never drives further past a ROM end.

    The joint moves at most 0.4 deg per 1 ms tick (7 rad/s, inside the 8 rad/s velocity limit),
    with the motor velocity the move implies. Current steps still make the derived joint
    velocity exceed the limit (the spring deflection follows the current) and latch
    FAULT_LIMIT; the test resets the latch as soon as the safety layer allows, like an operator
    would, so that most ticks apply a current."""
    c = core()
    backend = c.backend
    assert isinstance(backend, ScriptedBackend)
    lim = c.safety.limits("ankle")
    angle_deg = start_deg
    backend.set_joint_angle("ankle", math.radians(angle_deg))
    c.sample()
    c.activate()
    applied_ticks = 0
    for current, step_deg in [(first, 0.0), *stream]:
        before = backend.motor_angle["ankle"]
        angle_deg = min(29.0, max(-18.0, angle_deg + step_deg))
        backend.set_joint_angle("ankle", math.radians(angle_deg))
        backend.velocity["ankle"] = (backend.motor_angle["ankle"] - before) / c.dt
        if c.safety.status("ankle") & LATCHED_FAULTS:
            with contextlib.suppress(ResetRefusedError):  # refused while the cause persists
                c.reset_fault()
        s = c.sample().joints["ankle"]
        c.step({"ankle": HalCommand(CUR, current, c.tick), "toe": HalCommand(OFF, 0.0, c.tick)})
        applied = c.applied["ankle"].current
        if applied is None:
            continue
        applied_ticks += 1
        assert abs(applied) <= lim.peak_current
        if s.joint_angle >= lim.angle_max - lim.rom_margin:
            assert applied * s.moment_arm <= 0.0
        if s.joint_angle <= lim.angle_min + lim.rom_margin:
            assert applied * s.moment_arm >= 0.0
    assert applied_ticks > 0
