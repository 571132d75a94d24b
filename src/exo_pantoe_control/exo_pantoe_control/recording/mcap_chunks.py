"""A chunked MCAP writer whose per-message path is one struct pack and two buffer appends.

Why not `mcap.writer.Writer` alone: its per-message path builds a `Message` dataclass and
writes each field through `RecordBuilder.write2/4/8` into a BytesIO (about ten Python calls
and a seek-back per message, ~3.5 us), 15-20 % of the DDS-free fast mode's wall time.
Here a message is one precompiled `struct.Struct('<BQHIQQ').pack` plus its payload appended
to a `bytearray`, and the MessageIndex entries go into one `array('Q')` per channel; times,
counts and statistics are computed once per chunk from those arrays (~0.7 us in all).

What is not per message (Header, Schema, Channel, Metadata, Chunk, ChunkIndex, Statistics,
SummaryOffset, Footer) is encoded with the library's own record classes, and the order of
records, the chunk-closing rule (`len > chunk_size` after a record), the compressors and the
summary layout follow `mcap.writer.Writer` (checked against mcap 1.6 with its default
options: every index, repeated schemas and channels, statistics, summary offsets, summary
CRC, no data-section CRC), so the file is byte for byte what the library writes for the same
calls. `LibraryWriter` is that library path behind the same interface: the reference this
writer is tested and benchmarked against.
"""

from __future__ import annotations

import struct
import sys
import zlib
from array import array
from typing import IO, Any, Protocol, cast

import lz4.frame  # type: ignore[import-untyped]
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC, CompressionType, Writer

from .errors import WriterError

COMPRESSIONS = ("none", "zstd", "lz4")
_CHUNK_COMPRESSION = {"none": "", "zstd": "zstd", "lz4": "lz4"}  # the Chunk record's string
_LIBRARY_COMPRESSION = {
    "none": CompressionType.NONE,
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
}
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")  # opcode, record length, channel, seq, log, publish
_MESSAGE_FIXED = 2 + 4 + 8 + 8  # record body bytes before the payload
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, record length, channel, entries byte length
_FOOTER_CRC_PREFIX = struct.Struct("<BQQQ")  # the footer bytes the summary CRC covers
_U64_MAX = (1 << 64) - 1
_U32_MAX = (1 << 32) - 1
_U16_MAX = (1 << 16) - 1
_NATIVE_LITTLE = sys.byteorder == "little"


class Stream(Protocol):
    """What the writer needs of its output (BagWriter's unbuffered file, a BytesIO)."""

    def write(self, data: bytes | bytearray | memoryview, /) -> int: ...

    def tell(self) -> int: ...


class ChunkedMcapWriter:
    """Write one chunked MCAP file to `stream` (write + tell; no seeking, nothing buffered
    outside the chunk being filled: a complete chunk is handed to `stream` at once)."""

    def __init__(self, stream: Stream, chunk_size: int, compression: str) -> None:
        if compression not in COMPRESSIONS:
            raise WriterError(
                f"compression: {compression!r} is not one of {', '.join(COMPRESSIONS)}"
            )
        self._stream = stream
        self._chunk_size = chunk_size
        self._compression = compression
        self._buf = bytearray()  # the open chunk's uncompressed records
        # Per channel, in order of first message in the open chunk: log_time, offset, ...
        self._index: dict[int, array[int]] = {}
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._channel_counts: dict[int, int] = {}  # finished chunks only
        self._message_count = 0  # finished chunks only

    # -- data section ---------------------------------------------------------------------
    def start(self, profile: str, library: str) -> None:
        self._stream.write(MCAP0_MAGIC)
        self._emit(Header(profile, library))

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        offset = self._stream.tell()
        length = self._emit(Metadata(name=name, metadata=data))
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self._schemas) + 1, data=data, encoding=encoding, name=name)
        self._schemas.append(schema)
        self._buffer(schema)
        return schema.id

    def register_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]
    ) -> int:
        channel = Channel(
            id=len(self._channels) + 1,
            topic=topic,
            message_encoding=message_encoding,
            schema_id=schema_id,
            metadata=metadata,
        )
        self._channels.append(channel)
        self._buffer(channel)
        return channel.id

    def add_message(
        self, channel_id: int, sequence: int, log_time: int, publish_time: int, data: bytes
    ) -> None:
        """Append one Message record to the open chunk (the hot path: keep it short)."""
        buf = self._buf
        offset = len(buf)
        try:
            head = _MESSAGE_HEAD.pack(
                0x05, _MESSAGE_FIXED + len(data), channel_id, sequence, log_time, publish_time
            )
        except struct.error as exc:  # packed first, so a refused message leaves no trace
            raise WriterError(_bad_message(channel_id, sequence, log_time, publish_time)) from exc
        index = self._index.get(channel_id)
        if index is None:
            index = self._index[channel_id] = array("Q")
        index.append(log_time)
        index.append(offset)
        buf += head
        buf += data
        if len(buf) > self._chunk_size:
            self._end_chunk()

    # -- times (for metadata.yaml while writing) ------------------------------------------
    def message_times(self) -> tuple[int, int] | None:
        """(min, max) log time of every message so far, None before the first."""
        spans = [(c.message_start_time, c.message_end_time) for c in self._chunk_indexes]
        if self._index:
            spans.append(_span(self._index))
        if not spans:
            return None
        return min(s for s, _ in spans), max(e for _, e in spans)

    # -- end ------------------------------------------------------------------------------
    def finish(self) -> None:
        """Close the open chunk; write DataEnd, the summary, the footer and the end magic."""
        self._end_chunk()
        self._emit(DataEnd(0))
        self._stream.write(self._summary_and_footer(self._stream.tell()))
        self._stream.write(MCAP0_MAGIC)

    def _summary_and_footer(self, summary_start: int) -> bytes:
        times = self.message_times() or (0, 0)
        stats = Statistics(
            attachment_count=0,
            channel_count=len(self._channels),
            channel_message_counts=self._channel_counts,
            chunk_count=len(self._chunk_indexes),
            message_count=self._message_count,
            message_end_time=times[1],
            message_start_time=times[0],
            metadata_count=len(self._metadata_indexes),
            schema_count=len(self._schemas),
        )
        groups: list[tuple[Opcode, list[Any]]] = [
            (Opcode.SCHEMA, self._schemas),
            (Opcode.CHANNEL, self._channels),
            (Opcode.STATISTICS, [stats]),
            (Opcode.CHUNK_INDEX, self._chunk_indexes),
            (Opcode.ATTACHMENT_INDEX, []),  # the library writes the empty group's offset too
            (Opcode.METADATA_INDEX, self._metadata_indexes),
        ]
        builder = RecordBuilder()
        offsets: list[SummaryOffset] = []
        for opcode, records in groups:
            group_start = builder.count
            for record in records:
                record.write(builder)
            offsets.append(
                SummaryOffset(
                    group_opcode=opcode,
                    group_start=summary_start + group_start,
                    group_length=builder.count - group_start,
                )
            )
        summary_offset_start = summary_start + builder.count
        for record in offsets:
            record.write(builder)
        summary = builder.end()
        # The CRC covers the summary and the footer up to its own crc field.
        crc = zlib.crc32(
            _FOOTER_CRC_PREFIX.pack(Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start),
            zlib.crc32(summary),
        )
        footer = RecordBuilder()
        Footer(summary_start, summary_offset_start, crc).write(footer)
        return cast(bytes, summary) + cast(bytes, footer.end())

    # -- chunks ---------------------------------------------------------------------------
    def _buffer(self, record: Schema | Channel) -> None:
        """Schemas and channels go into the open chunk, as the library's chunk builder does."""
        builder = RecordBuilder()
        record.write(builder)
        self._buf += builder.end()
        if len(self._buf) > self._chunk_size:
            self._end_chunk()

    def _end_chunk(self) -> None:
        index = self._index
        if not index:  # no message: the library keeps schemas/channels for the next chunk
            return
        raw = self._buf
        if self._compression == "zstd":
            payload: bytes | bytearray = zstandard.compress(raw)
        elif self._compression == "lz4":
            payload = lz4.frame.compress(raw)
        else:
            payload = raw
        start_time, end_time = _span(index)
        chunk = Chunk(
            compression=_CHUNK_COMPRESSION[self._compression],
            data=bytes(payload),
            message_end_time=end_time,
            message_start_time=start_time,
            uncompressed_crc=zlib.crc32(raw),
            uncompressed_size=len(raw),
        )
        chunk_offset = self._stream.tell()
        chunk_length = self._emit(chunk)
        index_offset = self._stream.tell()
        records = bytearray()
        offsets: dict[int, int] = {}
        for channel_id, entries in index.items():
            n = len(entries) // 2
            offsets[channel_id] = index_offset + len(records)
            records += _INDEX_HEAD.pack(0x07, 2 + 4 + 16 * n, channel_id, 16 * n)
            records += _little_endian(entries)
            self._channel_counts[channel_id] = self._channel_counts.get(channel_id, 0) + n
            self._message_count += n
        self._stream.write(records)
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=start_time,
                message_end_time=end_time,
                chunk_start_offset=chunk_offset,
                chunk_length=chunk_length,
                message_index_offsets=offsets,
                message_index_length=len(records),
                compression=chunk.compression,
                compressed_size=len(payload),
                uncompressed_size=len(raw),
            )
        )
        self._buf = bytearray()
        self._index = {}

    def _emit(self, record: Any) -> int:
        """Write one record to the stream at once; its length in bytes."""
        builder = RecordBuilder()
        record.write(builder)
        data = builder.end()
        self._stream.write(data)
        return len(data)


def _span(index: dict[int, array[int]]) -> tuple[int, int]:
    """(min, max) log time over the open chunk's index arrays (even slots are times)."""
    return (
        min(min(entries[0::2]) for entries in index.values()),
        max(max(entries[0::2]) for entries in index.values()),
    )


def _little_endian(entries: array[int]) -> bytes:
    """MessageIndex entries are little-endian u64 pairs: the array's bytes on such hosts."""
    if _NATIVE_LITTLE:
        return entries.tobytes()
    swapped = array("Q", entries)
    swapped.byteswap()
    return swapped.tobytes()


def _bad_message(channel_id: int, sequence: int, log_time: int, publish_time: int) -> str:
    limits = (
        ("channel_id", channel_id, _U16_MAX),
        ("sequence", sequence, _U32_MAX),
        ("log_time", log_time, _U64_MAX),
        ("publish_time", publish_time, _U64_MAX),
    )
    for name, value, top in limits:
        if not isinstance(value, int) or not 0 <= value <= top:
            return f"message {name}: {value!r} is outside the allowed range [0, {top}]"
    return "message: data is not bytes-like"


class LibraryWriter:
    """`mcap.writer.Writer` behind ChunkedMcapWriter's interface: the reference."""

    def __init__(self, stream: Stream, chunk_size: int, compression: str) -> None:
        if compression not in _LIBRARY_COMPRESSION:
            raise WriterError(
                f"compression: {compression!r} is not one of {', '.join(COMPRESSIONS)}"
            )
        self._w = Writer(
            cast("IO[bytes]", stream),
            chunk_size=chunk_size,
            compression=_LIBRARY_COMPRESSION[compression],
        )
        self._times: tuple[int, int] | None = None

    def start(self, profile: str, library: str) -> None:
        self._w.start(profile=profile, library=library)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._w.add_metadata(name, data)

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        return cast(int, self._w.register_schema(name=name, encoding=encoding, data=data))

    def register_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]
    ) -> int:
        return self._w.register_channel(
            topic=topic, message_encoding=message_encoding, schema_id=schema_id, metadata=metadata
        )

    def add_message(
        self, channel_id: int, sequence: int, log_time: int, publish_time: int, data: bytes
    ) -> None:
        self._w.add_message(
            channel_id=channel_id,
            log_time=log_time,
            data=data,
            publish_time=publish_time,
            sequence=sequence,
        )
        lo, hi = self._times or (log_time, log_time)
        self._times = (min(lo, log_time), max(hi, log_time))

    def message_times(self) -> tuple[int, int] | None:
        return self._times

    def finish(self) -> None:
        self._w.finish()
