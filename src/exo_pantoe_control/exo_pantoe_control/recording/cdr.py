"""Bulk CDR decoding with numpy: every message of a topic at once, no object per message.

For messages laid out `std_msgs/Header header` + primitive fields (+ anything variable at the
end, e.g. GaitPhase.reason, which is skipped), the only variable part before the fixed fields
is `header.frame_id`. Per message we read its length, find where the fixed fields start, and
copy the fixed block of every message into one (n, size) array with a row gather, then view it
as a numpy structured dtype. CDR aligns each primitive to its size, relative to the end of the
4-byte encapsulation header. When the first fixed field is 8 bytes wide (every exo_pantoe
message: `uint64 seq`), the block starts 8-aligned and has one layout for all messages; other
types are grouped by the residue (start - 4) mod 8, each group with its own layout.
Little-endian CDR only (what ROS 2 middlewares on x86/ARM write); others are refused. Pure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import CorruptBagError, SchemaError
from .reader import Bag, RawBlock, rows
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
HEAD = 16  # stamp_ns and log_time in front of the fields, in every decoded row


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

    @property
    def aligned8(self) -> bool:
        return bool(self.formats) and np.dtype(self.formats[0]).itemsize == 8

    def row_dtype(self, offsets: list[int], size: int) -> np.dtype:
        return np.dtype(
            {
                "names": ["stamp_ns", "log_time", *self.names],
                "formats": ["<i8", "<i8", *self.formats],
                "offsets": [0, 8, *(HEAD + o for o in offsets)],
                "itemsize": HEAD + size,
            }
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


def _header(block: RawBlock) -> tuple[np.ndarray, np.ndarray]:
    """(stamp ns, offset of the first byte after frame_id from each payload start)."""
    if np.any(block.lengths < 16):
        raise CorruptBagError("a message is shorter than a CDR Header")
    head = rows(block.buf, block.starts, 16)
    if np.any(head[:, 1] != 1) or np.any(head[:, 0] != 0):
        raise CorruptBagError("a message is not little-endian plain CDR (encapsulation 00 01)")
    words = np.ascontiguousarray(head[:, 4:16]).view("<u4")
    sec = words[:, 0].view("<i4").astype(np.int64)
    stamp = sec * 1_000_000_000 + words[:, 1].astype(np.int64)
    return stamp, 16 + words[:, 2].astype(np.int64)


def _decode_residue(
    block: RawBlock,
    layout: Layout,
    *,
    sel: np.ndarray,
    start: np.ndarray,
    residue: int,
    out: np.ndarray | None = None,
) -> np.ndarray:
    offs, size = layout.offsets(residue)
    if np.any(block.lengths[sel] < start + size):
        raise CorruptBagError("a message is shorter than its type's fixed fields")
    dt = layout.row_dtype(offs, size)
    if out is None:
        out = np.empty(sel.size, dtype=dt)
    rows(
        block.buf,
        block.starts[sel] + start,
        size,
        out.view(np.uint8).reshape(-1, dt.itemsize)[:, HEAD:],
    )
    return out


def decode_block(block: RawBlock, layout: Layout, out: np.ndarray | None = None) -> np.ndarray:
    """One block's messages; written into `out` (a slice of the result) when given."""
    stamp, after = _header(block)
    if layout.aligned8 or not layout.names:
        start = after + (-(after - 4)) % 8 if layout.names else after
        rec = _decode_residue(
            block, layout, sel=np.arange(after.size), start=start, residue=0, out=out
        )
    else:
        residue = (after - 4) % 8
        rec = (
            np.empty(after.size, dtype=layout.row_dtype(*layout.offsets(0))) if out is None else out
        )
        for r in np.unique(residue):
            sel = np.nonzero(residue == r)[0]
            part = _decode_residue(block, layout, sel=sel, start=after[sel], residue=int(r))
            for name in layout.names:
                rec[name][sel] = part[name]
    rec["stamp_ns"] = stamp
    rec["log_time"] = block.log_times
    return rec


def decode(blocks: Sequence[RawBlock], layout: Layout) -> np.ndarray:
    """All messages of a topic as one structured array (fields: stamp_ns, log_time, ...)."""
    total = int(sum(b.starts.size for b in blocks))
    out = np.empty(total, dtype=layout.row_dtype(*layout.offsets(0)))
    pos = 0
    for b in blocks:
        n = int(b.starts.size)
        if n:
            decode_block(b, layout, out[pos : pos + n])
            pos += n
    return out


def decode_topics(bag: Bag, layouts: dict[str, Layout]) -> dict[str, np.ndarray]:
    """Several topics in one pass over the chunks: each chunk is decompressed once and decoded
    while it is hot in the cache, into arrays sized from the message indexes up front."""
    topics = list(layouts)
    counts = bag.index_counts(topics)
    if counts is None:  # no indexes to size the output from: decode per block, then join
        raw = bag.raw_topics(topics)
        return {t: decode(raw[t], layouts[t]) for t in topics}
    out = {
        t: np.empty(counts[t], dtype=layouts[t].row_dtype(*layouts[t].offsets(0))) for t in topics
    }
    pos = dict.fromkeys(topics, 0)
    for blocks in bag.iter_blocks(topics):
        for topic, block in blocks.items():
            n = int(block.starts.size)
            decode_block(block, layouts[topic], out[topic][pos[topic] : pos[topic] + n])
            pos[topic] += n
    bad = [t for t in topics if pos[t] != counts[t]]
    if bad:
        raise CorruptBagError(
            f"{bad[0]}: the message index lists {counts[bad[0]]} messages, found {pos[bad[0]]}"
        )
    return out
