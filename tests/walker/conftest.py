"""Shared fixtures: one fixed point per model, computed once per test session."""

from __future__ import annotations

import pytest

from exo_pantoe_sim.walker import Gait, WalkerParams, find_gait, simplest_walker


@pytest.fixture(scope="session")
def garcia_gait() -> Gait:
    return find_gait(simplest_walker(0.009))


@pytest.fixture(scope="session")
def rigid_gait() -> Gait:
    return find_gait(WalkerParams(foot="rigid"))


@pytest.fixture(scope="session")
def segmented_gait() -> Gait:
    return find_gait(WalkerParams(foot="segmented"))
