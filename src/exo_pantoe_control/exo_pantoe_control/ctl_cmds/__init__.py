"""Command groups of `exo-pantoe-ctl` (entry point: `exo_pantoe_control.ctl:main`).

Pure parts (no rclpy): `parser`, `values`, `msgyaml`, `rate`, `errors`. The command modules
(`lifecycle`, `params`, `topic`, `hal`) and `session` need rclpy and are imported on use.
"""

from .errors import (
    BadValueError,
    CtlError,
    NoAnswerError,
    NodeNotFoundError,
    RefusedError,
    ServiceTimeoutError,
    UnknownTopicError,
)

__all__ = [
    "BadValueError",
    "CtlError",
    "NoAnswerError",
    "NodeNotFoundError",
    "RefusedError",
    "ServiceTimeoutError",
    "UnknownTopicError",
]
