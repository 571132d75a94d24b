"""Pack the HAL's fixed-layout messages straight into CDR bytes (no message objects).

Building a SeaState through its rclpy class and serialising it costs ~70 us in Python; one
`struct.pack` costs ~3 us. The HAL publishes six messages per tick on lockstep's critical path
(every other node waits for them), and fast mode writes the same bytes to its bag, so both pack
here. The layout is derived from the message class's own field list with the XCDR1 alignment
rules (little-endian, alignment relative to the end of the 4-byte encapsulation header), and the
bytes are those DDS delivers: padding zero, length a multiple of 4. `tests/hardware/test_wire.py`
checks them against rclpy's serialiser for random values.

Only messages made of a std_msgs/Header and primitive fields are supported (SeaState,
FootSensors, SimGroundTruth, MotorCommand); anything else raises at construction.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import Any

_ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little-endian
_NS = 1_000_000_000
_ORIGIN = 4
_CODES = {
    "boolean": ("?", 1),
    "octet": ("B", 1),
    "uint8": ("B", 1),
    "int8": ("b", 1),
    "uint16": ("H", 2),
    "int16": ("h", 2),
    "uint32": ("I", 4),
    "int32": ("i", 4),
    "float": ("f", 4),
    "uint64": ("Q", 8),
    "int64": ("q", 8),
    "double": ("d", 8),
}


class FixedCodec:
    """CDR for `msg_type` (Header + primitives) with a constant frame_id."""

    def __init__(self, msg_type: Any, frame_id: str) -> None:
        fields = dict(msg_type.get_fields_and_field_types())
        if fields.pop("header", None) != "std_msgs/Header":
            raise TypeError(f"{msg_type.__name__}: first field must be a std_msgs/Header")
        frame = frame_id.encode() + b"\x00"
        pos = _ORIGIN + 8 + 4 + len(frame)  # stamp (sec, nanosec), string length, chars
        fmt = ["<"]
        self.fields: tuple[str, ...] = tuple(fields)
        for name, kind in fields.items():
            if kind not in _CODES:
                raise TypeError(f"{msg_type.__name__}.{name}: {kind} is not a fixed-size primitive")
            code, size = _CODES[kind]
            pad = (-(pos - _ORIGIN)) % size
            fmt.append("x" * pad + code)
            pos += pad + size
        tail = (-pos) % 4
        fmt.append("x" * tail)
        self._head = struct.Struct("<4siII")
        self._frame = frame
        self._body = struct.Struct("".join(fmt))
        self.size = pos + tail

    def pack(self, stamp_ns: int, values: Sequence[Any]) -> bytes:
        """`values` in field order (after the header)."""
        head = self._head.pack(_ENCAPSULATION, stamp_ns // _NS, stamp_ns % _NS, len(self._frame))
        return head + self._frame + self._body.pack(*values)
