"""Open a recorded bag (rosbag2 directory or a bare .mcap) and hand out raw messages in bulk.

`Bag.raw(topic)` returns every message of a topic as one byte buffer per chunk plus numpy
arrays of offsets, lengths and log times, gathered from the MCAP MessageIndex records, so the
bulk decoder (`cdr.py`) never builds one Python object per message. Pure: no rclpy.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from . import mcapscan as ms
from . import metadata as md
from .errors import NotABagError, TruncatedBagError


@dataclass
class RawBlock:
    """Messages of one topic from one chunk: data[i] = buf[starts[i] : starts[i] + lengths[i]]."""

    buf: np.ndarray  # uint8, the chunk's uncompressed records
    starts: np.ndarray  # int64 offsets of each message's CDR payload in buf
    lengths: np.ndarray  # int64 payload lengths
    log_times: np.ndarray  # int64 ns


def _gather_u64(arr: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    idx = offsets[:, None] + np.arange(8)
    return np.ascontiguousarray(arr[idx]).view("<u8").reshape(-1)


class Bag:
    """A finished bag. Raises NotABagError / TruncatedBagError naming the problem."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise NotABagError(f"{self.path}: no such file or directory")
        if self.path.is_dir():
            self.info: dict[str, Any] = md.read(self.path)
            files = self.info.get("relative_file_paths") or []
            if not files:
                raise NotABagError(f"{self.path}/{md.METADATA_FILE}: no relative_file_paths")
            if self.info.get("storage_identifier") != "mcap":
                raise NotABagError(
                    f"{self.path}: storage {self.info.get('storage_identifier')!r} is not mcap"
                )
            self.mcap_path = self.path / Path(files[0]).name
        elif self.path.suffix == ".mcap":
            self.info = {}
            self.mcap_path = self.path
        else:
            raise NotABagError(f"{self.path}: neither a rosbag2 directory nor a .mcap file")
        self._map = ms.open_map(self.mcap_path)
        try:
            self.contents = ms.read_summary(self._map, str(self.mcap_path))
        except TruncatedBagError as exc:
            self._map.close()
            raise TruncatedBagError(
                f"{exc}; run `exo-pantoe-bag repair {self.path}` to recover every complete chunk"
            ) from None
        self._by_topic = {c.topic: c for c in self.contents.channels.values()}

    # -- description ----------------------------------------------------------------------
    @property
    def topics(self) -> dict[str, str]:
        """{topic: type name}."""
        schemas = self.contents.schemas
        return {
            c.topic: schemas[c.schema_id].name if c.schema_id in schemas else ""
            for c in self.contents.channels.values()
        }

    def definition(self, topic: str) -> str:
        c = self._by_topic[topic]
        s = self.contents.schemas.get(c.schema_id)
        return s.data.decode() if s else ""

    @property
    def provenance(self) -> dict[str, Any]:
        return md.provenance(self.info) if self.info else {}

    @property
    def name(self) -> str:
        scenario = self.provenance.get("scenario")
        if isinstance(scenario, dict):  # the orchestrator stores the whole scenario
            scenario = scenario.get("name")
        return str(scenario) if scenario else self.path.name

    # -- messages -------------------------------------------------------------------------
    def raw(self, topic: str) -> list[RawBlock]:
        """Every message of `topic`, per chunk, in file order (empty list if absent)."""
        channel = self._by_topic.get(topic)
        if channel is None:
            return []
        blocks: list[RawBlock] = []
        for ref in self.contents.chunks:
            if ref.message_index_offsets and channel.id not in ref.message_index_offsets:
                continue
            data = ms.read_chunk(self._map, ref.offset)
            arr = np.frombuffer(data, dtype=np.uint8)
            if ref.message_index_offsets:
                offs = ms.index_offsets(self._map, ref.message_index_offsets[channel.id])
            else:  # a writer that wrote no message index: walk the chunk's records
                offs = np.asarray(ms.message_offsets(data).get(channel.id, []), dtype=np.int64)
            if offs.size == 0:
                continue
            lengths = _gather_u64(arr, offs + 1).astype(np.int64) - 22
            logs = _gather_u64(arr, offs + 15).astype(np.int64)
            blocks.append(RawBlock(arr, offs + ms.MESSAGE_HEADER, lengths, logs))
        return blocks

    def messages(self) -> Iterator[tuple[str, int, bytes]]:
        """(topic, log time ns, CDR bytes) of every message, file order (one object each)."""
        names = {c.id: c.topic for c in self.contents.channels.values()}
        for cid, log, _pub, data in ms.iter_messages(self._map, self.contents):
            yield names.get(cid, ""), log, data

    def count(self, topic: str) -> int:
        return int(sum(b.starts.size for b in self.raw(topic)))

    def close(self) -> None:
        self._by_topic = {}
        self._map.close()

    def __enter__(self) -> Bag:
        return self

    def __exit__(
        self, t: type[BaseException] | None, v: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
