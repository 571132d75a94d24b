"""The device description: linkage geometry against direct coordinates, signs, inverses,
virtual-work moment arms, validation messages."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_pantoe_control.device import (
    DEVICE,
    AnkleGuideBar,
    DeviceDescription,
    DeviceError,
    ToeLever,
)

ANKLE = DEVICE.ankle
TOE = DEVICE.toe
assert isinstance(ANKLE.linkage, AnkleGuideBar)
assert isinstance(TOE.linkage, ToeLever)
ANKLE_LINKAGE: AnkleGuideBar = ANKLE.linkage
TOE_LINKAGE: ToeLever = TOE.linkage


def _rot(x: float, y: float, angle: float) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y


def _ankle_by_coordinates(theta: float, nut: float) -> float:
    """|BC| from coordinates: shank frame x forward, y up, A at the origin, B = (0, L) on the
    shank, C = (L3, -H1) on the foot rotated clockwise (toe down) by the plantarflexion angle."""
    g = ANKLE_LINKAGE
    bx, by = 0.0, g.slider_home + nut
    cx, cy = _rot(g.heel_distance, -g.ankle_height, -theta)
    return math.hypot(cx - bx, cy - by)


def _toe_by_coordinates(theta: float, nut: float) -> float:
    g = TOE_LINKAGE
    px, py = _rot(g.lever_length, 0.0, g.lever_angle_at_zero + theta)
    nx, ny = -(g.anchor_distance + nut), g.anchor_height
    return math.hypot(px - nx, py - ny)


def test_eq16_17_match_table_i_with_h1() -> None:
    g = ANKLE_LINKAGE
    # The angle at A between the shank (+y) and AC at the neutral pose, measured directly:
    direct = math.acos((0.0 * 0.068 + 1.0 * -0.083) / math.hypot(0.068, 0.083))
    assert g.theta_3 == pytest.approx(direct, abs=1e-12)
    assert g.La == pytest.approx(math.sqrt(0.068**2 + 0.083**2), abs=1e-15)
    assert math.degrees(g.theta_3) == pytest.approx(140.67, abs=0.01)


@settings(max_examples=200, deadline=None)
@given(
    theta=st.floats(math.radians(-20), math.radians(30)),
    nut=st.floats(-0.04, 0.04),
)
def test_ankle_closed_form_matches_coordinates(theta: float, nut: float) -> None:
    g = ANKLE_LINKAGE
    Lc = _ankle_by_coordinates(theta, nut)
    assert g.bar_length(theta, nut) == pytest.approx(Lc, rel=1e-12)
    # Eq. 15 recovers theta_1 from the two bar lengths
    assert g.joint_angle(nut, Lc - g.rest) == pytest.approx(theta, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(theta=st.floats(0.0, math.radians(95)), nut=st.floats(-0.035, 0.03))
def test_toe_closed_form_matches_coordinates(theta: float, nut: float) -> None:
    g = TOE_LINKAGE
    ell = _toe_by_coordinates(theta, nut)
    assert g.spring_length(theta, nut) == pytest.approx(ell, rel=1e-12)
    assert g.joint_angle(nut, ell - g.rest) == pytest.approx(theta, abs=1e-9)


def test_plantarflexion_is_positive_in_eq15() -> None:
    # toe-down rotation opens BAC: the bar grows at a held slider
    assert ANKLE_LINKAGE.bar_length(0.1, 0.0) > ANKLE_LINKAGE.bar_length(0.0, 0.0)


@pytest.mark.parametrize("joint", [ANKLE, TOE], ids=["ankle", "toe"])
def test_positive_motor_angle_extends_spring_when_joint_held(joint) -> None:
    mid = 0.5 * (joint.angle_min + joint.angle_max)
    x0 = joint.spring_deflection_for(mid, 0.0)
    assert joint.spring_deflection_for(mid, 1.0) > x0
    assert joint.nut_position(2 * math.pi) == pytest.approx(joint.lead)


@pytest.mark.parametrize("joint", [ANKLE, TOE], ids=["ankle", "toe"])
def test_moment_arm_is_virtual_work_and_negative(joint) -> None:
    """tau = -dU/dtheta for U = k x^2 / 2 equals moment_arm * k x; tension gives tau < 0."""
    k = joint.spring_stiffness
    for deg in range(int(math.degrees(joint.angle_min)), int(math.degrees(joint.angle_max)) + 1, 5):
        theta = math.radians(deg)
        motor = joint.motor_angle_for_nut(joint.nut_min * 0.5)  # spring in tension
        h = 1e-6

        def U(th: float, m: float = motor) -> float:
            return 0.5 * k * joint.spring_deflection_for(th, m) ** 2

        tau_fd = -(U(theta + h) - U(theta - h)) / (2 * h)
        x = joint.spring_deflection_for(theta, motor)
        arm = joint.moment_arm(theta, motor)
        assert arm < 0.0
        assert arm * k * x == pytest.approx(tau_fd, rel=1e-5, abs=1e-9)


def test_toe_spring_is_tension_only() -> None:
    assert TOE.spring_force(-0.001) == 0.0
    assert TOE.spring_force(0.001) == pytest.approx(18.0)
    assert ANKLE.spring_force(-0.001) == pytest.approx(-30.0)
    d = TOE.derive(0.0, 0.0, -0.002, 0.0)
    assert d.spring_force == 0.0
    assert d.joint_torque == 0.0


@pytest.mark.parametrize("joint", [ANKLE, TOE], ids=["ankle", "toe"])
def test_derive_matches_finite_differences(joint) -> None:
    theta0, omega = math.radians(10), 1.7
    motor0, motor_vel = joint.motor_angle_for_nut(0.003), 40.0
    dt = 1e-7
    x0 = joint.spring_deflection_for(theta0, motor0)
    x1 = joint.spring_deflection_for(theta0 + omega * dt, motor0 + motor_vel * dt)
    d = joint.derive(motor0, motor_vel, x0, (x1 - x0) / dt)
    assert d.joint_angle == pytest.approx(theta0, abs=1e-9)
    assert d.joint_velocity == pytest.approx(omega, rel=1e-4)
    assert d.spring_force == pytest.approx(joint.spring_force(x0))
    assert d.joint_torque == pytest.approx(d.moment_arm * d.spring_force)
    assert d.moment_arm == pytest.approx(joint.moment_arm(theta0, motor0))


def test_derive_returns_nan_for_impossible_readings() -> None:
    d = ANKLE.derive(0.0, 0.0, 1.0, 0.0)  # a 1 m extension cannot close the triangle
    assert all(math.isnan(v) for v in d)


def test_encoder_counts_to_motor_angle() -> None:
    assert ANKLE.motor_angle(ANKLE.counts_per_rev) == pytest.approx(2 * math.pi)
    assert ANKLE.motor_angle(-512) == pytest.approx(-math.pi / 2)


def test_range_of_motion_is_table_i() -> None:
    assert math.degrees(ANKLE.angle_min) == pytest.approx(-16)
    assert math.degrees(ANKLE.angle_max) == pytest.approx(27)
    assert TOE.angle_min == 0.0
    assert math.degrees(TOE.angle_max) == pytest.approx(90)
    assert DEVICE.joint("ankle") is ANKLE
    with pytest.raises(DeviceError, match="joint must be one of"):
        DEVICE.joint("knee")


def test_provenance_covers_every_motor_constant() -> None:
    for joint in DEVICE.joints:
        p = joint.motor.provenance
        for name in ("torque_constant", "resistance", "inductance", "rotor_inertia"):
            assert p[name].split(":")[0] in {"verified", "secondary", "derived", "assumed"}
    assert DEVICE.ankle.motor.provenance["rotor_inertia"].startswith("assumed")
    # tau_m of the assumed ankle J stays in the family's 4.8-6 ms
    assert 4.5e-3 < DEVICE.ankle.motor.mechanical_time_constant < 6.5e-3


def test_overrides_build_and_validate() -> None:
    dev = DEVICE.with_overrides({"ankle.spring_stiffness": 2.0e4, "toe.motor.rotor_inertia": 1e-6})
    assert dev.ankle.spring_stiffness == 2.0e4
    assert dev.toe.motor.rotor_inertia == 1e-6
    assert DEVICE.ankle.spring_stiffness == 3.0e4  # original untouched
    nested = DeviceDescription.from_mapping(
        {"driver": {"bus_voltage": 36.0}, "toe": {"self_locking": True}}
    )
    assert nested.ankle.bus_voltage == 36.0 and nested.toe.bus_voltage == 36.0
    assert nested.toe.backward_efficiency == 0.0


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"ankle.spring_stiffness": -5.0}, r"ankle\.spring_stiffness must be in \[100\.0, "),
        ({"toe.motor.resistance": float("nan")}, r"toe\.motor\.resistance must be in"),
        ({"ankle.lead": "4mm"}, r"ankle\.lead must be a number"),
        ({"ankle.colour": 1}, r"ankle: unknown field\(s\) \['colour'\]"),
        ({"knee.lead": 0.004}, r"'knee.lead'"),
        ({"ankle.self_locking": 1}, r"ankle\.self_locking must be true or false"),
        ({"ankle.nut_max": 0.001}, r"ankle: the linkage cannot reach"),
        ({"ankle.linkage.slider_home": 5.0}, r"ankle\.linkage\.slider_home must be in"),
    ],
)
def test_bad_overrides_name_field_and_range(overrides, match) -> None:
    with pytest.raises(DeviceError, match=match):
        DEVICE.with_overrides(overrides)
