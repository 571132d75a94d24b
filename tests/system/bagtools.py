"""Reading bags in system tests with rosbags only (no project code), so the test is independent."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader


def read_raw(bag: Path) -> dict[str, list[bytes]]:
    """Every message's CDR bytes per topic, in log order."""
    out: dict[str, list[bytes]] = defaultdict(list)
    with AnyReader([bag]) as reader:
        for conn, _t, raw in reader.messages():
            out[conn.topic].append(bytes(raw))
    return dict(out)


def read_msgs(bag: Path, topics: list[str]) -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = defaultdict(list)
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _t, raw in reader.messages(connections=conns):
            out[conn.topic].append(reader.deserialize(raw, conn.msgtype))
    return dict(out)
