"""A bag cut anywhere (what SIGKILL leaves) is repaired to every complete chunk."""

from __future__ import annotations

import shutil
import struct
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rosbags.highlevel import AnyReader

from exo_pantoe_control.recording import Bag, BagWriter, NotABagError, TruncatedBagError, repair
from exo_pantoe_control.recording import mcapscan as ms
from exo_pantoe_control.recording.cli import main as bag_cli

from .msgs import TOPICS, stream

ITEMS = stream(150)


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    bag = tmp_path_factory.mktemp("fin") / "bag"
    with BagWriter(bag, TOPICS, {"scenario": "cut"}, compression="zstd", chunk_size=2048) as w:
        for topic, _m, data, log in ITEMS:
            w.write(topic, data, log)
    return bag


def _chunk_ends(bag: Path) -> list[tuple[int, int]]:
    """(end offset of each Chunk record, messages up to and including that chunk)."""
    buf = ms.open_map(bag / "bag_0.mcap")
    try:
        contents = ms.read_summary(buf, "x")
        out, total = [], 0
        for ref in contents.chunks:
            data = ms.read_chunk(buf, ref.offset)
            total += sum(1 for op, _b, _n in ms.records(data, 0, len(data)) if op == ms.OP_MESSAGE)
            (length,) = struct.unpack_from("<Q", buf, ref.offset + 1)
            out.append((ref.offset + 9 + length, total))
        return out
    finally:
        buf.close()


@settings(max_examples=25)
@given(fraction=st.floats(0.0, 1.0))
def test_cut_anywhere_keeps_complete_chunks(
    finished: Path, tmp_path_factory, fraction: float
) -> None:
    ends = _chunk_ends(finished)
    size = (finished / "bag_0.mcap").stat().st_size
    cut = int(fraction * (ends[-1][0] - 30)) + 30
    bag = tmp_path_factory.mktemp("cut") / "bag"
    shutil.copytree(finished, bag)
    with (bag / "bag_0.mcap").open("r+b") as f:
        f.truncate(min(cut, size))
    (bag / "loss.yaml").unlink()
    # A chunk whose record is whole survives, even if the index records after it are torn.
    expected = max((n for end, n in ends if end <= cut), default=0)
    with pytest.raises(TruncatedBagError, match="exo-pantoe-bag repair"):
        Bag(bag)
    res = repair(bag)
    assert not res.was_complete
    assert sum(res.counts.values()) == expected
    with AnyReader([bag]) as reader:
        got = [(c.topic, ts, bytes(raw)) for c, ts, raw in reader.messages()]
    assert got == [(t, log, d) for t, _m, d, log in ITEMS[:expected]]
    assert res.loss["lost_total"] == 0


def test_complete_bag_only_gets_metadata(finished: Path, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    shutil.copytree(finished, bag)
    before = (bag / "bag_0.mcap").read_bytes()
    (bag / "metadata.yaml").unlink()
    res = repair(bag)
    assert res.was_complete
    assert (bag / "bag_0.mcap").read_bytes() == before
    with Bag(bag) as b:
        assert b.provenance == {"scenario": "cut"}  # from the MCAP metadata record
    assert sum(res.counts.values()) == len(ITEMS)


def test_cli_errors_without_traceback(tmp_path: Path, capsys) -> None:
    assert bag_cli(["info", str(tmp_path / "nope")]) == 2
    assert "no such file" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert bag_cli(["info", str(tmp_path / "empty")]) == 2
    assert "not a rosbag2 directory" in capsys.readouterr().err
    with pytest.raises(NotABagError):
        repair(tmp_path / "empty")


@pytest.mark.parametrize("compression", ["none", "lz4"])
def test_cut_inside_and_after_a_chunk_for_each_compression(
    tmp_path: Path, compression: str
) -> None:
    """The write path's chunks and indexes are what repair expects, for every compression."""
    whole = tmp_path / "whole" / "bag"
    with BagWriter(
        whole, TOPICS, {"scenario": "cut"}, compression=compression, chunk_size=2048
    ) as w:
        for topic, _m, data, log in ITEMS:
            w.write(topic, data, log)
    ends = _chunk_ends(whole)
    assert len(ends) > 4
    # Just after chunk 3's record (its message index torn off), then inside chunk 4's record.
    for name, cut, expected in (
        ("after", ends[2][0] + 5, ends[2][1]),
        ("inside", (ends[2][0] + ends[3][0]) // 2, ends[2][1]),
    ):
        bag = tmp_path / name / "bag"
        shutil.copytree(whole, bag)
        with (bag / "bag_0.mcap").open("r+b") as f:
            f.truncate(cut)
        res = repair(bag)
        assert not res.was_complete
        assert sum(res.counts.values()) == expected, name
        with AnyReader([bag]) as reader:
            got = [(c.topic, ts, bytes(raw)) for c, ts, raw in reader.messages()]
        assert got == [(t, log, d) for t, _m, d, log in ITEMS[:expected]], name
