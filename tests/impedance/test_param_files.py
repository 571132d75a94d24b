"""The shipped parameter files match the specs (same names, same defaults) and the case files
hold valid controller sections."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from exo_pantoe_control.impedance.params import ControllerParams, render_params_file, specs

PARAMS = Path(__file__).resolve().parents[2] / "src" / "exo_pantoe_control" / "params"
CASES = ("rigid_plate", "passive_toe", "active_toe")


@pytest.mark.parametrize("joint", ["ankle", "toe"])
def test_shipped_file_lists_every_default(joint: str) -> None:
    data = yaml.safe_load((PARAMS / f"{joint}_controller.yaml").read_text())
    values = data[f"{joint}_controller"]["ros__parameters"]
    assert {s.name: s.default for s in specs(joint)} == values
    ControllerParams.from_mapping(joint, values)
    # Regenerate with: python -c "from exo_pantoe_control.impedance.params import
    # render_params_file as r; print(r('ankle'), end='')" > params/ankle_controller.yaml
    assert (PARAMS / f"{joint}_controller.yaml").read_text() == render_params_file(joint)


@pytest.mark.parametrize("case", CASES)
def test_case_sections_are_valid(case: str) -> None:
    data = yaml.safe_load((PARAMS / "cases" / f"{case}.yaml").read_text())
    assert "ankle_controller" in data  # the ankle assists in all three cases
    assert ("toe_controller" in data) == (case == "active_toe")
    for node, section in data.items():
        joint = node.removesuffix("_controller")
        ControllerParams.from_mapping(joint, section["ros__parameters"] or {})
