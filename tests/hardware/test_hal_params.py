"""hardware_node's parameter specs and cross-field checks (pure)."""

from __future__ import annotations

from typing import Any

import pytest

from exo_pantoe_control.common.params import validate
from exo_pantoe_control.hardware.params import SPECS, cross_check

DEFAULTS = {s.name: s.default for s in SPECS}


def errors(**changes: Any) -> list[str]:
    values = {**DEFAULTS, **changes}
    return validate(SPECS, values) or cross_check(values)


def test_defaults_are_accepted() -> None:
    assert errors() == []


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"rate_hz": 0.5}, "rate_hz"),
        ({"clock": "wall"}, "clock"),
        ({"command_timeout": 0.0005}, "command_timeout"),  # shorter than a tick at 1 kHz
        ({"lockstep_wait_timeout": 0.0}, "lockstep_wait_timeout"),
        ({"expected_commands": ["ankle", "ankle"]}, "expected_commands"),
        ({"expected_commands": [], "clock": "lockstep"}, "expected_commands"),
        ({"calibration_pose": [0.0]}, "calibration_pose"),
        ({"calibration_pose": [0.0, -0.5]}, "calibration_pose"),  # toe below 0 deg
        ({"realtime_priority": 100}, "realtime_priority"),
        ({"diagnostics_rate_hz": 20.0}, "diagnostics_rate_hz"),
    ],
)
def test_bad_values_are_named(changes: dict[str, Any], name: str) -> None:
    errs = errors(**changes)
    assert errs
    assert errs[0].startswith(name)


def test_no_expected_commands_is_fine_in_realtime() -> None:
    assert errors(expected_commands=[], clock="realtime") == []


def test_params_file_lists_every_parameter_with_its_default() -> None:
    from pathlib import Path

    import yaml

    path = Path(__file__).resolve().parents[2] / "src/exo_pantoe_control/params/hardware_node.yaml"
    values = yaml.safe_load(path.read_text())["hardware_node"]["ros__parameters"]
    assert values == DEFAULTS
