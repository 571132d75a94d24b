from __future__ import annotations

import numpy as np
import pytest

from exo_pantoe_sim.walker import Gait, GaitNotFoundError, Simulator, WalkerParams, find_gait, walk


@pytest.mark.parametrize("name", ["rigid_gait", "segmented_gait"])
def test_default_flat_foot_gaits_are_stable_fixed_points(
    name: str, request: pytest.FixtureRequest
) -> None:
    g: Gait = request.getfixturevalue(name)
    assert g.residual < 1e-9
    assert g.stable
    assert 0.1 < g.speed < 1.0
    assert g.step_length > 0.2


def test_limit_cycle_attracts_a_perturbed_start(rigid_gait: Gait) -> None:
    sim = Simulator(rigid_gait.params, rtol=1e-9, atol=1e-10)
    q, v = sim.section_state(rigid_gait.z + np.array([0.0, 0.0, 0.0, 0.01, 0.01, 0.0]))
    steps = walk(sim, q, v, 12)
    assert all(s.failure is None for s in steps)
    end = sim.reduce(steps[-1].q, steps[-1].v)
    start_err = 0.01
    assert np.max(np.abs(end - rigid_gait.z)) < 0.2 * start_err


def test_newton_reports_failure_far_from_a_gait() -> None:
    with pytest.raises(GaitNotFoundError, match=r"failed|converge"):
        find_gait(
            WalkerParams(foot="rigid"),
            guess=np.array([0.6, 0.6, -0.6, -2.0, -2.0, 0.5]),
            max_iter=3,
        )


def test_free_ankle_soft_spring_gait_has_no_push_off_so_both_feet_agree() -> None:
    """docs/walker.md, assumption 3: with the ankle free from heel strike only soft ankles walk,
    and then the stance foot stays flat until the next heel strike."""
    guess = np.array([0.2567, 0.2567, -0.2091, -0.3386, -3.8386, -0.3711])
    speeds = []
    for foot in ("rigid", "segmented"):
        p = WalkerParams(foot=foot, lock_ankle_in_heel_phase=False, ankle_stiffness=0.2, slope=0.05)
        g = find_gait(p, guess=guess, rtol=1e-9)
        assert g.stable
        assert [ph.value for ph, _ in g.step.phases] == ["heel", "flat"]
        speeds.append(g.speed)
    assert speeds[0] == pytest.approx(speeds[1], abs=1e-7)
