"""Published tables -> our convention (the issue's conversion test on Sup's push-off row)."""

from __future__ import annotations

import math

import pytest

from exo_pantoe_control.impedance.conversion import (
    SUP_2009_ANKLE,
    PublishedRow,
    from_dorsiflexion_positive,
    per_kg,
)
from exo_pantoe_control.impedance.errors import ImpedanceError


def test_sup_push_off_row() -> None:
    # Sup 2009 T-Mech Table III, phase 2: k 5.0 N m/deg, b 0.01 N m s/deg, theta_e -16 deg (DF+).
    ours = from_dorsiflexion_positive(SUP_2009_ANKLE["push_off"])
    assert ours.stiffness == pytest.approx(5.0 * 180.0 / math.pi)  # 286.5 N m/rad
    assert ours.stiffness == pytest.approx(286.48, abs=0.01)
    assert ours.damping == pytest.approx(0.573, abs=1e-3)  # N m s/rad
    assert ours.equilibrium_angle == pytest.approx(math.radians(16.0))  # plantarflexed, +
    # Physical check: at neutral (0 rad) the push-off spring plantarflexes the ankle (+ torque
    # in our convention), 286.5 x 0.279 = 80.0 N m.
    assert ours.torque(0.0, 0.0) == pytest.approx(80.0, abs=0.1)
    # Moving into plantarflexion (+ velocity) the damper resists: torque decreases.
    assert ours.torque(0.0, 1.0) < ours.torque(0.0, 0.0)


def test_same_physical_torque_in_both_conventions() -> None:
    row = PublishedRow(3.0, 0.04, -1.0)
    ours = from_dorsiflexion_positive(row)
    theta_sup_deg, omega_sup_deg = 7.0, -20.0  # dorsiflexed 7 deg, plantarflexing 20 deg/s
    tau_sup = row.stiffness_nm_per_deg * (theta_sup_deg - row.equilibrium_deg) + (
        row.damping_nms_per_deg * omega_sup_deg
    )
    tau_ours = ours.torque(-math.radians(theta_sup_deg), -math.radians(omega_sup_deg))
    assert tau_ours == pytest.approx(tau_sup)


def test_per_kg_needs_a_stated_mass() -> None:
    assert per_kg(286.5, 75.0) == pytest.approx(3.82)
    with pytest.raises(ImpedanceError, match="body_mass"):
        per_kg(286.5, 0.0)


def test_negative_published_stiffness_refused() -> None:
    with pytest.raises(ImpedanceError, match="stiffness"):
        from_dorsiflexion_positive(PublishedRow(-1.0, 0.0, 0.0))
