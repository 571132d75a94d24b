"""Minimum toe clearance of the body's swings (body/clearance.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body import reference
from exo_pantoe_sim.body.clearance import minimum_toe_clearance, swings
from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.sim import BodySim, Trace, walk

P = body_params.load()


@pytest.fixture(scope="module")
def trace() -> Trace:
    gait = reference.load(1.1)
    return walk(BodySim(P, gait), 4 * gait.n)


def test_swings_are_the_long_unloaded_spells_that_end_in_contact() -> None:
    grf = np.full(2000, 500.0)
    grf[100:150] = 0.0  # 50 ms: a bounce, not a swing
    grf[400:800] = 0.0  # a swing
    grf[1500:] = 0.0  # unfinished at the end of the walk
    assert swings(grf, 0.001) == [(400, 800)]


def test_every_swing_is_measured_and_lifting_the_body_lifts_the_clearance(trace: Trace) -> None:
    for leg, column in (("r", 0), ("l", 1)):
        mtc = minimum_toe_clearance(P, trace, leg)
        assert mtc.size == len(swings(trace.grf[:, column], 0.001)) >= 3
        root = trace.root_q.copy()
        root[:, 1] += 0.010
        lifted = minimum_toe_clearance(P, dataclasses.replace(trace, root_q=root), leg)
        assert lifted == pytest.approx(mtc + 0.010, abs=1e-9)
        assert np.all(np.abs(mtc) < 0.05)  # near the ground, in the middle of the swing


def test_a_welded_toe_is_lower_in_swing_than_the_dorsiflexed_one(trace: Trace) -> None:
    # the shipped gait dorsiflexes the exo toe through swing (about 9 deg at its lowest point),
    # so holding it at 0 deg puts the toe tip lower: the rigid plate's scuff
    hinged = minimum_toe_clearance(P, trace, "r")
    welded = minimum_toe_clearance(P, trace, "r", welded_toe=True)
    assert np.all(welded < hinged - 0.005)


def test_an_unknown_leg_is_refused_naming_it(trace: Trace) -> None:
    with pytest.raises(BodyError, match="leg 'x' is not one of r, l"):
        minimum_toe_clearance(P, trace, "x")
