"""The impedance law: signs, continuity across phase changes, clamps."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.impedance.errors import ImpedanceError
from exo_pantoe_control.impedance.law import TRANSPARENT, Blender, ImpedanceSet, clamp

finite = st.floats(-1.0, 1.0, allow_nan=False)
sets = st.builds(
    ImpedanceSet,
    st.floats(0.0, 500.0),
    st.floats(0.0, 10.0),
    st.floats(-0.5, 0.5),
    st.floats(-50.0, 50.0),
)


def test_spring_pulls_towards_equilibrium() -> None:
    # Ankle + = plantarflexion: dorsiflexed past a neutral equilibrium -> plantarflexing torque.
    s = ImpedanceSet(stiffness=300.0, damping=2.0, equilibrium_angle=0.0)
    assert s.torque(angle=-0.1, velocity=0.0) == pytest.approx(30.0)
    assert s.torque(angle=+0.1, velocity=0.0) == pytest.approx(-30.0)


def test_damping_opposes_velocity() -> None:
    s = ImpedanceSet(stiffness=0.0, damping=2.0, equilibrium_angle=0.0)
    assert s.torque(0.0, 1.5) == pytest.approx(-3.0)
    assert s.torque(0.0, -1.5) == pytest.approx(3.0)


def test_feedforward_adds_and_scaling_keeps_equilibrium() -> None:
    s = ImpedanceSet(10.0, 1.0, 0.2, 5.0)
    assert s.torque(0.2, 0.0) == pytest.approx(5.0)
    half = s.scaled(0.5)
    assert half.equilibrium_angle == 0.2
    assert half.torque(0.0, 0.0) == pytest.approx(0.5 * s.torque(0.0, 0.0))


@pytest.mark.parametrize("field", ["stiffness", "damping"])
def test_negative_gains_refused_naming_field(field: str) -> None:
    kwargs = {"stiffness": 1.0, "damping": 1.0, "equilibrium_angle": 0.0, field: -1.0}
    with pytest.raises(ImpedanceError, match=field):
        ImpedanceSet(**kwargs)


def test_nan_refused() -> None:
    with pytest.raises(ImpedanceError, match="equilibrium_angle"):
        ImpedanceSet(1.0, 1.0, math.nan)


@given(a=sets, b=sets, theta=finite, omega=finite)
def test_torque_continuous_across_a_phase_change(
    a: ImpedanceSet, b: ImpedanceSet, theta: float, omega: float
) -> None:
    blend = 0.03
    bl = Blender(a, blend)
    bl.reset(a)
    t_switch = 1.0
    before = bl.value(t_switch).torque(theta, omega)
    bl.retarget(b, t_switch)
    at = bl.value(t_switch).torque(theta, omega)
    assert at == pytest.approx(before, abs=1e-9)
    # At a fixed state the torque moves linearly: one 1 ms tick is 1/30 of the total change.
    step = abs(bl.value(t_switch + 0.001).torque(theta, omega) - at)
    total = abs(b.torque(theta, omega) - a.torque(theta, omega))
    assert step == pytest.approx(total * (0.001 / blend), rel=1e-6, abs=1e-6)
    assert bl.value(t_switch + blend) == b


def test_retarget_mid_blend_starts_from_value_in_force() -> None:
    a = ImpedanceSet(100.0, 0.0, 0.0)
    b = ImpedanceSet(300.0, 0.0, 0.2)
    bl = Blender(a, 0.1)
    bl.retarget(b, 0.0)
    mid = bl.value(0.05)
    assert mid.stiffness == pytest.approx(200.0)
    bl.retarget(TRANSPARENT, 0.05)
    assert bl.value(0.05) == mid
    assert bl.value(0.16) == TRANSPARENT


def test_zero_blend_time_switches_at_once() -> None:
    b = ImpedanceSet(5.0, 0.0, 0.0)
    bl = Blender(TRANSPARENT, 0.0)
    bl.retarget(b, 2.0)
    assert bl.value(2.0) == b


def test_clamp_reports_saturation() -> None:
    assert clamp(5.0, -1.0, 0.0) == (0.0, True)
    assert clamp(-0.5, -1.0, 0.0) == (-0.5, False)
    assert clamp(-3.0, -1.0, 0.0) == (-1.0, True)
