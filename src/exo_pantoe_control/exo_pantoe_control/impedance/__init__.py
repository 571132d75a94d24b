"""Phase-scheduled impedance law + SEA force loop for the ankle and toe (pure), and the
`ankle_controller` / `toe_controller` nodes (`impedance.node`, the only module importing rclpy;
`impedance.convert` needs the message types).

    ctrl = for_joint(ControllerParams.from_mapping("ankle", overrides), DEVICE.ankle)
    current, state = ctrl.update(sample, PhaseInfo(tick, phase, cycle_percent))  # None: DISABLED
"""

from .controller import (
    ControllerStateData,
    PhaseInfo,
    SeaImpedanceController,
    SeaSample,
    for_joint,
    transmission_for,
)
from .conversion import SUP_2009_ANKLE, PublishedRow, from_dorsiflexion_positive, per_kg
from .errors import ControllerParameterError, ImpedanceError
from .law import TRANSPARENT, ImpedanceSet
from .params import ControllerParams, specs
from .toe import ToeMode

__all__ = [
    "SUP_2009_ANKLE",
    "TRANSPARENT",
    "ControllerParameterError",
    "ControllerParams",
    "ControllerStateData",
    "ImpedanceError",
    "ImpedanceSet",
    "PhaseInfo",
    "PublishedRow",
    "SeaImpedanceController",
    "SeaSample",
    "ToeMode",
    "for_joint",
    "from_dorsiflexion_positive",
    "per_kg",
    "specs",
    "transmission_for",
]
