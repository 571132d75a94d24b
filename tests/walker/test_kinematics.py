"""T = dx/dq and its convective term against finite differences."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_sim.walker import WalkerParams
from exo_pantoe_sim.walker.dynamics import Dynamics
from exo_pantoe_sim.walker.kinematics import Kinematics

KIN = Kinematics(WalkerParams(foot="segmented"))
vec8 = st.lists(st.floats(-1.0, 1.0), min_size=8, max_size=8).map(np.array)


@given(vec8)
def test_jacobian_matches_finite_differences(q: np.ndarray) -> None:
    jac = KIN.jacobians(q)
    h = 1e-6
    for i in range(8):
        dq = np.zeros(8)
        dq[i] = h
        fd = (KIN.positions(q + dq) - KIN.positions(q - dq)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, i], fd, atol=1e-8)


@given(vec8, vec8)
def test_convective_term_is_time_derivative_of_jacobian(q: np.ndarray, v: np.ndarray) -> None:
    h = 1e-6
    fd = (KIN.jacobians(q + h * v) @ v - KIN.jacobians(q - h * v) @ v) / (2 * h)
    np.testing.assert_allclose(KIN.convective(q, v), fd, atol=1e-7)


@given(vec8)
def test_mass_matrix_is_symmetric_positive_semidefinite(q: np.ndarray) -> None:
    mq = Dynamics(WalkerParams()).mass_matrix(q)
    np.testing.assert_allclose(mq, mq.T, atol=1e-14)
    assert np.min(np.linalg.eigvalsh(mq)) > -1e-12
