"""Bulk CDR decoding with numpy: every message of a topic at once, no object per message.

For messages laid out `std_msgs/Header header` + primitive fields (+ anything variable at the
end, e.g. GaitPhase.reason, which is skipped), the only variable part before the fixed fields
is `header.frame_id`. Per message we read its length, find where the fixed fields start, and
copy the fixed block of every message into one (n, size) array with a row gather, then view it
as a numpy structured dtype. CDR aligns each primitive to its size, relative to the end of the
4-byte encapsulation header, so the field offsets depend on (start - 4) mod 8: messages are
grouped by that residue and each group gets its own layout. Little-endian CDR only (what every
ROS 2 middleware on x86/ARM writes); big-endian payloads are refused by name. Pure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import as_strided

from .errors import CorruptBagError, SchemaError
from .reader import RawBlock
from .schema import first_fields

PRIMITIVE_DTYPES: dict[str, str] = {
    "bool": "?",
    "byte": "u1",
    "char": "u1",
    "int8": "i1",
    "uint8": "u1",
    "int16": "<i2",
    "uint16": "<u2",
    "int32": "<i4",
    "uint32": "<u4",
    "float32": "<f4",
    "int64": "<i8",
    "uint64": "<u8",
    "float64": "<f8",
}


@dataclass(frozen=True)
class Layout:
    """The fixed primitive fields that follow the Header of one message type."""

    names: tuple[str, ...]
    formats: tuple[str, ...]

    def offsets(self, residue: int) -> tuple[list[int], int]:
        """Field offsets from the first byte after frame_id, given (that offset - 4) mod 8."""
        pos = residue  # position relative to the encapsulation end, modulo 8
        offs: list[int] = []
        for fmt in self.formats:
            size = np.dtype(fmt).itemsize
            pos = (pos + size - 1) // size * size
            offs.append(pos - residue)
            pos += size
        return offs, pos - residue

    def packed(self) -> np.dtype:
        return np.dtype(
            [("stamp_ns", "<i8"), ("log_time", "<i8")]
            + [(n, f) for n, f in zip(self.names, self.formats, strict=True)]
        )


def layout_of(definition: str, type_name: str = "") -> Layout:
    """The decodable prefix of a type from its ros2msg schema text."""
    fields = first_fields(definition)
    if not fields or fields[0][0] not in ("std_msgs/Header", "Header"):
        raise SchemaError(f"type {type_name or '?'}: bulk decoding needs a leading Header")
    names: list[str] = []
    formats: list[str] = []
    for ftype, fname in fields[1:]:
        if ftype not in PRIMITIVE_DTYPES:
            break  # a string, array or nested type: the fixed prefix ends here
        names.append(fname)
        formats.append(PRIMITIVE_DTYPES[ftype])
    return Layout(tuple(names), tuple(formats))


def _rows(buf: np.ndarray, starts: np.ndarray, width: int) -> np.ndarray:
    """buf[s : s + width] for every s, as one (n, width) array (a row gather, not per byte)."""
    if width == 0:
        return np.zeros((starts.size, 0), dtype=np.uint8)
    windows = as_strided(buf, shape=(buf.size - width + 1, width), strides=(1, 1), writeable=False)
    return windows[starts]


def decode_block(block: RawBlock, layout: Layout) -> np.ndarray:
    buf, starts, lengths = block.buf, block.starts, block.lengths
    out = np.empty(starts.size, dtype=layout.packed())
    if starts.size == 0:
        return out
    if np.any(lengths < 16):
        raise CorruptBagError("a message is shorter than a CDR Header")
    head = _rows(buf, starts, 16)
    if np.any(head[:, 1] != 1) or np.any(head[:, 0] != 0):
        raise CorruptBagError("a message is not little-endian plain CDR (encapsulation 00 01)")
    sec = np.ascontiguousarray(head[:, 4:8]).view("<i4").ravel().astype(np.int64)
    nsec = np.ascontiguousarray(head[:, 8:12]).view("<u4").ravel().astype(np.int64)
    frame_len = np.ascontiguousarray(head[:, 12:16]).view("<u4").ravel().astype(np.int64)
    out["stamp_ns"] = sec * 1_000_000_000 + nsec
    out["log_time"] = block.log_times
    after = 16 + frame_len  # first byte after frame_id, from the payload start
    residue = (after - 4) % 8
    for r in np.unique(residue):
        sel = np.nonzero(residue == r)[0]
        offs, size = layout.offsets(int(r))
        if np.any(lengths[sel] < after[sel] + size):
            raise CorruptBagError("a message is shorter than its type's fixed fields")
        dt = np.dtype(
            {
                "names": list(layout.names),
                "formats": list(layout.formats),
                "offsets": offs,
                "itemsize": max(size, 1),
            }
        )
        rows = _rows(buf, starts[sel] + after[sel], size)
        rec = np.ascontiguousarray(rows).view(dt).reshape(-1)
        for name in layout.names:
            out[name][sel] = rec[name]
    return out


def decode(blocks: Sequence[RawBlock], layout: Layout) -> np.ndarray:
    """All messages of a topic as one structured array (fields: stamp_ns, log_time, ...)."""
    parts = [decode_block(b, layout) for b in blocks]
    if not parts:
        return np.empty(0, dtype=layout.packed())
    return np.concatenate(parts)
