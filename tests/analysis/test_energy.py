"""Energy figures against analytic answers on synthetic bags (ZOH exact, trapezoid bounded)."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.analysis import analyse, trapezoid, trapezoid_parts
from exo_pantoe_control.analysis.synthetic import gait_bag
from exo_pantoe_control.device import DEVICE

H = 1e-3  # 1 kHz
T = 1.0  # stride time [s]
V = 24.0
ANKLE = next(j for j in DEVICE.joints if j.name == "ankle").motor


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


@pytest.fixture(scope="module")
def constant(tmp_path_factory) -> object:
    path = tmp_path_factory.mktemp("c") / "bag"
    gait_bag(
        path,
        4.0,
        T,
        signals={
            "ankle": {
                "bus_voltage": V,
                "bus_current": 0.5,
                "motor_voltage": 12.0,
                "motor_current": 2.0,
                "motor_velocity": 100.0,
                "joint_torque": 3.0,
                "joint_velocity": -0.5,
            }
        },
    )
    return analyse(path)


def test_constant_power_exact(constant) -> None:
    je = constant.joints["ankle"]
    assert je.n_strides == 4
    want = {
        "battery_energy": V * 0.5 * T,
        "battery_energy_no_regen": V * 0.5 * T,
        "motor_electrical_energy": 24.0 * T,
        "driver_loss": (12.0 - 24.0) * T,
        "copper_loss": 4.0 * ANKLE.resistance * T,
        "motor_work_positive": ANKLE.torque_constant * 200.0 * T,
        "joint_work_negative": -1.5 * T,
        "peak_battery_power": 12.0,
        "peak_joint_power": -1.5,
    }
    for metric, value in want.items():
        got = je.per_stride[metric]
        assert np.all(np.abs(got - value) <= 1e-9 * abs(value)), (metric, got, value)
    assert np.all(je.per_stride["joint_work_positive"] == 0.0)
    assert np.all(je.per_stride["regenerated_energy"] == 0.0)


def test_phases_add_up_to_strides(constant) -> None:
    je = constant.joints["ankle"]
    for metric in ("battery_energy", "copper_loss", "joint_work_negative"):
        np.testing.assert_allclose(
            je.per_phase[metric].sum(axis=1), je.per_stride[metric], rtol=1e-12
        )
    # Loading is 12 % of the synthetic cycle
    np.testing.assert_allclose(je.per_phase["battery_energy"][:, 1], 0.12 * 12.0, rtol=1e-9)


def _tick_mean_sine(t: np.ndarray, c: float, a: float, w: float) -> np.ndarray:
    """Exact mean of c + a sin(w s) over the tick (t - h, t]."""
    return c + a * (np.cos(w * (t - H)) - np.cos(w * t)) / (w * H)


def test_zoh_sinusoid_with_regeneration(tmp_path: Path) -> None:
    c, a, w = 0.2, 1.0, 2 * math.pi / T
    gait_bag(
        tmp_path / "b",
        3.0,
        T,
        signals={"ankle": {"bus_voltage": V, "bus_current": lambda t: _tick_mean_sine(t, c, a, w)}},
    )
    je = analyse(tmp_path / "b").joints["ankle"]
    # With regeneration: the rectangle sum of tick means is the exact integral.
    exact = V * c * T
    assert np.all(np.abs(je.per_stride["battery_energy"] - exact) <= 1e-9 * V * a * T)
    # Without: exact of max(P, 0) over a period, within n_cross * h^2 max|P'| (2 crossings).
    s = c / a
    no_regen = (
        V * T / (2 * math.pi) * (c * (math.pi + 2 * math.asin(s)) + 2 * a * math.sqrt(1 - s * s))
    )
    bound = 2 * H**2 * V * a * w
    err = np.abs(je.per_stride["battery_energy_no_regen"] - no_regen)
    assert np.all(err <= bound), (err, bound)
    assert np.all(je.per_stride["regenerated_energy"] > 0.1)


def test_trapezoid_sinusoid_work_within_bound(tmp_path: Path) -> None:
    ta, wb, phi, w = 20.0, 3.0, 0.7, 2 * math.pi / T
    gait_bag(
        tmp_path / "b",
        3.0,
        T,
        signals={
            "ankle": {
                "joint_torque": lambda t: ta * np.sin(w * t),
                "joint_velocity": lambda t: wb * np.sin(w * t + phi),
                "motor_current": lambda t: 1.5 * np.sin(w * t),
            }
        },
    )
    je = analyse(tmp_path / "b").joints["ankle"]
    # P = ta wb / 2 (cos(phi) - cos(2 w t + phi)); max|P''| = ta wb / 2 (2 w)^2
    p2 = ta * wb / 2 * (2 * w) ** 2
    signed = ta * wb / 2 * math.cos(phi) * T
    # Positive part: P > 0 where cos(2wt + phi) < cos(phi): analytic over a period
    amp = ta * wb / 2
    x = math.acos(math.cos(phi))  # = phi for 0 < phi < pi
    pos = amp * T / math.pi * (math.cos(phi) * (math.pi - x) + math.sin(x))
    net = je.per_stride["joint_work_positive"] + je.per_stride["joint_work_negative"]
    assert np.all(np.abs(net - signed) <= T * H**2 / 12 * p2)
    assert np.all(np.abs(je.per_stride["joint_work_positive"] - pos) <= T * H**2 / 8 * p2)
    copper = ANKLE.resistance * 1.5**2 * T / 2
    assert np.all(
        np.abs(je.per_stride["copper_loss"] - copper)
        <= T * H**2 / 12 * ANKLE.resistance * 1.5**2 * 2 * w**2
    )


def test_truth_and_detector_strides_agree(tmp_path: Path) -> None:
    gait_bag(tmp_path / "b", 3.5, 0.9, signals={"toe": {"bus_voltage": V, "bus_current": 0.1}})
    a, b = analyse(tmp_path / "b"), analyse(tmp_path / "b", truth=True)
    np.testing.assert_array_equal(a.joints["toe"].stride_start, b.joints["toe"].stride_start)
    assert a.joints["toe"].n_strides == 3
    assert (a.source, b.source) == ("gait_phase", "ground_truth")


def _parts_by_hand(t: list[float], p: list[float]) -> tuple[list[float], list[float]]:
    """Positive and negative areas of each segment of the linear interpolant, from geometry:
    one sign (zero counts as either) -> the trapezoid h (a + b) / 2 on that side; a sign change
    -> two triangles split at the zero t = a / (a - b) of the way, areas h a^2 / (2 |a - b|)
    (on a's side) and h b^2 / (2 |a - b|) (on b's side)."""
    pos: list[float] = []
    neg: list[float] = []
    for (t0, a), (t1, b) in itertools.pairwise(zip(t, p, strict=True)):
        h = t1 - t0
        if a >= 0.0 and b >= 0.0:
            pos.append(h * (a + b) / 2.0)
            neg.append(0.0)
        elif a <= 0.0 and b <= 0.0:
            pos.append(0.0)
            neg.append(h * (a + b) / 2.0)
        else:
            # triangle = base (the time on that side of the zero) x height (the end value) / 2;
            # base first so that tiny values do not underflow as a^2
            span = abs(a - b)
            up, down = (a, b) if a > 0.0 else (b, a)
            pos.append(h * abs(up) / span * up / 2.0)
            neg.append(h * abs(down) / span * down / 2.0)
    return pos, neg


def _assert_parts_match(t: np.ndarray, p: np.ndarray, pos: np.ndarray, neg: np.ndarray) -> None:
    """Each segment's parts equal the geometry's to 1e-12 of the segment's scale h (|a| + |b|)
    (relative to the part itself is not reachable: a sliver triangle next to a zero near one end
    loses digits in 1 - a / (a - b), e.g. 109 -> -0.0039 is 1.5e-12 off)."""
    ref_pos, ref_neg = _parts_by_hand(t.tolist(), p.tolist())
    # Plus the smallest normal double: in the subnormal range (hypothesis finds ~1e-312 powers)
    # the last bits are not representable and 1e-12 of the scale underflows to zero.
    tol = 1e-12 * np.diff(t) * (np.abs(p[:-1]) + np.abs(p[1:])) + np.finfo(float).tiny
    assert np.all(np.abs(pos - np.asarray(ref_pos)) <= tol), (pos, ref_pos)
    assert np.all(np.abs(neg - np.asarray(ref_neg)) <= tol), (neg, ref_neg)


def test_parts_by_hand_on_a_worked_example() -> None:
    # 0 -> 2 -> -2 -> -1 -> 0 -> 3 at unit steps: +1, then +0.5 / -0.5 (zero halfway), -1.5,
    # -0.5, +1.5
    pos, neg = _parts_by_hand([0.0, 1.0, 2.0, 3.0, 4.0, 5.0], [0.0, 2.0, -2.0, -1.0, 0.0, 3.0])
    assert pos == [1.0, 0.5, 0.0, 0.0, 1.5]
    assert neg == [0.0, -0.5, -1.5, -0.5, 0.0]


@given(
    st.lists(
        st.tuples(st.floats(-1e3, 1e3), st.floats(1e-4, 1.0)),  # (sample, time step before it)
        min_size=2,
        max_size=40,
    )
)
def test_parts_split_exactly(samples: list[tuple[float, float]]) -> None:
    p = np.asarray([v for v, _ in samples])
    t = np.cumsum([h for _, h in samples])  # uneven sampling
    pos, neg = trapezoid_parts(t, p)
    np.testing.assert_allclose(pos + neg, trapezoid(t, p), atol=1e-9)
    assert np.all(pos >= 0) and np.all(neg <= 0)
    # Against the per-segment geometry (independent of the implementation's formulas)
    _assert_parts_match(t, p, pos, neg)


def test_parts_split_exactly_on_a_seeded_signal() -> None:
    """Many sign changes (a zero-mean random walk), uneven steps."""
    rng = np.random.default_rng(12)
    p = np.cumsum(rng.normal(0.0, 1.0, 2001))
    p -= p.mean()
    t = np.cumsum(rng.uniform(0.5e-3, 1.5e-3, p.size))
    pos, neg = trapezoid_parts(t, p)
    assert int(np.count_nonzero(p[:-1] * p[1:] < 0)) > 20  # the crossing branch is exercised
    _assert_parts_match(t, p, pos, neg)
