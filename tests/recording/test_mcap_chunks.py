"""BagWriter's own chunk writer against the mcap library's Writer fed the very same calls.

Every case writes one bag through `ChunkedMcapWriter` and one through `LibraryWriter` (the
library path behind the same interface): the files must be equal byte for byte, their
summaries field by field, and every message must read back identical and in order through
mcap's indexed and linear readers (CRCs checked) and through rosbags with deserialisation.
"""

from __future__ import annotations

import io
from dataclasses import fields
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from exo_pantoe_control.recording import BagWriter, WriterError
from exo_pantoe_control.recording import mcap_chunks as mc
from exo_pantoe_control.recording import writer as writer_module

from .compare import plain, same
from .msgs import TOPICS, stream

ITEMS = stream(200)
LATE = ("/exo/late/sea_state", "exo_pantoe_msgs/msg/SeaState")  # added mid-stream
SILENT = ("/exo/silent", "std_msgs/msg/Bool")  # registered, never written
EARLY = {t: ty for t, ty in TOPICS.items() if t != "/exo/estop"}  # estop: added on first use

# (compression, chunk_size): 1 KiB and 4 KiB give many chunks, 1 MiB one partial chunk.
CASES = [
    ("none", 1024),
    ("zstd", 1024),
    ("lz4", 1024),
    ("lz4", 4096),
    ("none", 1 << 20),
    ("zstd", 1 << 20),
    ("lz4", 1 << 20),
]
IDS = [f"{c}-{s}" for c, s in CASES]
Expected = list[tuple[str, int, int, int, bytes, Any]]  # topic, seq, log, publish, data, msg


def _write(bag: Path, compression: str, chunk_size: int) -> Expected:
    """The same script for both writers: late topics, odd publish times, an unused topic."""
    out: Expected = []
    seqs: dict[str, int] = {}
    with BagWriter(
        bag,
        EARLY,
        {"scenario": "chunks", "seed": 3},
        compression=compression,
        chunk_size=chunk_size,
    ) as w:
        w.add_topic(*SILENT)
        for i, (topic, msg, data, log) in enumerate(ITEMS):
            if topic not in w.topics:
                w.add_topic(topic, TOPICS[topic])
            if i == len(ITEMS) // 2:
                w.add_topic(*LATE)
            publish = log + 7 * (i % 5) if i % 3 else None
            # The late topic repeats the ankle SeaState (same type) from its registration on.
            late = LATE[0] in w.topics and topic == "/exo/ankle/sea_state"
            topics = [topic, LATE[0]] if late else [topic]
            for t in topics:
                w.write(t, data, log, publish_time_ns=publish)
                seq = seqs.get(t, 0)
                seqs[t] = seq + 1
                out.append((t, seq, log, log if publish is None else publish, data, msg))
    return out


@pytest.fixture(scope="module", params=CASES, ids=IDS)
def pair(request, tmp_path_factory) -> tuple[Path, Path, Expected, int]:
    compression, chunk_size = request.param
    root = tmp_path_factory.mktemp("pair")
    ours = _write(root / "ours", compression, chunk_size)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(writer_module, "ChunkedMcapWriter", mc.LibraryWriter)
        library = _write(root / "library", compression, chunk_size)
    assert [e[:5] for e in ours] == [e[:5] for e in library]
    return root / "ours" / "ours_0.mcap", root / "library" / "library_0.mcap", ours, chunk_size


def test_file_equals_the_library_file_byte_for_byte(pair) -> None:
    ours, library, _expected, _size = pair
    assert ours.read_bytes() == library.read_bytes()


def _fields(record: Any) -> dict[str, Any]:
    return {f.name: getattr(record, f.name) for f in fields(record)}


def test_summary_equals_the_library_summary_field_by_field(pair) -> None:
    ours, library, expected, chunk_size = pair
    with ours.open("rb") as f, library.open("rb") as g:
        got, want = make_reader(f).get_summary(), make_reader(g).get_summary()
    assert got is not None and want is not None
    assert got.statistics is not None and want.statistics is not None
    for name, value in _fields(want.statistics).items():
        assert getattr(got.statistics, name) == value, f"statistics.{name}"
    st = got.statistics
    assert st.message_count == len(expected)
    assert st.message_start_time == min(e[2] for e in expected)
    assert st.message_end_time == max(e[2] for e in expected)
    by_topic = {c.topic: c.id for c in got.channels.values()}
    counts: dict[int, int] = {}
    for topic, *_rest in expected:
        counts[by_topic[topic]] = counts.get(by_topic[topic], 0) + 1
    assert dict(st.channel_message_counts) == counts
    assert len(got.chunk_indexes) == len(want.chunk_indexes) == st.chunk_count
    if chunk_size == 1 << 20:
        assert st.chunk_count == 1  # a single partial chunk
    else:
        assert st.chunk_count > 20
    for i, (a, b) in enumerate(zip(got.chunk_indexes, want.chunk_indexes, strict=True)):
        for name, value in _fields(b).items():
            assert getattr(a, name) == value, f"chunk_indexes[{i}].{name}"
    assert got.schemas == want.schemas
    assert got.channels == want.channels
    assert got.metadata_indexes == want.metadata_indexes
    assert got.attachment_indexes == want.attachment_indexes == []


class _NoSeek(io.RawIOBase):
    """A pipe-like stream: make_reader then takes its linear (non-seeking) path."""

    def __init__(self, data: bytes) -> None:
        self._src = io.BytesIO(data)

    def readable(self) -> bool:
        return True

    def seekable(self) -> bool:
        return False

    def readinto(self, b: Any) -> int:
        return self._src.readinto(b)


@pytest.mark.parametrize("how", ["indexed", "indexed-crc", "linear-crc"])
def test_mcap_reader_reads_every_message_in_order(pair, how: str) -> None:
    ours, _library, expected, _size = pair
    data = ours.read_bytes()
    src: Any = io.BufferedReader(_NoSeek(data)) if how == "linear-crc" else io.BytesIO(data)
    reader = make_reader(src, validate_crcs=how != "indexed")
    got = [
        (ch.topic, m.sequence, m.log_time, m.publish_time, m.data)
        for _s, ch, m in reader.iter_messages(log_time_order=False)
    ]
    assert got == [e[:5] for e in expected]


def test_rosbags_deserialises_every_message_in_order(pair) -> None:
    ours, _library, expected, _size = pair
    with AnyReader([ours.parent]) as reader:  # types only from the bag's own schemas
        got = [
            (c.topic, ts, bytes(raw), reader.deserialize(raw, c.msgtype))
            for c, ts, raw in reader.messages()
        ]
    assert [g[:3] for g in got] == [(e[0], e[2], e[4]) for e in expected]
    for (topic, *_r, msg), (_t, _ts, _raw, decoded) in zip(expected, got, strict=True):
        assert same(plain(msg), plain(decoded)), topic


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [("log_time", {"log_time_ns": -1}), ("publish_time", {"publish_time_ns": 1 << 64})],
)
def test_out_of_range_time_is_refused_and_leaves_no_trace(
    tmp_path: Path, field: str, kwargs: dict[str, int]
) -> None:
    topic, _msg, data, _log = ITEMS[0]
    w = BagWriter(tmp_path / "bag", TOPICS, compression="none")
    w.write(topic, data, 5)
    args = {"log_time_ns": 6, **kwargs}
    with pytest.raises(WriterError, match=rf"{field}: .* outside the allowed range \[0, "):
        w.write(topic, data, **args)
    w.write(topic, data, 9)
    w.close()
    with (tmp_path / "bag" / "bag_0.mcap").open("rb") as f:
        got = [(m.sequence, m.log_time) for *_c, m in make_reader(f).iter_messages()]
    assert got == [(0, 5), (1, 9)]
    assert (w.start_ns, w.end_ns) == (5, 9)


def test_write_after_close_is_refused(tmp_path: Path) -> None:
    topic, _msg, data, log = ITEMS[0]
    w = BagWriter(tmp_path / "bag", TOPICS)
    assert (w.start_ns, w.end_ns) == (None, 0)
    w.write(topic, data, log)
    w.close()
    with pytest.raises(WriterError, match="writer is closed"):
        w.write(topic, data, log)


def _run_both(script: list[tuple[Any, ...]], chunk_size: int, compression: str) -> None:
    """Drive both writers with `script` into memory and require the same bytes."""
    files = []
    for cls in (mc.ChunkedMcapWriter, mc.LibraryWriter):
        buf = io.BytesIO()
        w = cls(buf, chunk_size, compression)
        w.start("ros2", "test")
        for op, *args in script:
            getattr(w, op)(*args)
        w.finish()
        files.append(buf.getvalue())
    assert files[0] == files[1]


@pytest.mark.parametrize("payload", range(40))
def test_chunk_closes_exactly_when_the_library_closes_it(payload: int) -> None:
    """Record sizes 31 + payload bytes: some fill a 1 KiB chunk to exactly 1024 bytes."""
    script: list[tuple[Any, ...]] = [
        ("register_schema", "s", "ros2msg", b"x"),
        ("register_channel", "/a", "cdr", 1, {}),
    ]
    script += [("add_message", 1, i, i, i, bytes(payload)) for i in range(120)]
    _run_both(script, 1024, "none")


_op = st.one_of(
    st.tuples(st.just("schema"), st.binary(max_size=300)),
    st.tuples(st.just("channel"), st.integers(0, 3)),
    st.tuples(st.just("metadata"), st.text(max_size=20)),
    st.tuples(
        st.just("message"),
        st.integers(0, 7),
        st.integers(0, (1 << 32) - 1),
        st.integers(0, (1 << 64) - 1) | st.integers(0, 50),
        st.integers(0, (1 << 64) - 1),
        st.binary(max_size=400),
    ),
)


@settings(max_examples=60, deadline=None)
@given(
    ops=st.lists(_op, max_size=80),
    chunk_size=st.sampled_from([1024, 1500, 4096]),
    compression=st.sampled_from(mc.COMPRESSIONS),
)
def test_any_call_sequence_gives_the_library_bytes(
    ops: list[tuple[Any, ...]], chunk_size: int, compression: str
) -> None:
    """Late schemas/channels, unordered times, empty payloads, metadata between chunks."""
    script: list[tuple[Any, ...]] = [("register_channel", "/first", "cdr", 0, {"k": "v"})]
    schemas, channels = 0, 1
    for kind, *args in ops:
        if kind == "schema":
            schemas += 1
            script.append(("register_schema", f"s{schemas}", "ros2msg", args[0]))
        elif kind == "channel":
            channels += 1
            schema = min(args[0], schemas)
            script.append(("register_channel", f"/c{channels}", "cdr", schema, {}))
        elif kind == "metadata":
            script.append(("add_metadata", "m", {"text": args[0]}))
        else:
            channel, seq, log, publish, data = args
            script.append(("add_message", channel % channels + 1, seq, log, publish, data))
    _run_both(script, chunk_size, compression)
