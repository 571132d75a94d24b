"""Errors of the device description."""

from __future__ import annotations


class DeviceError(ValueError):
    """A device parameter is unknown or out of its allowed range (the message names both)."""
