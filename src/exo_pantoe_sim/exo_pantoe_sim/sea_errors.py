"""Errors of the SEA plant and the sim backend's physics."""

from __future__ import annotations


class PlantError(ValueError):
    """A plant parameter is out of its allowed range (the message names field and range)."""
