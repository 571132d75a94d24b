"""Closed loop against the plant, without ROS (tests/impedance/harness.py): the sim backend under
the HAL core with the controllers at 1 kHz and the simulator's ground-truth phase.

Measured here (seed 1, 20 strides, defaults, active_toe): stance torque-tracking RMS error about
3 % of the peak desired ankle torque; no limit bit in any sample; ankle RMS current 1.4 A of its
1.94 A continuous rating; the toe stores about 0.15 J per stride in HO->TO and gives about
0.1 J back to the toe joint after toe off.
"""

from __future__ import annotations

import numpy as np
import pytest

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.impedance.toe import ToeMode
from exo_pantoe_control.safety import Status

from .harness import Trace, limit_ticks, run_closed_loop, stance_tracking

STRIDES = 20


@pytest.fixture(scope="module")
def active() -> dict[str, Trace]:
    return run_closed_loop("active_toe", STRIDES, seed=1)


def test_stance_tracking_within_10_percent_of_peak(active: dict[str, Trace]) -> None:
    rms, peak = stance_tracking(active["ankle"])
    assert peak > 5.0  # the ankle really assists
    assert rms <= 0.10 * peak, f"stance RMS {rms:.3f} N m vs peak {peak:.2f} N m"


def test_no_limit_hit_in_nominal_walking(active: dict[str, Trace]) -> None:
    for joint in ("ankle", "toe"):
        assert limit_ticks(active[joint]) == 0, joint
        assert np.all(active[joint]["status"].astype(int) & int(Status.ENABLED))


def test_ankle_inside_continuous_current_rating(active: dict[str, Trace]) -> None:
    a = active["ankle"]
    after_first = a["stride"] >= 1
    rms = float(np.sqrt(np.mean(a["motor_current"][after_first] ** 2)))
    assert rms <= DEVICE.ankle.motor.continuous_current
    t = active["toe"]
    rms_toe = float(np.sqrt(np.mean(t["motor_current"][after_first] ** 2)))
    assert rms_toe <= DEVICE.toe.motor.continuous_current


def _toe_energy_per_stride(t: Trace, stride: int) -> tuple[float, float, float]:
    """(spring energy at heel off, at the push-off trigger, device work on the toe in RELEASE)."""
    m = t["stride"] == stride
    mode = t["mode"]
    hold = np.flatnonzero(m & (mode == ToeMode.HOLD))
    push = np.flatnonzero(m & (mode == ToeMode.PUSH))
    release = m & (mode == ToeMode.RELEASE)
    work = t["measured"] * t["joint_velocity"] * 1e-3
    return (
        float(t["spring_energy"][hold[0]]),
        float(t["spring_energy"][push[0]]),
        float(np.sum(work[release])),
    )


def test_toe_stores_in_push_off_and_returns_after(active: dict[str, Trace]) -> None:
    t = active["toe"]
    for stride in range(1, STRIDES - 1):
        at_ho, at_trigger, returned = _toe_energy_per_stride(t, stride)
        assert at_trigger - at_ho > 0.05, stride  # Spring 2 extended by the bending toe
        assert returned > 0.3 * (at_trigger - at_ho), stride  # given back to the toe joint
    assert np.nanmax(t["desired"]) <= 0.0  # tension only


def test_transparent_in_swing_is_small(active: dict[str, Trace]) -> None:
    a = active["ankle"]
    swing = (a["phase"] == 5) & (a["stride"] >= 1)
    _, peak = stance_tracking(a)
    assert np.max(np.abs(a["desired"][swing])) < 0.2 * peak


@pytest.mark.parametrize("case", ["rigid_plate", "passive_toe"])
def test_cases_without_toe_controller(case: str) -> None:
    tr = run_closed_loop(case, 5, seed=2)
    toe = tr["toe"]
    # No toe controller: the HAL holds the toe open circuit and reports it.
    assert np.all(toe["status"].astype(int) & int(Status.DISABLED_BY_CONFIG))
    assert np.all(np.isnan(toe["current"]))
    if case == "rigid_plate":
        assert np.max(np.abs(toe["joint_angle"])) < np.radians(1.0)
    else:
        assert np.max(toe["joint_angle"]) > np.radians(10.0)  # bends against Spring 2
    rms, peak = stance_tracking(tr["ankle"])
    assert rms <= 0.10 * peak
    assert limit_ticks(tr["ankle"]) == 0


def test_with_the_gait_phase_detector() -> None:
    """The detector instead of the ground truth: it starts UNKNOWN (no heel strike seen yet),
    so the first stride is transparent; afterwards the same guarantees hold."""
    tr = run_closed_loop("active_toe", 6, seed=3, phase_source="detector")
    a, t = tr["ankle"], tr["toe"]
    assert np.all(a["transparent"][a["stride"] == 0])  # UNKNOWN -> transparent, not held
    rms, peak = stance_tracking(a, skip_strides=2)
    assert rms <= 0.10 * peak
    assert limit_ticks(a) == 0 and limit_ticks(t) == 0
    for stride in range(2, 5):
        modes = set(t["mode"][t["stride"] == stride].astype(int))
        assert {ToeMode.HOLD, ToeMode.PUSH, ToeMode.RELEASE} <= modes, stride
