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
