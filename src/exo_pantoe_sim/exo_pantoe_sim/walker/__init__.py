"""Passivity-based walker of the paper (Section II.B-C): rigid and segmented flat feet.

Pure numpy/scipy. Narrow API: parameters, one step, gait search, disturbance test, maps.
"""

from .disturbance import DisturbanceResult, max_disturbance
from .errors import GaitNotFoundError, SimulationError, WalkerError, WalkerParameterError
from .gait import Gait, find_gait
from .params import WalkerParams, simplest_walker
from .simulate import Simulator, StepResult, walk

__all__ = [
    "DisturbanceResult",
    "Gait",
    "GaitNotFoundError",
    "SimulationError",
    "Simulator",
    "StepResult",
    "WalkerError",
    "WalkerParameterError",
    "WalkerParams",
    "find_gait",
    "max_disturbance",
    "simplest_walker",
    "walk",
]
