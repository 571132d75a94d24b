"""Errors of the gait-phase detector."""

from __future__ import annotations

from ..common.errors import ParameterError


class GaitPhaseError(Exception):
    """Base class of the detector's errors."""


class DetectorParameterError(ParameterError, GaitPhaseError):
    """A detector parameter is outside its allowed range; the message names field and range."""


class OfflineInputError(GaitPhaseError, ValueError):
    """A CSV or bag given to `exo-pantoe-detect` cannot be used (names the column or topic)."""
