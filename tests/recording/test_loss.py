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
