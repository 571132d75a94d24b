"""Errors of the energy analysis (each names the bag and what is wrong)."""

from __future__ import annotations


class AnalysisError(Exception):
    """The analysis cannot proceed (no strides, missing topic, bad option)."""


class ForeignBagError(AnalysisError):
    """The bag holds no exo_pantoe SeaState topics: not one of ours."""
