"""Helpers shared by the in-process ROS tests."""

from __future__ import annotations

import time
from collections.abc import Callable


def wait_for(cond: Callable[[], bool], timeout: float = 5.0, poll: float = 0.005) -> bool:
    """Poll `cond` until it holds or `timeout` [s] passes; a last check decides."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(poll)
    return cond()
