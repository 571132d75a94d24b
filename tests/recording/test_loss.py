"""Loss from seq, overruns from tick: incremental (recorder) and bulk (info) agree."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.recording.loss import TopicLoss, counter_layout, loss_from_counters
from exo_pantoe_control.recording.schema import message_definition


def test_gaps_counted() -> None:
    t = TopicLoss(True, True)
    for seq, tick in [(0, 0), (1, 1), (4, 2), (5, 6), (5, 6), (6, 7)]:
        t.update(seq, tick)
    assert t.lost == 2  # seq 2, 3
    assert t.out_of_order == 1  # the repeated 5
    assert (t.tick_gaps, t.ticks_skipped) == (1, 3)  # ticks 3, 4, 5 were skipped (an overrun)
    assert t.as_dict()["lost_before_first"] == 0


def test_late_start_is_reported_separately() -> None:
    t = TopicLoss(True, False)
    for seq in (3, 4, 5):
        t.update(seq, None)
    assert t.lost == 0 and t.as_dict()["lost_before_first"] == 3


def test_counter_layout_from_schemas() -> None:
    assert counter_layout(message_definition("exo_pantoe_msgs/msg/SeaState")) == (True, True)
    assert counter_layout(message_definition("exo_pantoe_msgs/msg/MotorCommand")) == (True, True)
    assert counter_layout(message_definition("sensor_msgs/msg/JointState")) == (False, False)
    assert counter_layout(message_definition("std_msgs/msg/Bool")) == (False, False)


@given(st.lists(st.tuples(st.integers(0, 50), st.integers(0, 50)), max_size=60))
def test_bulk_equals_incremental(pairs: list[tuple[int, int]]) -> None:
    inc = TopicLoss(True, True)
    for s, k in pairs:
        inc.update(s, k)
    bulk = loss_from_counters([s for s, _ in pairs], [k for _, k in pairs])
    assert bulk.as_dict() == inc.as_dict()


def _cdr(frame_id: str, seq: int, tick: int, has_tick: bool) -> bytes:
    """A header (stamp, frame_id) followed by the 8-aligned uint64 seq [and tick], as the
    stack's messages lay them out (CDR little-endian, encapsulation header first)."""
    import struct

    name = frame_id.encode() + b"\0"
    out = b"\0\x01\0\0" + struct.pack("<iII", 1, 2, len(name)) + name
    out += b"\0" * ((4 - len(out)) % 8)  # CDR alignment counts from after the 4-byte header
    return out + struct.pack("<QQ" if has_tick else "<Q", *((seq, tick) if has_tick else (seq,)))


# Steps of seq and tick between messages: mostly +1 (the fast path), with gaps, repeats and
# steps back mixed in (the general path), so that both paths and the switches between them run.
_STEPS = st.sampled_from([1, 1, 1, 1, 1, 2, 0, 5, -3])


@given(
    st.booleans(),
    st.text(alphabet="abc/_", max_size=9),
    st.integers(0, 40),
    st.lists(st.tuples(_STEPS, _STEPS), max_size=60),
)
def test_per_message_observe_equals_read_counters_and_update(
    has_tick: bool, frame_id: str, start: int, steps: list[tuple[int, int]]
) -> None:
    """The per-message fast path (contiguous counters inline) keeps update()'s counts."""
    from exo_pantoe_control.recording.loss import read_counters

    pairs, seq, tick = [], start, start
    for dseq, dtick in steps:
        seq, tick = max(0, seq + dseq), max(0, tick + dtick)
        pairs.append((seq, tick))
    fast, reference = TopicLoss(True, has_tick), TopicLoss(True, has_tick)
    for seq, tick in pairs:
        cdr = _cdr(frame_id, seq, tick, has_tick)
        fast.observe(cdr)
        reference.update(*read_counters(cdr, has_tick))
    assert fast.as_dict() == reference.as_dict()
    assert fast.last_seq == reference.last_seq and fast.last_tick == reference.last_tick


def test_contiguous_counters_take_the_fast_path_and_count_everything() -> None:
    t = TopicLoss(True, True)
    for seq, tick in [(0, 0), (1, 1), (2, 2), (4, 3), (5, 4), (6, 7)]:
        t.observe(_cdr("base", seq, tick, True))
    assert (t.received, t.lost, t.last_seq, t.last_tick) == (6, 1, 6, 7)
    assert (t.tick_gaps, t.ticks_skipped) == (1, 2)
