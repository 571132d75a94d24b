"""Published finite-state impedance tables -> our convention (DESIGN.md "Conventions").

Sup et al. (2009) write, per phase, tau = k (theta - theta_e) + b theta_dot with the ankle angle
positive in *dorsiflexion*, k in N m/deg, b in N m s/deg and theta_e in deg; their tau is the
moment that resists the deflection (a stiff spring pulls the ankle back to theta_e), i.e. it is
positive in the plantarflexing sense when the ankle is dorsiflexed past theta_e.

Ours: ankle angle + = plantarflexion, torque + = plantarflexion, SI units, and
tau = k (theta_eq - theta) - b theta_dot. With theta = -theta_sup, theta_eq = -theta_e,
theta_dot = -theta_dot_sup and tau = tau_sup:
    tau = k (theta_sup - theta_e) + b theta_dot_sup = k (theta_eq - theta) - b theta_dot,
so k and b keep their (positive) values, only converted per radian, and the equilibrium angle
changes sign. Sup's push-off equilibrium of -16 deg becomes +16 deg of plantarflexion.

The subjects' body masses are not given with those tables, so a per-kg value needs a mass the
caller states (`per_kg`); nothing here guesses one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ImpedanceError
from .law import ImpedanceSet

DEG_PER_RAD = 180.0 / math.pi


@dataclass(frozen=True)
class PublishedRow:
    """One phase row of a published table, in its own units and convention."""

    stiffness_nm_per_deg: float  # k [N m/deg]
    damping_nms_per_deg: float  # b [N m s/deg]
    equilibrium_deg: float  # theta_e [deg], dorsiflexion positive


# Sup, Varol, Mitchell, Withrow, Goldfarb, IEEE/ASME T-Mech 14(6) 2009, Table III, ankle, 2.8 km/h
# (copied from shared data impedance_references.md; phase names are an interpretation).
SUP_2009_ANKLE: dict[str, PublishedRow] = {
    "early_stance": PublishedRow(3.0, 0.04, -1.0),
    "mid_stance": PublishedRow(5.0, 0.04, 0.0),
    "push_off": PublishedRow(5.0, 0.01, -16.0),
    "early_swing": PublishedRow(0.4, 0.05, 0.0),
    "late_swing": PublishedRow(0.7, 0.03, 0.0),
}


def from_dorsiflexion_positive(row: PublishedRow) -> ImpedanceSet:
    """Convert a dorsiflexion-positive, per-degree row to our plantarflexion-positive SI set."""
    if row.stiffness_nm_per_deg < 0.0 or row.damping_nms_per_deg < 0.0:
        raise ImpedanceError(
            f"published row: stiffness and damping must be >= 0, got k={row.stiffness_nm_per_deg}"
            f" N m/deg, b={row.damping_nms_per_deg} N m s/deg"
        )
    return ImpedanceSet(
        stiffness=row.stiffness_nm_per_deg * DEG_PER_RAD,
        damping=row.damping_nms_per_deg * DEG_PER_RAD,
        equilibrium_angle=-math.radians(row.equilibrium_deg),
        feedforward_torque=0.0,
    )


def per_kg(value: float, body_mass: float) -> float:
    """Normalise an absolute value by a body mass the caller knows [kg]."""
    if not (math.isfinite(body_mass) and body_mass > 0.0):
        raise ImpedanceError(f"body_mass: must be > 0 kg, got {body_mass!r}")
    return value / body_mass
