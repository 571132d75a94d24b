"""Record a known stream with BagWriter; read it back with rosbags and with mcap_ros2."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader

from exo_pantoe_control.recording import BagWriter
from exo_pantoe_control.recording.errors import WriterError
from exo_pantoe_control.recording.schema import SEPARATOR, message_definition

from .compare import plain, same
from .msgs import TOPICS, stream

PROVENANCE = {"scenario": {"name": "unit"}, "seed": 7, "clock": "lockstep", "git_commit": "abc"}


def _record(path: Path, compression: str, ticks: int = 300) -> list:
    items = stream(ticks)
    with BagWriter(path, TOPICS, PROVENANCE, compression=compression, chunk_size=8192) as w:
        for topic, _msg, data, log in items:
            w.write(topic, data, log)
    return items


@pytest.mark.parametrize("compression", ["none", "zstd", "lz4"])
def test_rosbags_reads_every_message(tmp_path: Path, compression: str) -> None:
    bag = tmp_path / "bag"
    items = _record(bag, compression)
    got: list[tuple[str, int, object]] = []
    with AnyReader([bag]) as reader:  # no default typestore: types only from the bag's schemas
        assert {c.topic for c in reader.connections} == set(TOPICS)
        for conn, ts, raw in reader.messages():
            got.append((conn.topic, ts, reader.deserialize(raw, conn.msgtype)))
    assert len(got) == len(items)
    assert Counter(t for t, _, _ in got) == Counter(t for t, *_ in items)
    for (topic, msg, _data, log), (gtopic, gts, gmsg) in zip(items, got, strict=True):
        assert (topic, log) == (gtopic, gts)
        assert same(plain(msg), plain(gmsg)), topic


def test_mcap_ros2_reads_every_message(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    items = _record(bag, "zstd")
    got = list(read_ros2_messages(str(bag / "bag_0.mcap"), log_time_order=False))
    assert len(got) == len(items)
    for (topic, msg, _data, log), m in zip(items, got, strict=True):
        assert m.channel.topic == topic
        assert m.log_time_ns == log
        assert same(plain(msg), plain(m.ros_msg)), topic


def test_schemas_embedded_with_dependencies(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    _record(bag, "none", ticks=5)
    with (bag / "bag_0.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == set(TOPICS.values())
    sea = schemas["exo_pantoe_msgs/msg/SeaState"]
    assert sea.encoding == "ros2msg"
    text = sea.data.decode()
    assert f"{SEPARATOR}MSG: std_msgs/Header\n" in text
    assert f"{SEPARATOR}MSG: builtin_interfaces/Time\n" in text
    assert text == message_definition("exo_pantoe_msgs/msg/SeaState")
    diag = schemas["diagnostic_msgs/msg/DiagnosticArray"].data.decode()
    assert "MSG: diagnostic_msgs/KeyValue" in diag
    assert all(c.message_encoding == "cdr" for c in summary.channels.values())


def test_metadata_written_at_start_and_finalised(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    items = stream(20)
    w = BagWriter(bag, TOPICS, PROVENANCE, compression="zstd")
    start = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert start["message_count"] == 0
    assert start["storage_identifier"] == "mcap" and start["version"] == 9
    for topic, _m, data, log in items:
        w.write(topic, data, log)
    w.close()
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == len(items)
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    }
    assert counts == dict(Counter(t for t, *_ in items))
    assert info["custom_data"]["seed"] == "7"
    assert yaml.safe_load(info["custom_data"]["scenario"]) == {"name": "unit"}
    assert info["duration"]["nanoseconds"] == 19 * 1_000_000
    loss = yaml.safe_load((bag / "loss.yaml").read_text())
    assert loss["lost_total"] == 0
    assert loss["topics"]["/exo/ankle/sea_state"]["received"] == 20


def test_writer_refuses_bad_use(tmp_path: Path) -> None:
    with pytest.raises(WriterError, match="compression"):
        BagWriter(tmp_path / "a", {}, compression="gzip")
    with pytest.raises(WriterError, match="chunk_size"):
        BagWriter(tmp_path / "b", {}, chunk_size=10)
    w = BagWriter(tmp_path / "c", {"/x": "std_msgs/msg/Bool"})
    with pytest.raises(WriterError, match="not registered"):
        w.write("/y", b"\x00\x01\x00\x00\x01", 0)
    with pytest.raises(WriterError, match="already recorded"):
        w.add_topic("/x", "exo_pantoe_msgs/msg/SeaState")
    w.close()
    with pytest.raises(WriterError, match="exists"):
        BagWriter(tmp_path / "c", {})


def test_content_digest_ignores_chunking_and_compression(tmp_path: Path) -> None:
    from exo_pantoe_control.recording import content_digest

    items = stream(50)
    for name, comp, chunk in (("a", "lz4", 2048), ("b", "zstd", 1 << 20), ("c", "none", 4096)):
        with BagWriter(tmp_path / name, TOPICS, compression=comp, chunk_size=chunk) as w:
            for topic, _m, data, log in items:
                w.write(topic, data, log, publish_time_ns=12345 if name == "b" else None)
    a, b, c = (content_digest(tmp_path / n) for n in "abc")
    assert a == b == c
    with BagWriter(tmp_path / "d", TOPICS, compression="lz4") as w:
        for topic, _m, data, log in items:
            w.write(topic, data, log + (1 if topic == "/exo/gait_phase" else 0))
    d = content_digest(tmp_path / "d")
    assert d["/exo/gait_phase"] != a["/exo/gait_phase"]
    assert d["/exo/foot_sensors"] == a["/exo/foot_sensors"]
