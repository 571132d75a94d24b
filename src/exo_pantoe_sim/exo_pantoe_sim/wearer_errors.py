"""Exceptions of the wearer and foot-sensor models (`wearer.py`, `foot.py`, `gait_data.py`)."""

from __future__ import annotations


class WearerError(Exception):
    """Base class of the wearer / foot-sensor model errors."""


class WearerParameterError(WearerError, ValueError):
    """A wearer or foot-sensor parameter is out of range; the message names it and the range."""


class TimeWentBackwardsError(WearerError, ValueError):
    """`Wearer.state(t)` was called with a time earlier than the previous call."""


class GaitDataError(WearerError, RuntimeError):
    """The packaged normative gait data is missing or malformed."""
