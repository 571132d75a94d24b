"""Controller parameters: defaults valid, bad values refused naming the field and range."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from exo_pantoe_control.gait_phase.events import Phase
from exo_pantoe_control.impedance.errors import ControllerParameterError
from exo_pantoe_control.impedance.params import ControllerParams, flatten, specs

PARAMS = Path(__file__).resolve().parents[2] / "src" / "exo_pantoe_control" / "params"
KEYS = {  # the params file's prefix of each phase (not the code's own table)
    Phase.LOADING: "loading",
    Phase.MID_STANCE: "mid_stance",
    Phase.TERMINAL_STANCE: "terminal_stance",
    Phase.PUSH_OFF: "push_off",
    Phase.SWING: "swing",
}


@pytest.mark.parametrize("joint", ["ankle", "toe"])
def test_defaults_are_valid(joint: str) -> None:
    """The defaults are the shipped params file's values, scaled as docs/controllers.md says:
    k = assistance x body_mass x stiffness_per_kg (b and feedforward likewise, theta_eq as is)."""
    shipped = yaml.safe_load((PARAMS / f"{joint}_controller.yaml").read_text())
    values = shipped[f"{joint}_controller"]["ros__parameters"]
    p = ControllerParams.from_mapping(joint)
    assert p["clock"] == "realtime"
    for name, value in values.items():
        assert p[name] == value, name
    gain = values["assistance"] * values["body_mass"]
    for phase, key in KEYS.items():
        got = p.phase_set(phase)
        assert got.stiffness == pytest.approx(gain * values[f"{key}.stiffness_per_kg"])
        assert got.damping == pytest.approx(gain * values[f"{key}.damping_per_kg"])
        assert got.equilibrium_angle == values[f"{key}.equilibrium_angle"]
        assert got.feedforward_torque == pytest.approx(gain * values[f"{key}.feedforward_per_kg"])


def test_documented_defaults() -> None:
    """A few defaults as docs/controllers.md states them (75 kg body mass)."""
    ankle = ControllerParams.from_mapping("ankle")
    push_off = ankle.phase_set(Phase.PUSH_OFF)
    assert push_off.stiffness == pytest.approx(0.1 * 75.0 * 2.2)  # assistance 0.1, 2.2 /kg
    assert push_off.equilibrium_angle == pytest.approx(0.387)  # 22.2 deg PF
    assert ankle.phase_set(Phase.MID_STANCE).stiffness == pytest.approx(0.1 * 75.0 * 5.1)
    toe = ControllerParams.from_mapping("toe")
    assert toe.phase_set(Phase.PUSH_OFF).feedforward_torque == pytest.approx(-1.5)
    assert toe.phase_set(Phase.PUSH_OFF).stiffness == 0.0


def test_per_kg_times_mass_times_assistance() -> None:
    p = ControllerParams.from_mapping(
        "ankle", {"body_mass": 80.0, "assistance": 0.5, "mid_stance": {"stiffness_per_kg": 5.0}}
    )
    assert p.phase_set(Phase.MID_STANCE).stiffness == pytest.approx(200.0)


def test_out_of_range_names_field_and_range() -> None:
    with pytest.raises(ControllerParameterError, match=r"assistance: 3\.0 .*\[0, 1\.5\]"):
        ControllerParams.from_mapping("ankle", {"assistance": 3.0})


def test_unknown_name_refused() -> None:
    with pytest.raises(ControllerParameterError, match=r"push_of\.stiffness_per_kg: unknown"):
        ControllerParams.from_mapping("ankle", {"push_of": {"stiffness_per_kg": 1.0}})


def test_toe_only_fields_refused_for_ankle() -> None:
    with pytest.raises(ControllerParameterError, match=r"toe\.trigger"):
        ControllerParams.from_mapping("ankle", {"toe.trigger": "angle_peak"})


def test_bad_trigger_choice() -> None:
    with pytest.raises(ControllerParameterError, match=r"toe\.trigger"):
        ControllerParams.from_mapping("toe", {"toe.trigger": "sometime"})


def test_cross_check_integrator_vs_current_limit() -> None:
    with pytest.raises(ControllerParameterError, match=r"force_loop\.integrator_limit"):
        ControllerParams.from_mapping(
            "ankle", {"force_loop.integrator_limit": 5.0, "force_loop.current_limit": 2.0}
        )


def test_toe_torque_clamped_to_tension_only() -> None:
    lo, hi = ControllerParams.from_mapping("toe").torque_bounds
    assert hi == 0.0
    assert lo < 0.0
    assert ControllerParams.from_mapping("ankle").torque_bounds[1] > 0.0


def test_flatten_nested() -> None:
    assert flatten({"a": {"b": 1, "c": {"d": 2}}}) == {"a.b": 1, "a.c.d": 2}


def test_unknown_joint() -> None:
    with pytest.raises(ControllerParameterError, match="joint"):
        specs("knee")
