"""Lifecycle helpers: explicit transition outcomes (as ros2/demos lifecycle_py does)."""

from __future__ import annotations

from rclpy.lifecycle import TransitionCallbackReturn

SUCCESS = TransitionCallbackReturn.SUCCESS
FAILURE = TransitionCallbackReturn.FAILURE
ERROR = TransitionCallbackReturn.ERROR
