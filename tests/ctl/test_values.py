"""Command-line values -> parameter values (pure)."""

from __future__ import annotations

import array
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.ctl_cmds import values
from exo_pantoe_control.ctl_cmds.errors import BadValueError


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("true", True),
        ("False", False),
        ("3", 3),
        ("-0.25", -0.25),
        ("1e-3", 1e-3),
        ("[2E+2, x]", [200.0, "x"]),
        ("lockstep", "lockstep"),
        ("'5'", "5"),
        ("[1, 2, 3]", [1, 2, 3]),
        ("[0.5, 1]", [0.5, 1]),
        ("[ankle, toe]", ["ankle", "toe"]),
        ("[]", []),
        ("{a: 1}", "{a: 1}"),  # no parameter type for a mapping: kept as text
    ],
)
def test_parse_value(text: str, expected: object) -> None:
    got = values.parse_value(text)
    assert got == expected
    assert type(got) is type(expected)


@pytest.mark.parametrize("text", ["", "~", "null"])
def test_parse_value_refuses_nothing(text: str) -> None:
    with pytest.raises(BadValueError, match="cannot be set to nothing"):
        values.parse_value(text)


def test_parse_value_refuses_nested_list() -> None:
    with pytest.raises(BadValueError, match="list items"):
        values.parse_value("[[1], 2]")


def test_parse_value_bad_yaml_names_value() -> None:
    with pytest.raises(BadValueError, match="not valid YAML"):
        values.parse_value("[1, 2")


def test_coerce_to_existing_type() -> None:
    assert values.coerce(5, values.DOUBLE) == 5.0
    assert type(values.coerce(5, values.DOUBLE)) is float
    assert values.coerce(4.0, values.INTEGER) == 4
    assert values.coerce(5, values.STRING) == "5"
    assert values.coerce(True, values.STRING) == "true"
    assert values.coerce([1, 2], values.DOUBLE_ARRAY) == [1.0, 2.0]
    assert values.coerce(3, values.INTEGER_ARRAY) == [3]
    assert values.coerce(["a"], values.NOT_SET) == ["a"]


@pytest.mark.parametrize(
    ("value", "type_id", "match"),
    [
        ("abc", values.DOUBLE, "gain: expected a number"),
        (True, values.DOUBLE, "gain: expected a number"),
        (0.5, values.INTEGER, "gain: expected an integer"),
        (1, values.BOOL, "gain: expected true or false"),
        ([1, "a"], values.INTEGER_ARRAY, r"gain\[1\]: expected an integer"),
        ([1], values.BYTE_ARRAY, "byte-array"),
    ],
)
def test_coerce_refuses_naming_the_field(value: object, type_id: int, match: str) -> None:
    with pytest.raises(BadValueError, match=match):
        values.coerce(value, type_id, "gain")


def test_infer_type() -> None:
    assert values.infer_type(True) == values.BOOL
    assert values.infer_type(1) == values.INTEGER
    assert values.infer_type(1.5) == values.DOUBLE
    assert values.infer_type("x") == values.STRING
    assert values.infer_type([1, 2]) == values.INTEGER_ARRAY
    assert values.infer_type([1, 2.5]) == values.DOUBLE_ARRAY
    assert values.infer_type([True]) == values.BOOL_ARRAY
    assert values.infer_type([]) == values.STRING_ARRAY
    with pytest.raises(BadValueError, match="one type"):
        values.infer_type([1, "a"])


def test_format_value() -> None:
    assert values.format_value(True) == "true"
    assert values.format_value(0.1) == "0.1"
    assert values.format_value(math.nan) == ".nan"
    assert values.format_value(-math.inf) == "-.inf"
    assert values.format_value("lockstep") == "lockstep"
    assert values.format_value((1.0, 2.5)) == "[1.0, 2.5]"
    assert values.format_value(["a", "b"]) == "[a, b]"
    assert values.format_value(array.array("d", [0.5, 0.0])) == "[0.5, 0.0]"


@given(st.one_of(st.booleans(), st.integers(), st.floats(allow_nan=False), st.text(min_size=1)))
def test_format_then_parse_round_trips(value: object) -> None:
    text = values.format_value(value)
    back = values.parse_value(text)
    assert back == value
    assert type(back) is type(value)
