"""HalCore: the pure tick (calibration, derivation, safety, backend write), no ROS."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.hardware.calibration import Calibration
from exo_pantoe_control.hardware.core import HalCommand, HalCore
from exo_pantoe_control.hardware.errors import CalibrationError, HalError
from exo_pantoe_control.safety import Status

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
    c = core()
    assert isinstance(c.backend, ScriptedBackend)
    c.backend.set_joint_angle("ankle", math.radians(10.0))
    s = c.sample().joints["ankle"]
    assert s.joint_angle == pytest.approx(math.radians(10.0), abs=1e-3)
    expected = DEVICE.joint("ankle").derive(s.motor_angle, s.motor_velocity, s.spring_deflection, 0)
    assert s.moment_arm == expected.moment_arm
    assert s.joint_torque == pytest.approx(s.moment_arm * s.spring_force)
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


@given(st.lists(st.tuples(st.floats(-100, 100), st.floats(-20.0, 35.0)), max_size=60))
def test_random_commands_never_exceed_limits_through_the_core(stream: list) -> None:
    c = core()
    backend = c.backend
    assert isinstance(backend, ScriptedBackend)
    c.sample()
    c.activate()
    lim = c.safety.limits("ankle")
    for current, angle_deg in stream:
        backend.set_joint_angle("ankle", math.radians(angle_deg))
        s = c.sample().joints["ankle"]
        c.step({"ankle": HalCommand(CUR, current, c.tick), "toe": HalCommand(OFF, 0.0, c.tick)})
        applied = c.applied["ankle"].current
        if applied is None:
            continue
        assert abs(applied) <= lim.peak_current
        if s.joint_angle >= lim.angle_max - lim.rom_margin:
            assert applied * s.moment_arm <= 0.0
        if s.joint_angle <= lim.angle_min + lim.rom_margin:
            assert applied * s.moment_arm >= 0.0
