"""The HAL node's parameter declaration (rclpy): its own SPECS with ranges, beside the
`<backend>.<key>` overrides it declares automatically."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor

from exo_pantoe_control.common import params as param_specs
from exo_pantoe_control.hardware.params import SPECS, cross_check


def declare_hal_parameters(node: Any, is_configured: Callable[[], bool]) -> None:
    """Re-declare the auto-declared overrides of SPECS with their descriptors and ranges (the
    override value is kept), then install the live-change validation.

    An override that its own range refuses, or of another type than the default (YAML
    `rate_hz: 1000`), would make rclpy raise here, in the node's constructor; that one is
    declared untyped and unranged instead, so that configure judges it (an int for a float is
    fine) and refuses a bad one with a message naming it and its range."""
    bad: list[Any] = []
    for spec in SPECS:
        if node.has_parameter(spec.name):
            value = node.get_parameter(spec.name).value
            node.undeclare_parameter(spec.name)
            value = list(value) if isinstance(value, tuple) else value
            same_type = type(value) is type(spec.default) and (
                not isinstance(value, list)
                or all(type(v) is type(d) for v, d in zip(value, spec.default, strict=False))
            )
            if not same_type or spec.check(value) is not None:
                bad.append(spec)
    param_specs.declare(node, [s for s in SPECS if s not in bad])
    for spec in bad:
        node.declare_parameter(
            spec.name,
            spec.default,
            ParameterDescriptor(description=spec.description, dynamic_typing=True),
        )
    param_specs.install_validation(node, SPECS, extra=cross_check, is_configured=is_configured)
