"""Errors of the safety layer."""

from __future__ import annotations


class SafetyError(RuntimeError):
    """Base class of the safety layer's errors."""


class LimitsError(SafetyError, ValueError):
    """A safety limit is missing or outside its allowed range; the message names it."""


class ResetRefusedError(SafetyError):
    """`reset()` was refused because the cause of a latched fault persists."""
