"""The common parameter layer: pure validation, and refusal of bad live changes on a node."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.common.clock import ClockMode
from exo_pantoe_control.common.errors import ParameterError
from exo_pantoe_control.common.params import ParamSpec, check_all, validate

SPECS = [
    ParamSpec("rate_hz", 1000.0, "loop rate [Hz]", min=10.0, max=5000.0),
    ParamSpec("clock", "lockstep", "clock mode", choices=("realtime", "lockstep")),
    ParamSpec("depth", 10, "queue depth", min=1, max=100),
    ParamSpec("enabled", True, "flag"),
    ParamSpec("joints", ["ankle", "toe"], "joints", choices=("ankle", "toe")),
]


def test_defaults_are_valid() -> None:
    assert validate(SPECS, {s.name: s.default for s in SPECS}) == []


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [
        ("rate_hz", 5.0, "rate_hz: 5.0 is outside the allowed range [10, 5000]"),
        ("rate_hz", math.nan, "rate_hz: must be finite"),
        ("rate_hz", "fast", "rate_hz: expected float"),
        ("clock", "wallclock", "clock: 'wallclock' is not one of 'realtime', 'lockstep'"),
        ("depth", 0, "depth: 0 is outside the allowed range [1, 100]"),
        ("depth", True, "depth: expected int"),
        ("enabled", 1, "enabled: expected true or false"),
        ("joints", ["ankle", "knee"], "joints: 'knee' is not one of"),
    ],
)
def test_bad_values_name_field_and_range(name: str, value: Any, fragment: str) -> None:
    errors = validate(SPECS, {name: value})
    assert len(errors) == 1
    assert fragment in errors[0]
    with pytest.raises(ParameterError, match=name):
        check_all(SPECS, {name: value})


def test_int_accepted_for_float() -> None:
    assert validate(SPECS, {"rate_hz": 500}) == []


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_range_check_agrees_with_bounds(x: float) -> None:
    errors = validate(SPECS, {"rate_hz": x})
    assert (errors == []) == (10.0 <= x <= 5000.0)


def test_clock_mode_parse() -> None:
    assert ClockMode.parse("lockstep") is ClockMode.LOCKSTEP
    with pytest.raises(ParameterError, match="clock: 'sim' is not one of realtime, lockstep"):
        ClockMode.parse("sim")


@pytest.mark.ros
def test_live_change_refused_with_field_name() -> None:
    import rclpy
    from rclpy.parameter import Parameter

    from exo_pantoe_control.common.params import declare, install_validation, values

    rclpy.init()
    try:
        node = rclpy.create_node("param_test")
        declare(node, SPECS)
        install_validation(node, SPECS)
        assert values(node, SPECS)["joints"] == ["ankle", "toe"]
        bad = node.set_parameters([Parameter("rate_hz", Parameter.Type.DOUBLE, 1.0)])[0]
        assert not bad.successful
        assert "rate_hz" in bad.reason and "10" in bad.reason and "5000" in bad.reason
        assert node.get_parameter("rate_hz").value == 1000.0  # nothing changed
        good = node.set_parameters([Parameter("rate_hz", Parameter.Type.DOUBLE, 500.0)])[0]
        assert good.successful
        assert node.get_parameter("rate_hz").value == 500.0
        node.destroy_node()
    finally:
        rclpy.shutdown()


def test_array_parameter_values_as_rclpy_hands_them() -> None:
    """rclpy passes array parameters to the set callback as array.array."""
    import array

    pose = ParamSpec("pose", [0.0, 0.0], "angles [rad]")
    assert validate([pose], {"pose": array.array("d", [0.1, 0.0])}) == []
    assert validate(SPECS, {"joints": ["ankle", "knee"]}) != []
