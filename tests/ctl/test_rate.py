"""Rate statistics from receive times (pure; times are given, no clock is read)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.ctl_cmds.rate import RateWindow


def test_needs_two_messages() -> None:
    w = RateWindow()
    assert w.stats() is None
    w.add(1.0)
    assert w.stats() is None
    assert w.received == 1


def test_even_periods() -> None:
    w = RateWindow()
    for i in range(101):
        w.add(i * 0.01)
    s = w.stats()
    assert s is not None
    assert s.window == 100
    assert s.rate_hz == pytest.approx(100.0)
    assert s.min_period == pytest.approx(0.01)
    assert s.max_period == pytest.approx(0.01)
    assert s.std_period == pytest.approx(0.0, abs=1e-12)


def test_uneven_periods() -> None:
    w = RateWindow()
    for t in (0.0, 0.1, 0.4):  # periods 0.1 and 0.3
        w.add(t)
    s = w.stats()
    assert s is not None
    assert s.mean_period == pytest.approx(0.2)
    assert s.rate_hz == pytest.approx(5.0)
    assert (s.min_period, s.max_period) == pytest.approx((0.1, 0.3))
    assert s.std_period == pytest.approx(0.1)
    assert "average rate: 5.000 Hz" in s.format()
    assert "window: 2" in s.format()


def test_window_keeps_the_newest_periods() -> None:
    w = RateWindow(window=2)
    for t in (0.0, 1.0, 1.1, 1.2):  # periods 1.0, 0.1, 0.1: the first falls out
        w.add(t)
    s = w.stats()
    assert s is not None
    assert s.window == 2
    assert s.max_period == pytest.approx(0.1)
    assert w.received == 4


def test_window_must_be_positive() -> None:
    with pytest.raises(ValueError, match="window"):
        RateWindow(0)


@given(st.lists(st.floats(min_value=1e-4, max_value=10.0), min_size=1, max_size=50))
def test_stats_bound_the_periods(periods: list[float]) -> None:
    w = RateWindow()
    t = 0.0
    w.add(t)
    for p in periods:
        t += p
        w.add(t)
    s = w.stats()
    assert s is not None
    assert s.min_period <= s.mean_period * (1 + 1e-9)
    assert s.mean_period <= s.max_period * (1 + 1e-9)
    assert s.std_period <= (s.max_period - s.min_period) + 1e-9
    assert math.isclose(s.rate_hz * s.mean_period, 1.0, rel_tol=1e-9)
