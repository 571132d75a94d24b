"""Lockstep flow control against the recorder: the pure window, the stop rule, and the HAL node
holding a tick for the recorder's acknowledgement (no timing asserted: waits are bounded polls)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.common import topics
from exo_pantoe_control.common.qos import COUNTS_READER_QOS, PROGRESS_QOS
from exo_pantoe_control.hardware.backend import GroundTruth
from exo_pantoe_control.hardware.params import MAX_RECORDER_WINDOW, SPECS
from exo_pantoe_control.hardware.recorder_window import RecorderWindow
from exo_pantoe_control.hardware.stop_rule import strides_done
from exo_pantoe_control.safety import Status
from exo_pantoe_msgs.msg import PublicationCounts, RecorderProgress, SeaState
from tests.rosutil import wait_for

from .test_node import OK, Harness, echo, make  # noqa: F401  (make: the fixture)


def test_window_holds_past_the_acknowledged_tick_and_frees_on_acknowledgement() -> None:
    w: RecorderWindow[str] = RecorderWindow(3)
    assert all(w.offer(t, f"s{t}", now=0.0) for t in range(3))  # -1 + 3 = tick 2 allowed
    assert not w.offer(3, "s3", now=1.0)
    assert (w.pending, w.held_ticks, w.held_for(3.5)) == ("s3", 1, 2.5)
    assert w.acknowledge(-1) is None  # nothing new: still held
    assert w.acknowledge(0) == "s3"  # 3 - 0 <= 3
    assert w.pending is None and w.held_for(9.0) == 0.0
    assert w.acknowledge(-5) is None and w.progress == 0  # acknowledgements never go back


def test_window_zero_never_holds() -> None:
    w: RecorderWindow[int] = RecorderWindow(0)
    assert not w.enabled
    assert all(w.offer(t, t, 0.0) for t in range(0, 10_000, 97))
    assert w.held_ticks == 0


@given(st.integers(1, 50), st.lists(st.integers(-1, 400), max_size=40))
def test_window_never_lets_a_tick_run_more_than_the_window_ahead(
    window: int, acks: list[int]
) -> None:
    """Whatever order the acknowledgements come in, each published tick is within the window
    of the newest acknowledgement at the time it is published."""
    w: RecorderWindow[int] = RecorderWindow(window)
    tick, acks_left = 0, list(acks)
    published = []
    for _ in range(600):
        if w.pending is None:
            if w.offer(tick, tick, 0.0):
                published.append((tick, w.progress))
            tick += 1
        elif acks_left:
            freed = w.acknowledge(acks_left.pop(0))
            if freed is not None:
                published.append((freed, w.progress))
        else:
            break
    assert all(t - p <= window for t, p in published)
    assert [t for t, _ in published] == list(range(len(published)))


def _truth(stride: int, cycle: float) -> GroundTruth:
    fields: dict[str, Any] = dict.fromkeys(GroundTruth._fields, 0.0)
    return GroundTruth(**{**fields, "stride": stride, "cycle_percent": cycle})


def test_stop_rule_is_a_tenth_of_a_stride_past_the_last_counted_heel_strike() -> None:
    # stride counts the true strides begun; the first is the detector's acquisition stride
    assert not strides_done(_truth(3, 50.0), 3)
    assert not strides_done(_truth(4, 9.9), 3)
    assert strides_done(_truth(4, 10.0), 3)
    assert not strides_done(_truth(40, 50.0), 0)  # 0 = no limit
    assert not strides_done(None, 3)  # no ground truth: a device walks until stopped


def test_window_above_half_the_history_depth_is_refused() -> None:
    spec = next(s for s in SPECS if s.name == "recorder_window")
    assert MAX_RECORDER_WINDOW == 500
    assert spec.check(MAX_RECORDER_WINDOW) is None
    why = spec.check(MAX_RECORDER_WINDOW + 1)
    assert why is not None and "recorder_window" in why and "500" in why


@pytest.mark.ros
def test_hal_holds_for_the_recorder_then_resumes_and_reports_its_counts(
    make: Callable[..., Harness],  # noqa: F811
) -> None:
    h = make(recorder_window=5, lockstep_wait_timeout=0.2)
    h.probe.answer = echo()
    progress = h.probe.create_publisher(RecorderProgress, topics.RECORDER_PROGRESS, PROGRESS_QOS)
    counts: list[PublicationCounts] = []
    h.probe.create_subscription(
        PublicationCounts, topics.PUBLICATION_COUNTS, counts.append, COUNTS_READER_QOS
    )
    h.configure_and_activate()
    # Nothing acknowledged (-1): ticks 0..4 go out, tick 5 is held.
    assert wait_for(lambda: h.probe.ticks() == [0, 1, 2, 3, 4])
    assert wait_for(lambda: h.hal._window.pending_tick == 5)
    time.sleep(0.6)  # three lockstep_wait_timeouts: held ticks are not the controllers' fault
    assert h.probe.ticks() == [0, 1, 2, 3, 4]
    assert not (h.probe.last() or SeaState()).status & Status.FAULT_LOCKSTEP
    assert wait_for(lambda: progress.get_subscription_count() > 0)
    progress.publish(RecorderProgress(tick=3))  # ticks up to 8 may go now
    assert wait_for(lambda: h.probe.ticks() == list(range(9)))
    assert wait_for(lambda: h.hal._window.held_ticks == 2)  # tick 9, once 8 is answered
    progress.publish(RecorderProgress(tick=10_000))
    assert wait_for(lambda: len(h.probe.ticks()) > 50)
    # Deactivate waits for the recorder (acknowledged far ahead: at once) and reports counts.
    assert h.hal.trigger_deactivate() == OK
    assert wait_for(lambda: bool(counts))
    reported = dict(zip(counts[-1].topics, counts[-1].counts, strict=True))
    assert reported[topics.SEA_STATE["ankle"]] == h.hal._pubs["ankle"].count > 50
    assert reported[topics.JOINT_STATES] == reported[topics.SEA_STATE["toe"]]


@pytest.mark.ros
def test_recorder_that_never_acknowledges_latches_a_fault_naming_it(
    make: Callable[..., Harness],  # noqa: F811
) -> None:
    h = make(recorder_window=5, recorder_wait_timeout=0.3)
    h.probe.answer = echo()
    h.configure_and_activate()
    assert wait_for(lambda: bool((h.probe.last() or SeaState()).status & Status.FAULT_LOCKSTEP))
    reasons = h.hal._core.safety.fault_reasons()["ankle"]  # type: ignore[union-attr]
    why = reasons["FAULT_LOCKSTEP"]
    assert "recorder" in why and "tick 5 held" in why and "recorder_wait_timeout" in why
