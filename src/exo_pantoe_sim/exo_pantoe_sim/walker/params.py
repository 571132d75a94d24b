"""Walker parameters in the paper's dimensionless units.

Masses are ratios (the paper normalises by leg mass; only ratios enter the dynamics), lengths are
per leg length l (hip to ankle), stiffnesses are k / (m_leg g l), time is per sqrt(l / g).
The paper gives no numbers for masses, stiffnesses or slope: the defaults below are our
assumptions (see docs/walker.md), chosen so that both the rigid and the segmented foot walk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Literal

from .errors import WalkerParameterError

FootKind = Literal["point", "rigid", "segmented"]
FOOT_KINDS: tuple[str, ...] = ("point", "rigid", "segmented")


@dataclass(frozen=True)
class WalkerParams:
    """One walker; `validate()` runs on construction and names the offending field."""

    foot: FootKind = "segmented"
    foot_length: float = 0.1875  # heel to toe tip, per leg length (the paper's Figs. 4-5)
    foot_ratio: float = 0.3  # heel-to-ankle over ankle-to-toe-tip distance
    toe_fraction: float = 0.3  # toe segment as a fraction of the ankle-to-toe-tip distance
    hip_mass: float = 2.0  # per leg mass
    leg_mass: float = 1.0  # the unit of mass (kept as an option so that 0 gives Garcia's model)
    foot_mass: float = 0.05  # foot without toe, per leg mass
    toe_mass: float = 0.01  # per leg mass
    ankle_stiffness: float = 3.0  # k / (m_leg g l)
    toe_stiffness: float = 0.05  # k / (m_leg g l)
    slope: float = 0.04  # rad, downhill
    max_leg_angle: float = 1.0  # rad from the slope normal; beyond it the walker has fallen
    lock_ankle_in_heel_phase: bool = True  # stance ankle locked from heel strike to foot strike

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise WalkerParameterError naming the first field outside its range."""
        if self.foot not in FOOT_KINDS:
            raise WalkerParameterError(f"foot must be one of {FOOT_KINDS}, got {self.foot!r}")
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("foot", "lock_ankle_in_heel_phase"):
                continue
            if not (isinstance(value, int | float) and math.isfinite(value)):
                raise WalkerParameterError(f"{f.name} must be a finite number, got {value!r}")
        _check("foot_length", self.foot_length, 0.0, 1.0)
        _check("foot_ratio", self.foot_ratio, 0.0, 10.0)
        _check("toe_fraction", self.toe_fraction, 0.0, 1.0)
        _check("hip_mass", self.hip_mass, 0.0, 1e6)
        _check("leg_mass", self.leg_mass, 0.0, 1e6)
        _check("foot_mass", self.foot_mass, 0.0, 1e6)
        _check("toe_mass", self.toe_mass, 0.0, 1e6)
        _check("ankle_stiffness", self.ankle_stiffness, 0.0, 1e6)
        _check("toe_stiffness", self.toe_stiffness, 0.0, 1e6)
        _check("slope", self.slope, -0.5, 0.5)
        _check("max_leg_angle", self.max_leg_angle, 0.1, 1.5)
        if self.hip_mass + self.leg_mass <= 0.0:
            raise WalkerParameterError("hip_mass + leg_mass must be > 0 (the walker has no mass)")
        if self.leg_mass == 0.0 and self.foot_mass == 0.0:
            raise WalkerParameterError(
                "foot_mass must be > 0 when leg_mass is 0: a massless swing leg is singular"
            )
        if self.foot != "point" and self.foot_length <= 0.0:
            raise WalkerParameterError(
                f"foot_length must be in (0, 1] for the {self.foot} foot, got {self.foot_length}"
            )

    @property
    def heel_length(self) -> float:
        """Heel to ankle distance a (zero for the point foot)."""
        if self.foot == "point":
            return 0.0
        return self.foot_length * self.foot_ratio / (1.0 + self.foot_ratio)

    @property
    def forefoot_length(self) -> float:
        """Ankle to toe tip distance b."""
        if self.foot == "point":
            return 0.0
        return self.foot_length / (1.0 + self.foot_ratio)

    @property
    def midfoot_length(self) -> float:
        """Ankle to toe joint distance."""
        return self.forefoot_length * (1.0 - self.toe_fraction)

    @property
    def toe_length(self) -> float:
        """Toe joint to toe tip distance."""
        return self.forefoot_length * self.toe_fraction

    def with_(self, **changes: object) -> WalkerParams:
        """A validated copy with some fields changed."""
        return replace(self, **changes)  # type: ignore[arg-type]


def _check(name: str, value: float, lo: float, hi: float) -> None:
    if not lo <= value <= hi:
        raise WalkerParameterError(f"{name} must be in [{lo}, {hi}], got {value}")


def simplest_walker(slope: float = 0.009) -> WalkerParams:
    """Garcia et al. (1998): point feet, hip mass only, swing-leg mass 1e-4 of it at the foot."""
    return WalkerParams(
        foot="point",
        foot_length=0.0,
        foot_ratio=0.0,
        hip_mass=1.0,
        leg_mass=0.0,
        foot_mass=1e-4,
        toe_mass=0.0,
        ankle_stiffness=0.0,
        toe_stiffness=0.0,
        slope=slope,
    )
