"""Zero the CDR alignment padding of `rclpy.serialization.serialize_message` output.

rclpy serialises into a freshly allocated buffer and never writes the padding bytes, so they hold
whatever the heap held: the same message serialises to different bytes from run to run. Bytes
that DDS delivers (what the recorder writes in a lockstep run) carry zeros there. Fast mode must
write the same bytes as lockstep, so it zeroes the padding.

The walk follows the XCDR1 rules the ROS 2 type supports use: each primitive aligned to its size
(relative to the end of the 4-byte encapsulation header), strings and sequence lengths to 4. The
padding ranges depend only on the message's variable-length parts, so they are cached per
(type, total length, frame_id length) and the per-message cost is one dict lookup and a copy.
"""

from __future__ import annotations

import re
import struct
from typing import Any

_PRIMITIVE_SIZE = {
    "boolean": 1,
    "octet": 1,
    "char": 1,
    "uint8": 1,
    "int8": 1,
    "uint16": 2,
    "int16": 2,
    "uint32": 4,
    "int32": 4,
    "float": 4,
    "uint64": 8,
    "int64": 8,
    "double": 8,
}
_SEQ = re.compile(r"^sequence<([^,>]+)(?:, \d+)?>$")
_ARRAY = re.compile(r"^(.+)\[(\d+)\]$")
_ORIGIN = 4  # CDR alignment is relative to the end of the encapsulation header


class _Walker:
    def __init__(self, data: bytes) -> None:
        self.data = data
        self.pos = _ORIGIN
        self.pads: list[tuple[int, int]] = []

    def align(self, n: int) -> None:
        pad = (-(self.pos - _ORIGIN)) % n
        if pad:
            self.pads.append((self.pos, self.pos + pad))
            self.pos += pad

    def u32(self) -> int:
        self.align(4)
        (value,) = struct.unpack_from("<I", self.data, self.pos)
        self.pos += 4
        return int(value)

    def element(self, kind: str, sample: Any) -> None:
        size = _PRIMITIVE_SIZE.get(kind)
        if size is not None:
            self.align(size)
            self.pos += size
        elif kind in ("string", "wstring"):
            length = self.u32()  # includes the terminating NUL
            self.pos += length * (4 if kind == "wstring" else 1)
        else:
            self.message(type(sample))

    def field(self, kind: str, value: Any) -> None:
        seq = _SEQ.match(kind)
        arr = _ARRAY.match(kind)
        if seq:
            inner = seq.group(1)
            count = self.u32()
            sample = value[0] if len(value) else None
            for _ in range(count):
                self.element(inner, sample)
        elif arr:
            inner, count = arr.group(1), int(arr.group(2))
            for i in range(count):
                self.element(inner, value[i])
        else:
            self.element(kind, value)

    def message(self, msg_type: Any) -> None:
        default = msg_type()
        for name, kind in msg_type.get_fields_and_field_types().items():
            self.field(kind, getattr(default, name))


def padding_ranges(msg_type: Any, data: bytes) -> list[tuple[int, int]]:
    walker = _Walker(data)
    walker.message(msg_type)
    if walker.pos != len(data) and walker.pos + ((-(walker.pos - _ORIGIN)) % 4) != len(data):
        raise ValueError(
            f"{msg_type.__name__}: CDR walk ended at {walker.pos}, payload is {len(data)} bytes"
        )
    # Trailing padding up to a multiple of 4 (some serialisers add it) is padding too.
    if walker.pos < len(data):
        walker.pads.append((walker.pos, len(data)))
    return walker.pads


class PaddingZeroer:
    """`zero(msg, data)`: `data` with its padding set to 0 and padded to a multiple of 4, as
    DDS delivers it (ranges cached per layout)."""

    def __init__(self) -> None:
        self._cache: dict[tuple[type, int, int], list[tuple[int, int]]] = {}

    def zero(self, msg: Any, data: bytes) -> bytes:
        frame = len(msg.header.frame_id) if hasattr(msg, "header") else -1
        key = (type(msg), len(data), frame)
        ranges = self._cache.get(key)
        if ranges is None:
            # Sequences of nested messages need a real element to walk: walk the message itself.
            ranges = self._walk_instance(msg, data)
            self._cache[key] = ranges
        tail = (-len(data)) % 4
        if not ranges and not tail:
            return data
        buf = bytearray(data)
        for a, b in ranges:
            buf[a:b] = bytes(b - a)
        # DDS delivers payloads padded with zeros to a multiple of 4 bytes; rclpy does not.
        buf += bytes(tail)
        return bytes(buf)

    @staticmethod
    def _walk_instance(msg: Any, data: bytes) -> list[tuple[int, int]]:
        walker = _Walker(data)
        for name, kind in type(msg).get_fields_and_field_types().items():
            walker.field(kind, getattr(msg, name))
        if walker.pos < len(data):
            walker.pads.append((walker.pos, len(data)))
        return walker.pads
