"""The simulated wearer: data, trajectories, events, speed scaling, determinism, joint torque."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_pantoe_control.gait_phase.events import PHASE_AFTER, Event, Phase
from exo_pantoe_sim.gait_data import TOE_OFF, load_template
from exo_pantoe_sim.wearer import (
    EVENT_ORDER,
    Wearer,
    WearerParams,
    nominal_stride_time,
    stance_fraction,
)
from exo_pantoe_sim.wearer_errors import TimeWentBackwardsError, WearerParameterError

DT = 1e-3


def run(wearer: Wearer, seconds: float, dt: float = DT) -> list:
    return [wearer.state(n * dt) for n in range(round(seconds / dt))]


@pytest.fixture(scope="module")
def walk() -> tuple[Wearer, list]:
    w = Wearer(WearerParams(), seed=3)
    return w, run(w, 12.0)


def test_template_loaded_periodic_and_fitted() -> None:
    tpl = load_template()
    for table in (*tpl.ankle, *tpl.toe, tpl.ankle_moment, tpl.vertical_grf):
        assert len(table) == tpl.size + 1
    for table in (*tpl.ankle, *tpl.toe):
        assert table[0] == pytest.approx(table[-1], abs=1e-9)
    assert tpl.ankle_fit_rms_deg < 0.2
    assert tpl.toe_fit_rms_deg < 0.5
    # Contact-model events: FF/HO within the textbook windows, MS at the GRF valley.
    assert 0.08 <= tpl.foot_flat <= 0.10
    assert 0.30 <= tpl.heel_off <= 0.40
    assert 0.25 <= tpl.mid_stance <= 0.35
    assert tpl.toe_off == TOE_OFF
    assert max(tpl.vertical_grf) == pytest.approx(1.12, abs=0.03)


def test_intended_angles_inside_the_device_range(walk) -> None:
    _, states = walk
    ankle = [math.degrees(s.ankle_angle) for s in states]
    toe = [math.degrees(s.toe_angle) for s in states]
    assert -16.0 < min(ankle) < -8.0 and 15.0 < max(ankle) < 27.0
    assert 0.0 <= min(toe) < 0.5 and 25.0 < max(toe) < 90.0


def test_every_stride_has_each_event_once_in_order(walk) -> None:
    w, states = walk
    per_stride: dict[int, list[int]] = {}
    for s in states:
        if s.event != Event.NONE:
            per_stride.setdefault(s.stride, []).append(s.event)
    complete = [k for k in per_stride if k < states[-1].stride]
    assert len(complete) >= 9
    for k in complete:
        assert per_stride[k] == [int(e) for e in EVENT_ORDER], k
        times = list(w.event_times(k).values())
        assert times == sorted(times)


def test_event_ticks_match_exact_times_and_phases(walk) -> None:
    w, states = walk
    for s in states:
        if s.event != Event.NONE:
            exact = w.event_times(s.stride)[Event(s.event)]
            assert s.time - DT < exact <= s.time + 1e-12
            assert s.phase == PHASE_AFTER[Event(s.event)]
    assert {s.phase for s in states} == {int(p) for p in Phase if p != Phase.UNKNOWN}


def test_stance_fraction_and_stride_time_at_default_speed(walk) -> None:
    w, _ = walk
    for k in range(10):
        ev = w.event_times(k)
        stance = (ev[Event.TO] - ev[Event.HS]) / w.stride_duration(k)
        assert 0.60 <= stance <= 0.65
    mean_t = sum(w.stride_duration(k) for k in range(10)) / 10
    assert mean_t == pytest.approx(nominal_stride_time(1.1), rel=0.03)
    assert 1.1 < nominal_stride_time(1.1) < 1.2


def test_loads_follow_the_contact_model(walk) -> None:
    _, states = walk
    bw = 75.0 * 9.80665
    for s in states:
        assert s.heel_load >= 0 and s.forefoot_load >= 0 and s.toe_load >= 0
        assert s.heel_load + s.forefoot_load + s.toe_load == pytest.approx(s.vertical_grf)
        if s.phase == Phase.SWING:
            assert s.vertical_grf == 0.0 and math.isnan(s.center_of_pressure)
        if s.phase == Phase.LOADING:
            assert s.forefoot_load == 0.0
        if s.phase == Phase.PUSH_OFF:
            assert s.heel_load == 0.0
    assert max(s.vertical_grf for s in states) == pytest.approx(1.1 * bw, rel=0.05)
    peak_moment = max(s.ankle_moment_demand for s in states)
    assert 1.1 * 75 < peak_moment < 1.4 * 75  # S1: 1.315 N m/kg at 1.22 m/s, lower at 1.1


def test_velocity_and_acceleration_are_derivatives_of_the_angle() -> None:
    w = Wearer(WearerParams(speed_schedule=((0.0, 1.0), (6.0, 1.4))), seed=5)
    dt = 1e-4
    states = run(w, 5.0, dt)
    for prev, cur, nxt in zip(states[::50], states[1::50], states[2::50], strict=False):
        for name in ("ankle", "toe"):
            a = [getattr(x, f"{name}_angle") for x in (prev, cur, nxt)]
            v = [getattr(x, f"{name}_velocity") for x in (prev, cur, nxt)]
            assert (a[2] - a[0]) / (2 * dt) == pytest.approx(v[1], abs=2e-3 + 2e-3 * abs(v[1]))
            acc = getattr(cur, f"{name}_acceleration")
            assert (v[2] - v[0]) / (2 * dt) == pytest.approx(acc, abs=0.5 + 0.01 * abs(acc))


def test_velocity_continuous_across_heel_strikes() -> None:
    w = Wearer(WearerParams(stride_cv=0.05), seed=11)
    dt = 1e-5
    for k in range(1, 5):
        t_hs = w.stride_start(k)
        before = w.state(t_hs - dt)
        after = w.state(t_hs)
        assert after.event == Event.HS and after.stride == k
        assert after.ankle_velocity == pytest.approx(before.ankle_velocity, abs=0.01)
        assert after.toe_velocity == pytest.approx(before.toe_velocity, abs=0.01)


def test_speed_schedule_changes_stride_time_and_amplitudes() -> None:
    params = WearerParams(stride_cv=0.0, speed_schedule=((0.0, 0.8), (20.0, 1.4)))
    w = Wearer(params, seed=0)
    k_late = 0
    while w.stride_start(k_late + 1) < 19.0:
        k_late += 1
    assert w.stride_duration(0) == pytest.approx(nominal_stride_time(0.8))
    assert w.stride_duration(k_late) < w.stride_duration(0) - 0.15
    assert stance_fraction(1.4) < stance_fraction(0.8)
    states = run(w, 20.0)
    early = max(s.ankle_moment_demand for s in states if s.stride == 0)
    late = max(s.ankle_moment_demand for s in states if s.stride == k_late)
    assert late > early * 1.1
    assert states[-1].speed == pytest.approx(1.4, abs=0.001)


def test_deterministic_for_a_seed_and_different_across_seeds() -> None:
    a = run(Wearer(WearerParams(), seed=7), 4.0)
    b = run(Wearer(WearerParams(), seed=7), 4.0)
    c = run(Wearer(WearerParams(), seed=8), 4.0)
    assert a == b
    assert [s.stride_time for s in a] != [s.stride_time for s in c]
    # The query pattern does not change the stride sequence.
    w = Wearer(WearerParams(), seed=7)
    far = w.event_times(3)
    assert far == Wearer(WearerParams(), seed=7).event_times(3)


def test_stride_variability_matches_cv() -> None:
    w = Wearer(WearerParams(stride_cv=0.03), seed=1)
    durations = [w.stride_duration(k) for k in range(400)]
    mean = sum(durations) / len(durations)
    sd = math.sqrt(sum((d - mean) ** 2 for d in durations) / (len(durations) - 1))
    assert sd / mean == pytest.approx(0.03, rel=0.2)


def test_time_going_backwards_raises_and_repeated_time_is_cached() -> None:
    w = Wearer(WearerParams(), seed=0)
    first = w.state(0.0)
    assert first.event == Event.HS
    assert w.state(0.0) is first  # the event is not lost on a repeated query
    w.state(0.5)
    with pytest.raises(TimeWentBackwardsError, match="non-decreasing"):
        w.state(0.4)
    with pytest.raises(TimeWentBackwardsError):
        w.state(math.nan)


def test_joint_torque_zero_when_tracking_and_restoring_otherwise(walk) -> None:
    w, states = walk
    s = states[400]
    for joint in ("ankle", "toe"):
        angle = getattr(s, f"{joint}_angle")
        vel = getattr(s, f"{joint}_velocity")
        acc = getattr(s, f"{joint}_acceleration")
        inertia = w.params.limb_inertia(joint)
        assert w.joint_torque(joint, angle, vel, s, inertia=0.0) == 0.0
        assert w.joint_torque(joint, angle, vel, s) == pytest.approx(inertia * acc)
        assert w.joint_torque(joint, angle + 0.1, vel, s, inertia=0.0) < 0.0
        assert w.joint_torque(joint, angle, vel + 1.0, s, inertia=0.0) < 0.0
    assert w.joint_torque("ankle", s.ankle_angle + 0.1, s.ankle_velocity, s, 0.0) == (
        pytest.approx(-40.0)
    )
    free = Wearer(WearerParams(free_limb=True), seed=0)
    fs = free.state(0.3)
    assert free.joint_torque("ankle", 0.3, 1.0, fs) == 0.0
    assert free.params.limb_inertia("ankle") == 0.0
    with pytest.raises(WearerParameterError, match="joint"):
        w.joint_torque("knee", 0.0, 0.0, s)


def test_zero_device_torque_plant_follows_the_intended_trajectory() -> None:
    """Semi-implicit Euler on I theta_dd = tau_wearer: stays on the intended curve."""
    w = Wearer(WearerParams(), seed=2)
    dt = 1e-3
    s = w.state(0.0)
    angle, vel = s.ankle_angle, s.ankle_velocity
    inertia = w.params.limb_inertia("ankle")
    worst = 0.0
    for n in range(1, 3000):
        acc = w.joint_torque("ankle", angle, vel, s) / inertia
        vel += acc * dt
        angle += vel * dt
        s = w.state(n * dt)
        worst = max(worst, abs(angle - s.ankle_angle))
    assert worst < math.radians(0.5)


def test_limb_inertia_scales_with_body_mass() -> None:
    light, heavy = WearerParams(body_mass=50.0), WearerParams(body_mass=100.0)
    assert heavy.limb_inertia("ankle") == pytest.approx(2 * light.limb_inertia("ankle"))
    assert 0.008 < WearerParams().limb_inertia("ankle") < 0.014
    assert 1e-4 < WearerParams().limb_inertia("toe") < 1e-3


@pytest.mark.parametrize(
    ("mapping", "field"),
    [
        ({"body_mass": 10.0}, "body_mass"),
        ({"speed": 3.0}, "speed"),
        ({"stride_cv": -0.1}, "stride_cv"),
        ({"ankle_stiffness": math.nan}, "ankle_stiffness"),
        ({"toe_damping": "a"}, "toe_damping"),
        ({"free_limb": 1}, "free_limb"),
        ({"speed_schedule": [[0.0, 1.0], [0.0, 1.2]]}, "speed_schedule"),
        ({"speed_schedule": [[0.0, 1.0], [5.0, 9.0]]}, "speed_schedule"),
        ({"speed_schedule": [0.0, 1.0, 5.0]}, "speed_schedule"),
        ({"bogus": 1.0}, "bogus"),
    ],
)
def test_bad_parameters_are_refused_naming_the_field(mapping, field) -> None:
    with pytest.raises(WearerParameterError, match=field):
        WearerParams.from_mapping(mapping)


def test_from_mapping_accepts_flat_schedule() -> None:
    p = WearerParams.from_mapping({"speed_schedule": [0.0, 1.0, 10.0, 1.3], "body_mass": 80})
    assert p.speed_schedule == ((0.0, 1.0), (10.0, 1.3))
    assert p.body_mass == 80.0
    assert p.speed_at(5.0) == pytest.approx(1.15)
    assert p.speed_at(50.0) == 1.3


def test_cadence_overrides_the_speed_relation() -> None:
    w = Wearer(WearerParams(cadence=100.0, stride_cv=0.0), seed=0)
    assert w.stride_duration(0) == pytest.approx(1.2)
    with pytest.raises(WearerParameterError, match="cadence"):
        WearerParams(cadence=30.0)


@settings(max_examples=25, deadline=None)
@given(
    body_mass=st.floats(30.0, 200.0),
    speed=st.floats(0.4, 2.0),
    change=st.floats(0.7, 1.3),
    stride_cv=st.floats(0.0, 0.1),
    seed=st.integers(0, 2**31),
)
def test_events_stay_ordered_for_any_valid_walker(body_mass, speed, change, stride_cv, seed):
    end_speed = min(2.0, max(0.4, speed * change))  # a +-30 % schedule within 8 s
    params = WearerParams(
        body_mass=body_mass,
        speed=speed,
        stride_cv=stride_cv,
        speed_schedule=((0.0, speed), (8.0, end_speed)),
    )
    w = Wearer(params, seed=seed)
    prev_to = -math.inf
    for k in range(8):
        times = list(w.event_times(k).values())
        assert times == sorted(times) and len(set(times)) == 5
        assert times[0] > prev_to  # swing between strides
        prev_to = times[-1]
        stance = (times[-1] - times[0]) / w.stride_duration(k)
        assert stance == pytest.approx(stance_fraction(w.stride_speed(k)), abs=1e-6)
        s = w.state(times[2])
        assert s.event == Event.MS and s.phase == Phase.TERMINAL_STANCE
        assert -16.0 < math.degrees(s.ankle_angle) < 27.0


def test_event_times_are_where_the_contact_model_crosses_the_definitions() -> None:
    eps = 1e-6
    w = Wearer(WearerParams(speed=1.3, speed_schedule=((0.0, 1.3), (6.0, 0.9))), seed=9)
    for k in range(4):
        ev = w.event_times(k)
        hs, ff, ms, ho, to = (ev[e] for e in EVENT_ORDER)
        at_hs = w.state(hs)
        assert at_hs.vertical_grf == 0.0 and w.state(hs + 1e-3).heel_load > 0.0
        assert w.state(ff - eps).forefoot_load == 0.0 and w.state(ff - eps).heel_load > 0.0
        assert w.state(ff + 1e-3).forefoot_load > 0.0
        # MS: the vertical load is lowest there between the two peaks.
        samples = [w.state(ms + d * 1e-3) for d in range(-40, 41)]
        low = min(samples, key=lambda s: s.vertical_grf)
        assert abs(low.time - ms) <= 1.5e-3
        assert w.state(ho - eps).heel_load > 0.0 and w.state(ho).heel_load == 0.0
        assert w.state(to - eps).toe_load > 0.0 and w.state(to).toe_load == 0.0
        assert w.state(to).vertical_grf == 0.0
