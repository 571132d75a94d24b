"""Loss accounting from the `seq` counter, and overruns from `tick` (DESIGN.md's counters).

Every project message starts `Header header; uint64 seq; uint64 tick` (MotorCommand:
`answers_tick`). `seq` is contiguous per topic, so a gap is a lost message; a gap in `tick` is
a skipped HAL tick (an overrun), reported separately because nothing was lost in transport.
Standard messages (/joint_states, /diagnostics) carry no counter: only their counts are kept.
Pure: the counters are read from the CDR bytes at an offset computed from the frame_id length.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .metadata import write_yaml_atomic
from .schema import first_fields

LOSS_FILE = "loss.yaml"
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_U64X2 = struct.Struct("<QQ")


def counter_layout(definition: str) -> tuple[bool, bool]:
    """(has_seq, has_tick) from a type's schema text: Header, then uint64 seq[, uint64 tick]."""
    fields = first_fields(definition)
    if len(fields) < 2 or fields[0][0] not in ("std_msgs/Header", "Header"):
        return False, False
    has_seq = fields[1] == ("uint64", "seq")
    has_tick = (
        has_seq and len(fields) > 2 and fields[2][0] == "uint64" and fields[2][1].endswith("tick")
    )
    return has_seq, has_tick


def header_end(cdr: bytes | memoryview) -> int:
    """Offset (in the payload, encapsulation included) of the first field after the Header."""
    # 4 encapsulation + 4 sec + 4 nanosec, then frame_id: uint32 length (NUL included) + bytes.
    (length,) = _U32.unpack_from(cdr, 12)
    return 16 + length


def align(offset: int, size: int) -> int:
    """CDR alignment is relative to the end of the 4-byte encapsulation header."""
    rel = offset - 4
    return 4 + ((rel + size - 1) // size) * size


def read_counters(cdr: bytes | memoryview, has_tick: bool) -> tuple[int, int | None]:
    off = align(header_end(cdr), 8)
    if has_tick:
        seq, tick = _U64X2.unpack_from(cdr, off)
        return seq, tick
    return _U64.unpack_from(cdr, off)[0], None


def header_stamp_ns(cdr: bytes | memoryview) -> int:
    """Header.stamp (also rosgraph_msgs/Clock.clock: the same first field) in ns."""
    sec, nsec = struct.unpack_from("<iI", cdr, 4)
    return sec * 1_000_000_000 + nsec


@dataclass
class TopicLoss:
    """Running counters of one topic."""

    has_seq: bool
    has_tick: bool
    received: int = 0
    first_seq: int | None = None
    last_seq: int | None = None
    lost: int = 0  # missing seq values between received ones
    out_of_order: int = 0  # seq not above the last one (duplicate or reordered)
    last_tick: int | None = None
    tick_gaps: int = 0  # number of jumps in tick
    ticks_skipped: int = 0  # ticks missing in those jumps

    def update(self, seq: int | None, tick: int | None) -> None:
        self.received += 1
        if seq is not None:
            if self.last_seq is None:
                self.first_seq = seq
            elif seq > self.last_seq:
                self.lost += seq - self.last_seq - 1
            else:
                self.out_of_order += 1
            if self.last_seq is None or seq > self.last_seq:
                self.last_seq = seq
        if tick is not None:
            if self.last_tick is not None and tick > self.last_tick + 1:
                self.tick_gaps += 1
                self.ticks_skipped += tick - self.last_tick - 1
            if self.last_tick is None or tick > self.last_tick:
                self.last_tick = tick

    def observe(self, cdr: bytes | memoryview) -> None:
        """`update` with the counters read from one message's CDR bytes (the per-message path:
        `read_counters` and `update` inlined for the usual case, ~0.3 us less a message)."""
        if not self.has_seq or len(cdr) < 16:
            self.received += 1  # update(None, None)
            return
        off = 16 + _U32.unpack_from(cdr, 12)[0]  # header_end
        off += (4 - off) % 8  # align(off, 8)
        if self.has_tick:
            seq, tick = _U64X2.unpack_from(cdr, off)
            # Both counters one above the last (False while they are None): what `update`
            # does then, without its branches.
            if seq - 1 == self.last_seq and tick - 1 == self.last_tick:
                self.received += 1
                self.last_seq = seq
                self.last_tick = tick
                return
            self.update(seq, tick)
        else:
            (seq,) = _U64.unpack_from(cdr, off)
            if seq - 1 == self.last_seq:
                self.received += 1
                self.last_seq = seq
                return
            self.update(seq, None)

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"received": self.received}
        if self.has_seq:
            out.update(
                first_seq=self.first_seq,
                last_seq=self.last_seq,
                # A first seq above 0: the recorder missed the start (it must be active first).
                lost_before_first=self.first_seq or 0,
                lost=self.lost,
                out_of_order=self.out_of_order,
            )
        if self.has_tick:
            out.update(tick_gaps=self.tick_gaps, ticks_skipped=self.ticks_skipped)
        return out


class LossCounter:
    """Per-topic loss; `observe(topic, cdr)` is cheap enough for every recorded message."""

    def __init__(self) -> None:
        self.topics: dict[str, TopicLoss] = {}

    def add_topic(self, topic: str, definition: str) -> None:
        has_seq, has_tick = counter_layout(definition)
        self.topics.setdefault(topic, TopicLoss(has_seq, has_tick))

    def observe(self, topic: str, cdr: bytes | memoryview) -> None:
        self.topics[topic].observe(cdr)

    def total_lost(self) -> int:
        return sum(t.lost for t in self.topics.values())

    def report(self) -> dict[str, Any]:
        topics = {name: t.as_dict() for name, t in sorted(self.topics.items())}
        return {
            "lost_total": sum(t.lost for t in self.topics.values()),
            "lost_before_first_total": sum(
                (t.first_seq or 0) for t in self.topics.values() if t.has_seq
            ),
            "ticks_skipped_max": max(
                (t.ticks_skipped for t in self.topics.values() if t.has_tick), default=0
            ),
            "topics": topics,
        }

    def summary_lines(self) -> Iterable[str]:
        for name, t in sorted(self.topics.items()):
            if t.has_seq:
                yield (
                    f"{name}: received {t.received}, lost {t.lost}"
                    f" (+{t.first_seq or 0} before the first), out of order {t.out_of_order}"
                    + (f", ticks skipped {t.ticks_skipped}" if t.has_tick else "")
                )
            else:
                yield f"{name}: received {t.received} (no seq counter)"


def write_report(bag_dir: Path, report: dict[str, Any]) -> Path:
    path = bag_dir / LOSS_FILE
    write_yaml_atomic(path, report)
    return path


def loss_from_counters(seq: Any, tick: Any | None) -> TopicLoss:
    """The same counters from whole arrays (bulk-decoded `seq` and `tick`), in file order."""
    import numpy as np

    seq = np.asarray(seq, dtype=np.int64)
    t = TopicLoss(has_seq=True, has_tick=tick is not None, received=int(seq.size))
    if seq.size:
        running = np.maximum.accumulate(seq)
        t.first_seq, t.last_seq = int(seq[0]), int(running[-1])
        step = seq[1:] - running[:-1]
        t.lost = int(np.sum(step[step > 1] - 1))
        t.out_of_order = int(np.sum(step <= 0))
    if tick is not None and np.asarray(tick).size:
        tk = np.asarray(tick, dtype=np.int64)
        run = np.maximum.accumulate(tk)
        jump = tk[1:] - run[:-1]
        t.tick_gaps = int(np.sum(jump > 1))
        t.ticks_skipped = int(np.sum(jump[jump > 1] - 1))
        t.last_tick = int(run[-1])
    return t
