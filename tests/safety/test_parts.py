"""Watchdog, e-stop latch, thermal model and limit validation, each alone."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.safety import EStop, LimitsError, ThermalModel, Watchdog

from .conftest import make_limits


def test_watchdog_trips_after_timeout_not_before() -> None:
    dt, timeout = 0.001, 0.005
    wd = Watchdog(timeout)
    wd.arm(0.0)
    wd.feed(10 * dt)
    assert not wd.expired(15 * dt)  # exactly the timeout: still fresh
    assert wd.expired(16 * dt)


def test_watchdog_feed_never_goes_back() -> None:
    wd = Watchdog(0.005)
    wd.arm(0.0)
    wd.feed(1.0)
    wd.feed(0.5)  # an older answer arriving late does not make the joint fresher
    assert wd.age(1.0) == 0.0


def test_watchdog_refuses_bad_timeout() -> None:
    with pytest.raises(ValueError, match="command_timeout"):
        Watchdog(0.0)


def test_estop_latches_and_reset_needs_topic_clear() -> None:
    """EStop names the cause that refuses a reset (SafetyLayer.reset asks `cause()` before it
    calls `reset()`; test_layer covers the refusal end to end)."""
    e = EStop()
    assert not e.latched
    assert e.cause() is None
    e.set_input(True)
    assert e.latched
    assert e.reason == "e-stop topic"
    assert e.cause() == "e-stop topic still holds true"  # a reset now would be refused
    e.set_input(True)  # the topic repeating true: still one trigger
    assert e.count == 1
    e.set_input(False)
    assert e.latched  # releasing the button does not clear the latch
    assert e.cause() is None  # ...but now a reset is allowed
    e.reset()
    assert not e.latched
    assert e.reason == ""
    assert e.cause() is None
    e.set_input(True)  # a new press latches again and counts
    assert e.latched
    assert e.count == 2


def test_thermal_heats_towards_steady_state() -> None:
    lim = make_limits()
    th = ThermalModel(lim)
    for _ in range(1000):
        th.update(3.0, 1.0)
    steady = lim.ambient_temperature + 9.0 * lim.winding_resistance * lim.thermal_resistance
    assert th.temperature == pytest.approx(steady)


def test_thermal_derating_is_monotone_and_ends_at_continuous() -> None:
    lim = make_limits()
    th = ThermalModel(lim)
    temps = [lim.ambient_temperature + k for k in range(0, 150)]
    limits = [th.current_limit(t) for t in temps]
    assert all(a >= b for a, b in itertools.pairwise(limits))
    assert limits[0] == lim.peak_current
    assert th.current_limit(lim.max_winding_temperature + 50) == pytest.approx(
        lim.continuous_current
    )


@given(st.lists(st.floats(-100, 100), min_size=1, max_size=300), st.floats(0.001, 20.0))
def test_thermal_limit_holds_winding_below_max(currents: list[float], dt: float) -> None:
    """Whatever is requested, carrying the derated limit never heats past the maximum."""
    lim = make_limits(thermal_time_constant=5.0)
    th = ThermalModel(lim)
    for req in currents:
        cap = th.current_limit(dt=dt)
        i = max(-cap, min(cap, req))
        th.update(i, dt)
        assert th.temperature <= lim.max_winding_temperature + 1e-9


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("peak_current", -1.0),
        ("angle_min", 1.0),
        ("reject_current", 1.0),
        ("derate_temperature", 500.0),
        ("max_joint_velocity", math.nan),
    ],
)
def test_bad_limit_is_refused_with_its_name(field: str, value: float) -> None:
    with pytest.raises(LimitsError, match=field):
        make_limits("ankle", **{field: value})
