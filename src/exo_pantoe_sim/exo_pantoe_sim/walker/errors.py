"""Exception types of the passivity-based walker."""

from __future__ import annotations


class WalkerError(Exception):
    """Base class of every walker error."""


class WalkerParameterError(WalkerError, ValueError):
    """A model or analysis parameter is outside its allowed range (the message names it)."""


class SimulationError(WalkerError):
    """The equations of motion could not be integrated (singular system, integrator failure)."""


class GaitNotFoundError(WalkerError):
    """Newton iteration on the Poincare map did not converge to a period-one gait."""
