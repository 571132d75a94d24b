from __future__ import annotations

import pytest

from exo_pantoe_sim.walker import Gait, Simulator, WalkerParameterError, max_disturbance
from exo_pantoe_sim.walker.disturbance import survives


def test_sweep_then_bisection_brackets_the_first_failure(garcia_gait: Gait) -> None:
    r = max_disturbance(garcia_gait, dh=0.002, h_max=0.05, tol=2.5e-4, steps=8)
    assert 0.0 < r.max_height < r.first_failure <= 0.05
    assert r.first_failure - r.max_height <= 0.002
    trials = {h: ok for h, ok, _ in r.trials}
    assert trials[r.max_height] is True
    assert trials[r.first_failure] is False
    assert r.failure_reason is not None


def test_zero_disturbance_survives_and_a_huge_one_does_not(garcia_gait: Gait) -> None:
    sim = Simulator(garcia_gait.params)
    assert survives(sim, garcia_gait, 0.0, 5) == (True, None)
    ok, why = survives(sim, garcia_gait, 0.2, 5)
    assert not ok
    assert why is not None


def test_bad_sweep_settings_name_the_field(garcia_gait: Gait) -> None:
    with pytest.raises(WalkerParameterError, match="dh"):
        max_disturbance(garcia_gait, dh=0.0)
    with pytest.raises(WalkerParameterError, match="steps"):
        max_disturbance(garcia_gait, steps=0)


def test_unstable_gait_is_refused(garcia_gait: Gait) -> None:
    import dataclasses

    import numpy as np

    unstable = dataclasses.replace(garcia_gait, eigenvalues=np.array([1.2 + 0j, 0.1 + 0j]))
    with pytest.raises(WalkerParameterError, match="stable"):
        max_disturbance(unstable)
