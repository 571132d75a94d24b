"""Errors of the hardware layer (HAL core, calibration, node parameters)."""

from __future__ import annotations

from exo_pantoe_control.hardware.backend import BackendError


class HalError(RuntimeError):
    """The HAL core was used out of order or given something it cannot use."""


class CalibrationError(HalError):
    """A calibration file is unreadable or holds values out of range; the message names them."""


class ConfigureRefusedError(HalError):
    """The HAL node's configure was refused; the message names the field and why."""


__all__ = ["BackendError", "CalibrationError", "ConfigureRefusedError", "HalError"]
