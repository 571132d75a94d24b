"""Command-line values <-> parameter values, pure (no rclpy).

A VALUE on the command line is parsed as YAML (as `ros2 param set` does), so `true`, `3`,
`0.5`, `[1, 2]` and `realtime` become bool, int, float, list and str. The result is then
coerced to the type the parameter already has, so `param set ankle_controller k 5` works on a
double parameter instead of failing with a type mismatch.
"""

from __future__ import annotations

import array
import math
import re
from typing import Any

import yaml

from .errors import BadValueError

# rcl_interfaces/msg/ParameterType constants (kept here so this module stays rclpy-free).
NOT_SET = 0
BOOL = 1
INTEGER = 2
DOUBLE = 3
STRING = 4
BYTE_ARRAY = 5
BOOL_ARRAY = 6
INTEGER_ARRAY = 7
DOUBLE_ARRAY = 8
STRING_ARRAY = 9

TYPE_NAMES: dict[int, str] = {
    NOT_SET: "not set",
    BOOL: "bool",
    INTEGER: "integer",
    DOUBLE: "double",
    STRING: "string",
    BYTE_ARRAY: "byte array",
    BOOL_ARRAY: "bool array",
    INTEGER_ARRAY: "integer array",
    DOUBLE_ARRAY: "double array",
    STRING_ARRAY: "string array",
}

# YAML 1.1 (PyYAML) reads `1e-3` as a string; people mean a number.
_EXPONENT_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")

_SCALAR_OF_ARRAY = {BOOL_ARRAY: BOOL, INTEGER_ARRAY: INTEGER, DOUBLE_ARRAY: DOUBLE}


def parse_value(text: str) -> Any:
    """YAML-parse one command-line value into bool/int/float/str/list."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise BadValueError(f"value {text!r} is not valid YAML: {exc}") from exc
    if value is None:
        if text.strip() in ("", "~", "null", "Null", "NULL"):
            raise BadValueError(f"value {text!r}: a parameter cannot be set to nothing")
        return text
    if isinstance(value, bool | int | float | str):
        return _number(value)
    if isinstance(value, list):
        for item in value:
            if not isinstance(item, bool | int | float | str):
                raise BadValueError(
                    f"value {text!r}: list items must be bool, int, float or str, got {item!r}"
                )
        return [_number(v) for v in value]
    # dicts, dates, ... have no parameter type: keep the text as a string.
    return text


def _number(value: Any) -> Any:
    if isinstance(value, str) and _EXPONENT_NUMBER.fullmatch(value):
        return float(value)
    return value


def infer_type(value: Any) -> int:
    """The parameter type a python value maps to (lists by their items)."""
    if isinstance(value, bool):
        return BOOL
    if isinstance(value, int):
        return INTEGER
    if isinstance(value, float):
        return DOUBLE
    if isinstance(value, str):
        return STRING
    if isinstance(value, list | tuple):
        items = list(value)
        if items and all(isinstance(v, bool) for v in items):
            return BOOL_ARRAY
        if items and all(isinstance(v, int) and not isinstance(v, bool) for v in items):
            return INTEGER_ARRAY
        if items and all(isinstance(v, int | float) and not isinstance(v, bool) for v in items):
            return DOUBLE_ARRAY
        if all(isinstance(v, str) for v in items):
            return STRING_ARRAY
        raise BadValueError(f"value {value!r}: a list must hold items of one type")
    raise BadValueError(f"value {value!r} has no parameter type")


def coerce(value: Any, type_id: int, name: str = "value") -> Any:
    """Convert `value` to the parameter type `type_id` where that loses nothing.

    NOT_SET (a parameter without a value, or dynamic typing) keeps the parsed type.
    """
    if type_id == NOT_SET:
        infer_type(value)  # refuses mixed lists
        return value
    if type_id == STRING:
        # `param set recorder topics_prefix 5` means the string "5".
        return value if isinstance(value, str) else _as_text(value)
    if type_id == DOUBLE:
        return _as_float(value, name)
    if type_id == INTEGER:
        return _as_int(value, name)
    if type_id == BOOL:
        if isinstance(value, bool):
            return value
        raise BadValueError(f"{name}: expected true or false, got {value!r}")
    if type_id in _SCALAR_OF_ARRAY or type_id == STRING_ARRAY:
        items = value if isinstance(value, list) else [value]
        scalar = _SCALAR_OF_ARRAY.get(type_id, STRING)
        return [coerce(v, scalar, f"{name}[{i}]") for i, v in enumerate(items)]
    if type_id == BYTE_ARRAY:
        raise BadValueError(f"{name}: byte-array parameters cannot be set from the command line")
    raise BadValueError(f"{name}: unknown parameter type {type_id}")


def _as_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _as_float(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise BadValueError(f"{name}: expected a number (double), got {value!r}")
    return float(value)


def _as_int(value: Any, name: str) -> int:
    if isinstance(value, bool):
        raise BadValueError(f"{name}: expected an integer, got {value!r}")
    if isinstance(value, int):
        return value
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    raise BadValueError(f"{name}: expected an integer, got {value!r}")


def format_value(value: Any) -> str:
    """One parameter value as YAML text (what `param get` prints)."""
    if isinstance(value, tuple | array.array):  # rclpy gives double/int arrays as array.array
        value = list(value)
    if isinstance(value, float):
        return _format_float(value)
    if isinstance(value, list):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    text = yaml.safe_dump(value, default_flow_style=True, width=10**9).strip()
    # safe_dump ends a bare scalar document with "\n..."; drop the end marker.
    return text.removesuffix("...").strip()


def _format_float(value: float) -> str:
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    return repr(value)
