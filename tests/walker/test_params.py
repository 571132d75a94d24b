from __future__ import annotations

import pytest

from exo_pantoe_sim.walker import WalkerParameterError, WalkerParams, simplest_walker


def test_defaults_are_valid_and_geometry_adds_up() -> None:
    p = WalkerParams()
    assert p.foot == "segmented"
    assert p.heel_length + p.forefoot_length == pytest.approx(p.foot_length)
    assert p.heel_length / p.forefoot_length == pytest.approx(p.foot_ratio)
    assert p.midfoot_length + p.toe_length == pytest.approx(p.forefoot_length)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("foot_ratio", -0.1),
        ("slope", 0.9),
        ("hip_mass", -1.0),
        ("ankle_stiffness", -2.0),
        ("foot_length", 1.5),
        ("toe_fraction", 1.2),
        ("max_leg_angle", 0.0),
    ],
)
def test_out_of_range_names_the_field(field: str, value: float) -> None:
    with pytest.raises(WalkerParameterError, match=field):
        WalkerParams(**{field: value})  # type: ignore[arg-type]


def test_unknown_foot_and_nan_are_refused() -> None:
    with pytest.raises(WalkerParameterError, match="foot"):
        WalkerParams(foot="wheel")  # type: ignore[arg-type]
    with pytest.raises(WalkerParameterError, match="slope"):
        WalkerParams(slope=float("nan"))


def test_massless_swing_leg_is_refused_but_garcia_is_accepted() -> None:
    with pytest.raises(WalkerParameterError, match="foot_mass"):
        WalkerParams(foot="point", leg_mass=0.0, foot_mass=0.0)
    p = simplest_walker()
    assert (p.hip_mass, p.leg_mass, p.foot_mass, p.heel_length) == (1.0, 0.0, 1e-4, 0.0)


def test_flat_foot_needs_a_length() -> None:
    with pytest.raises(WalkerParameterError, match="foot_length"):
        WalkerParams(foot="rigid", foot_length=0.0)
