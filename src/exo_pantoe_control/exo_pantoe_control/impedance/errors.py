"""Errors of the impedance area (law, force loop, controller parameters)."""

from __future__ import annotations

from exo_pantoe_control.common.errors import ParameterError


class ImpedanceError(ValueError):
    """Base of this area's errors: a bad input to the law, the force loop or the controller."""


class ControllerParameterError(ImpedanceError, ParameterError):
    """A controller parameter is refused; the message names the field and its allowed range."""
