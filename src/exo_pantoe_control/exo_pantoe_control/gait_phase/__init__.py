"""gait_phase: HS/FF/MS/HO/TO detector (pure core; the node and CLI are thin adapters).

from exo_pantoe_control.gait_phase import GaitPhaseDetector, DetectorParams, DetectorInput
det = GaitPhaseDetector(DetectorParams(body_mass=75.0, sensor_set="fsr3"))
out = det.update(DetectorInput(time=t, tick=n, heel=h, forefoot=f, toe=o, ankle_angle=a))
"""

from .detector import DetectedEvent, DetectorInput, DetectorOutput, GaitPhaseDetector
from .errors import DetectorParameterError, GaitPhaseError, OfflineInputError
from .events import Event, Phase
from .pairing import TickPairer
from .params import DetectorParams

__all__ = [
    "DetectedEvent",
    "DetectorInput",
    "DetectorOutput",
    "DetectorParameterError",
    "DetectorParams",
    "Event",
    "GaitPhaseDetector",
    "GaitPhaseError",
    "OfflineInputError",
    "Phase",
    "TickPairer",
]
