"""The HAL's safety layer (pure): limits, watchdog, e-stop, thermal derating, fault latching."""

from .errors import LimitsError, ResetRefusedError, SafetyError
from .estop import EStop
from .layer import (
    MODE_CURRENT,
    MODE_DISABLED,
    OPEN_CIRCUIT,
    CommandRequest,
    JointFeedback,
    JointReadings,
    SafetyLayer,
    SafetyOutcome,
)
from .limits import JointSafetyLimits, from_device
from .status import LATCHED_FAULTS, Status
from .thermal import ThermalModel
from .watchdog import Watchdog

__all__ = [
    "LATCHED_FAULTS",
    "MODE_CURRENT",
    "MODE_DISABLED",
    "OPEN_CIRCUIT",
    "CommandRequest",
    "EStop",
    "JointFeedback",
    "JointReadings",
    "JointSafetyLimits",
    "LimitsError",
    "ResetRefusedError",
    "SafetyError",
    "SafetyLayer",
    "SafetyOutcome",
    "Status",
    "ThermalModel",
    "Watchdog",
    "from_device",
]
