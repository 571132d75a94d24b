"""Energy in continuous phases, Eq. 14 at impacts, and the energy balance of a limit cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_pantoe_sim.walker import Gait, WalkerParams
from exo_pantoe_sim.walker.dynamics import Dynamics
from exo_pantoe_sim.walker.phases import Phase, stance_constraints

GAITS = ["garcia_gait", "rigid_gait", "segmented_gait"]


@pytest.mark.parametrize("name", GAITS)
def test_energy_is_conserved_in_continuous_phases(
    name: str, request: pytest.FixtureRequest
) -> None:
    gait: Gait = request.getfixturevalue(name)
    assert gait.step.max_energy_drift < 1e-8


@pytest.mark.parametrize("name", GAITS)
def test_every_impact_is_inelastic_and_compressive(
    name: str, request: pytest.FixtureRequest
) -> None:
    gait: Gait = request.getfixturevalue(name)
    kinds = [i.kind for i in gait.step.impacts]
    assert kinds[-1] == "heel_strike"
    if gait.params.foot != "point":
        assert "foot_strike" in kinds
    for imp in gait.step.impacts:
        assert imp.velocity_residual < 1e-10
        assert imp.kinetic_after <= imp.kinetic_before + 1e-12
        assert imp.kinetic_after < imp.kinetic_before  # a real collision loses energy
        assert all(p >= 0.0 for p in imp.normal_impulses)


@pytest.mark.parametrize("name", GAITS)
def test_impact_losses_equal_potential_energy_released(
    name: str, request: pytest.FixtureRequest
) -> None:
    gait: Gait = request.getfixturevalue(name)
    p = gait.params
    total_mass = Dynamics(p).kin.total_mass
    released = total_mass * math.sin(p.slope) * gait.step.hip_advance  # g = 1
    assert gait.step.energy_lost == pytest.approx(released, rel=1e-6)


def test_push_off_phases_occur(rigid_gait: Gait, segmented_gait: Gait) -> None:
    assert Phase.TOE_TIP in [ph for ph, _ in rigid_gait.step.phases]
    assert Phase.TOE_JOINT in [ph for ph, _ in segmented_gait.step.phases]


vec8 = st.lists(st.floats(-0.5, 0.5), min_size=8, max_size=8).map(np.array)


@settings(max_examples=40)
@given(vec8, vec8, st.sampled_from(["rigid", "segmented"]), st.sampled_from(list(Phase)[1:]))
def test_eq14_projects_velocities_and_never_adds_energy(q, v, foot, phase) -> None:
    if foot == "rigid" and phase == Phase.TOE_JOINT:
        phase = Phase.FLAT
    dyn = Dynamics(WalkerParams(foot=foot))
    cons = stance_constraints(foot, phase)
    v_plus, _ = dyn.impact(q, v, cons)
    phi, _ = dyn.constraint_rows(q, v_plus, cons)
    assert np.max(np.abs(phi @ v_plus)) < 1e-9
    assert dyn.kinetic_energy(q, v_plus) <= dyn.kinetic_energy(q, v) + 1e-12
