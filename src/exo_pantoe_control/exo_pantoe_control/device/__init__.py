"""The EXO-PANTOE 1 device description (pure: no rclpy): geometry, linkages, actuator constants,
limits. One implementation, used by the HAL, the safety layer and the simulator."""

from exo_pantoe_control.device.description import (
    DEVICE,
    DerivedJoint,
    DeviceDescription,
    JointDescription,
)
from exo_pantoe_control.device.errors import DeviceError
from exo_pantoe_control.device.linkage import AnkleGuideBar, ToeLever
from exo_pantoe_control.device.motor import DriverConstants, MotorConstants

__all__ = [
    "DEVICE",
    "AnkleGuideBar",
    "DerivedJoint",
    "DeviceDescription",
    "DeviceError",
    "DriverConstants",
    "JointDescription",
    "MotorConstants",
    "ToeLever",
]
