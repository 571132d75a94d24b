"""Turn rclpy, rosbags and mcap_ros2 message objects into plain Python values to compare."""

from __future__ import annotations

import array
import dataclasses
import math
from typing import Any

import numpy as np


def plain(x: Any) -> Any:
    if hasattr(x, "get_fields_and_field_types"):  # rclpy message
        return {k: plain(getattr(x, k)) for k in x.get_fields_and_field_types()}
    if dataclasses.is_dataclass(x) and not isinstance(x, type):  # rosbags message
        return {
            f.name: plain(getattr(x, f.name))
            for f in dataclasses.fields(x)
            if not f.name.startswith("__") and not f.name.isupper()  # constants
        }
    slots = getattr(type(x), "__slots__", None)
    if slots and not isinstance(x, (str, bytes)):  # mcap_ros2 dynamic message
        return {k: plain(getattr(x, k)) for k in slots if not k.startswith("_")}
    if isinstance(x, bytes):
        return x[0] if len(x) == 1 else list(x)
    if isinstance(x, (list, tuple, array.array, np.ndarray)):
        return [plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x)
    if isinstance(x, (np.integer, int)) and not isinstance(x, bool):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def same(a: Any, b: Any) -> bool:
    """Equal, with NaN equal to NaN."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return (bool(a == b) and type(a) is type(b)) or (
        isinstance(a, (int, float))
        and isinstance(b, (int, float))
        and not isinstance(a, bool)
        and not isinstance(b, bool)
        and a == b
    )
