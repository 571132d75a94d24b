"""Declared, range-checked parameters: one spec list drives declaration, validation and docs.

`validate()` is pure (no rclpy) so cores and tests can use it; `declare()` and
`install_validation()` bind a spec list to a node: descriptors carry the ranges (visible to
`exo-pantoe-ctl param describe`), and a set-parameters callback refuses a bad live change with
a message naming the field and its allowed range.
"""

from __future__ import annotations

import array
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .errors import ParameterError


@dataclass(frozen=True)
class ParamSpec:
    name: str
    default: Any
    description: str
    min: float | None = None
    max: float | None = None
    choices: tuple[Any, ...] | None = None
    read_only: bool = False  # may not change while the node runs (set before configure)

    def check(self, value: Any) -> str | None:
        """None if `value` is allowed, else a message naming the field and the allowed range."""
        kind = type(self.default)
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if kind is bool:
            if not isinstance(value, bool):
                return f"{self.name}: expected true or false, got {value!r}"
        elif kind in (int, float):
            if isinstance(value, bool) or not isinstance(value, kind):
                return f"{self.name}: expected {kind.__name__}, got {value!r}"
            if kind is float and not math.isfinite(value):
                return f"{self.name}: must be finite, got {value!r}"
        elif kind is list:
            # rclpy hands array parameters to the set-parameters callback as array.array
            if isinstance(value, array.array):
                value = list(value)
            if not isinstance(value, list | tuple):
                return f"{self.name}: expected a list, got {value!r}"
        elif not isinstance(value, kind):
            return f"{self.name}: expected {kind.__name__}, got {value!r}"
        if self.choices is not None:
            items = value if isinstance(value, list | tuple) else [value]
            bad = [v for v in items if v not in self.choices]
            if bad:
                allowed = ", ".join(repr(c) for c in self.choices)
                return f"{self.name}: {bad[0]!r} is not one of {allowed}"
        if self.min is not None and isinstance(value, int | float) and value < self.min:
            return f"{self.name}: {value!r} is outside the allowed range {self._range()}"
        if self.max is not None and isinstance(value, int | float) and value > self.max:
            return f"{self.name}: {value!r} is outside the allowed range {self._range()}"
        return None

    def _range(self) -> str:
        lo = "-inf" if self.min is None else f"{self.min:g}"
        hi = "inf" if self.max is None else f"{self.max:g}"
        return f"[{lo}, {hi}]"


def validate(specs: Sequence[ParamSpec], values: Mapping[str, Any]) -> list[str]:
    """Errors for every value in `values` that its spec refuses, and for unknown names."""
    by_name = {s.name: s for s in specs}
    errors: list[str] = []
    for name, value in values.items():
        spec = by_name.get(name)
        if spec is None:
            continue  # parameters of other layers (e.g. backend ones) are checked there
        err = spec.check(value)
        if err is not None:
            errors.append(err)
    return errors


def check_all(specs: Sequence[ParamSpec], values: Mapping[str, Any]) -> None:
    """Raise ParameterError listing every refused value."""
    errors = validate(specs, values)
    if errors:
        raise ParameterError("; ".join(errors))


def declare(node: Any, specs: Sequence[ParamSpec]) -> None:
    """Declare each spec on an rclpy node, with a descriptor carrying its range."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    for spec in specs:
        desc = ParameterDescriptor(description=spec.description, read_only=False)
        extra = []
        if spec.choices is not None:
            extra.append("one of " + ", ".join(repr(c) for c in spec.choices))
        if isinstance(spec.default, float) and spec.min is not None and spec.max is not None:
            desc.floating_point_range = [
                FloatingPointRange(from_value=float(spec.min), to_value=float(spec.max))
            ]
        elif (
            isinstance(spec.default, int)
            and not isinstance(spec.default, bool)
            and spec.min is not None
            and spec.max is not None
        ):
            desc.integer_range = [IntegerRange(from_value=int(spec.min), to_value=int(spec.max))]
        elif spec.min is not None or spec.max is not None:
            extra.append(f"range {spec._range()}")
        if isinstance(spec.default, list):
            # rclpy cannot infer the type of an empty list; our list parameters are strings
            # unless the default says otherwise.
            desc.type = _array_type(spec.default)
        if spec.read_only:
            extra.append("fixed once configured")
        if extra:
            desc.additional_constraints = "; ".join(extra)
        node.declare_parameter(spec.name, spec.default, desc)


def _array_type(default: list[Any]) -> int:
    from rcl_interfaces.msg import ParameterType

    if default and all(isinstance(v, bool) for v in default):
        return int(ParameterType.PARAMETER_BOOL_ARRAY)
    if default and all(isinstance(v, int) for v in default):
        return int(ParameterType.PARAMETER_INTEGER_ARRAY)
    if default and all(isinstance(v, float) for v in default):
        return int(ParameterType.PARAMETER_DOUBLE_ARRAY)
    return int(ParameterType.PARAMETER_STRING_ARRAY)


def values(node: Any, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Current values of the declared specs."""
    out: dict[str, Any] = {}
    for spec in specs:
        value = node.get_parameter(spec.name).value
        if isinstance(spec.default, list) and isinstance(value, tuple):
            value = list(value)
        out[spec.name] = value
    return out


def install_validation(
    node: Any,
    specs: Sequence[ParamSpec],
    extra: Callable[[Mapping[str, Any]], list[str]] | None = None,
    is_configured: Callable[[], bool] | None = None,
) -> None:
    """Refuse bad live changes; `extra` may add cross-field checks on the would-be values."""
    from rcl_interfaces.msg import SetParametersResult

    by_name = {s.name: s for s in specs}

    def callback(params: list[Any]) -> Any:
        proposed = {p.name: p.value for p in params}
        errors = validate(specs, proposed)
        if is_configured is not None and is_configured():
            errors += [
                f"{name}: fixed once configured (clean up the node to change it)"
                for name in proposed
                if name in by_name and by_name[name].read_only
            ]
        if extra is not None and not errors:
            merged = {s.name: node.get_parameter(s.name).value for s in specs}
            merged.update(proposed)
            errors += extra(merged)
        if errors:
            return SetParametersResult(successful=False, reason="; ".join(errors))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)
