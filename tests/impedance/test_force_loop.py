"""The SEA force loop: feedforward signs, limits, anti-windup, tracking on a blocked SEA."""

from __future__ import annotations

import math

import pytest

from exo_pantoe_control.impedance.errors import ImpedanceError
from exo_pantoe_control.impedance.force_loop import ForceLoop, ForceLoopGains, Transmission

from .plant import BlockedSea

TR = Transmission(
    torque_constant=0.0377,
    lead=0.004,
    efficiency_forward=0.9,
    efficiency_backward=0.8,
    friction_torque=0.004,
)
GAINS = ForceLoopGains(
    kp=0.02,
    ki=1.0,
    kd=0.0012,
    derivative_cutoff_hz=150.0,
    integrator_limit=1.0,
    current_limit=8.0,
)


def test_feedforward_holds_tension_with_positive_current() -> None:
    loop = ForceLoop(GAINS, TR)
    ff = loop.feedforward(100.0, 0.0)
    # 100 N x 4 mm / 2 pi / 0.9 / 37.7 mN m/A = 1.876 A
    assert ff == pytest.approx(100.0 * 0.004 / (2 * math.pi) / 0.9 / 0.0377)
    assert loop.feedforward(-100.0, 0.0) == pytest.approx(-ff)


def test_backdriven_feedforward_uses_backward_efficiency() -> None:
    loop = ForceLoop(GAINS, TR)
    # Tension but the nut moving back (motor velocity < 0): the load drives the motor.
    no_friction = ForceLoop(ForceLoopGains(**{**GAINS.__dict__, "friction_feedforward": 0.0}), TR)
    back = no_friction.feedforward(100.0, -1.0)
    assert back == pytest.approx(100.0 * 0.004 / (2 * math.pi) * 0.8 / 0.0377)
    assert loop.feedforward(0.0, 50.0) > 0.0  # friction in the direction of motion


def test_current_limited_by_hal_limit_and_integrator_held() -> None:
    loop = ForceLoop(GAINS, TR)
    first = loop.update(1e4, 0.0, 0.0, 0.001, current_limit=2.0)
    # Clipped from the first tick on, so nothing was integrated even then.
    assert first.saturated
    assert first.i_term == 0.0
    for _ in range(2000):  # 2 s of an unreachable force error
        terms = loop.update(1e4, 0.0, 0.0, 0.001, current_limit=2.0)
    assert terms.current == 2.0
    assert terms.saturated
    # Conditional integration: the integrator did not grow at all while clipped (ki e dt is
    # 10 A per tick here: unheld, it would sit at integrator_limit = 1 A).
    assert terms.i_term == first.i_term
    # Once the error reverses, the output leaves the limit at once (no windup to unwind).
    terms = loop.update(0.0, 200.0, 0.0, 0.001, current_limit=2.0)
    assert terms.current < 2.0
    # With no error left, the current goes to ~0 once the derivative kick of the step has
    # decayed (filter time constant ~1 ms); a wound-up integrator would hold ~1 A.
    for _ in range(50):
        terms = loop.update(0.0, 0.0, 0.0, 0.001, current_limit=2.0)
    assert abs(terms.current) < 0.05


def test_integrator_bounded() -> None:
    loop = ForceLoop(GAINS, TR)
    for _ in range(20000):
        terms = loop.update(10.0, 0.0, 0.0, 0.001, current_limit=math.inf)
    assert abs(terms.i_term) <= GAINS.integrator_limit + 1e-12


def test_bad_dt_refused() -> None:
    with pytest.raises(ImpedanceError, match="dt"):
        ForceLoop(GAINS, TR).update(0.0, 0.0, 0.0, 0.0, 1.0)


def test_bad_transmission_refused_naming_field() -> None:
    with pytest.raises(ImpedanceError, match="lead"):
        Transmission(0.0377, -0.004, 0.9, 0.8, 0.004)


@pytest.mark.parametrize("joint", ["ankle", "toe"])
def test_tracks_a_slow_sine_on_a_blocked_sea(joint: str) -> None:
    plant = BlockedSea(joint)
    loop = ForceLoop(GAINS, plant.transmission)
    errs = []
    for n in range(2000):
        t = n * 0.001
        desired = 60.0 + 40.0 * math.sin(2 * math.pi * 2.0 * t)  # tension (toe: tension only)
        terms = loop.update(desired, plant.force, plant.velocity, 0.001, 8.0)
        plant.step(terms.current, 0.001)
        if t > 0.5:
            errs.append(desired - plant.force)
    rms = math.sqrt(sum(e * e for e in errs) / len(errs))
    assert rms < 0.1 * 100.0  # < 10 % of the peak desired force


def test_slack_spring_clears_integral_and_asks_nothing() -> None:
    gains = ForceLoopGains(**{**GAINS.__dict__, "slack_force": 1.0, "slack_damping": 0.002})
    loop = ForceLoop(gains, TR)
    for _ in range(500):  # tension asked for and not reached: the integral builds up
        loop.update(50.0, 20.0, 0.0, 0.001, 3.0)
    # Slack now, and no tension asked: no current except damping of the nut's motion.
    terms = loop.update(0.0, 0.0, 0.0, 0.001, 3.0)
    assert terms.current == 0.0 and terms.i_term == 0.0
    terms = loop.update(0.0, 0.0, -10.0, 0.001, 3.0)
    assert terms.current == pytest.approx(0.02)  # opposes the nut running away
    # Slack but tension asked: drive the nut to take the slack up.
    assert loop.update(30.0, 0.0, 0.0, 0.001, 3.0).current > 0.0
