"""Bag-replay energy analysis: per stride, per joint, per phase (pure numpy over the bag)."""

from .energy import METRICS, PEAKS, JointSeries, interval_metrics, trapezoid, trapezoid_parts, zoh
from .errors import AnalysisError, ForeignBagError
from .report import BagEnergy, JointEnergy, analyse

__all__ = [
    "METRICS",
    "PEAKS",
    "AnalysisError",
    "BagEnergy",
    "ForeignBagError",
    "JointEnergy",
    "JointSeries",
    "analyse",
    "interval_metrics",
    "trapezoid",
    "trapezoid_parts",
    "zoh",
]
