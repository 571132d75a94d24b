"""Reduction to the simplest walking model (Garcia et al. 1998), gamma = 0.009."""

from __future__ import annotations

import json

import numpy as np
import pytest

from exo_pantoe_sim.walker import Gait, find_gait, simplest_walker
from exo_pantoe_sim.walker.cli import main

THETA, THETA_DOT, PERIOD, EIG = 0.2003109, -0.1998325, 3.8824638, 0.589


def test_fixed_point_matches_garcia(garcia_gait: Gait) -> None:
    g = garcia_gait
    # z = (stance angle, swing angle, their rates) just after heel strike
    assert g.z[0] == pytest.approx(THETA, abs=1e-4)
    assert g.z[2] == pytest.approx(THETA_DOT, abs=1e-4)
    assert g.z[1] == pytest.approx(-g.z[0], abs=1e-9)  # heel strike at phi = 2 theta
    assert g.period == pytest.approx(PERIOD, abs=1e-4)
    mods = np.sort(np.abs(g.eigenvalues))[::-1]
    assert mods[0] == pytest.approx(EIG, abs=2e-3)
    assert mods[1] == pytest.approx(EIG, abs=2e-3)
    assert mods[2] < 1e-3  # the section's zero eigenvalue
    assert g.stable


def test_integrator_tolerance_is_enough(garcia_gait: Gait) -> None:
    tighter = find_gait(simplest_walker(0.009), guess=garcia_gait.z, rtol=1e-12)
    np.testing.assert_allclose(tighter.z, garcia_gait.z, atol=1e-8)
    assert tighter.period == pytest.approx(garcia_gait.period, abs=1e-8)


def test_cli_gait_json_for_point_feet(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(
        [
            "gait",
            "--foot",
            "point",
            "--hip-mass",
            "1",
            "--leg-mass",
            "0",
            "--foot-mass",
            "1e-4",
            "--slope",
            "0.009",
            "--json",
        ]
    )
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["state"]["q"]["alpha_1"] == pytest.approx(THETA, abs=1e-4)
    assert out["state"]["qdot"]["alpha_1"] == pytest.approx(THETA_DOT, abs=1e-4)
    assert out["period"] == pytest.approx(PERIOD, abs=1e-4)
    assert out["max_abs_eigenvalue"] == pytest.approx(EIG, abs=2e-3)
    assert out["speed"] == pytest.approx(out["step_length"] / out["period"], rel=1e-6)


def test_compass_gait_matches_goswami() -> None:
    """Second anchor: Goswami et al.'s compass gait (m_h / m = 2, masses at leg centres, slope
    3 deg). Their fixed point, angles from the vertical in rad and rates in rad/s for l = 1 m,
    g = 9.81 m/s^2, is (0.2187, -0.3234, -0.3772, -1.0918); from the slope normal that is
    +-0.2711, and in sqrt(l/g) units the stance and swing rates are -0.3486 and -0.1204."""
    from exo_pantoe_sim.walker import WalkerParams

    p = WalkerParams(
        foot="point",
        foot_length=0.0,
        hip_mass=2.0,
        leg_mass=1.0,
        foot_mass=0.0,
        slope=np.deg2rad(3.0),
    )
    g = find_gait(p, guess=np.array([0.27, -0.27, -0.35, -0.12]))
    root_g = np.sqrt(9.81)
    np.testing.assert_allclose(
        g.z[:2], [0.2187 + np.deg2rad(3), -0.3234 + np.deg2rad(3)], atol=2e-4
    )
    np.testing.assert_allclose(g.z[2:], [-1.0918 / root_g, -0.3772 / root_g], atol=5e-4)
    assert g.stable
