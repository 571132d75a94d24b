"""The pure detector on synthetic signals the simulator does not produce, and on bad input."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st

from exo_pantoe_control.gait_phase.detector import (
    NO_HS_YET,
    DetectorInput,
    DetectorOutput,
    GaitPhaseDetector,
)
from exo_pantoe_control.gait_phase.events import NEXT_EVENT, PHASE_AFTER, Event, Phase
from exo_pantoe_control.gait_phase.params import DetectorParams
from exo_pantoe_control.gait_phase.scoring import score

from . import synthetic as syn

SHAPES = {
    "normal": syn.NORMAL,
    "slow_loading": syn.SLOW_LOADING,
    "double_bump": syn.DOUBLE_BUMP,
    "shuffle": syn.SHUFFLE,
}


def run(samples, sensor_set="fsr3", **kw):
    det = GaitPhaseDetector(DetectorParams(sensor_set=sensor_set, body_mass=70.0, **kw))
    outs = [det.update(s) for s in samples]
    events = [e for o in outs for e in o.events]
    return det, outs, events


@pytest.mark.parametrize("sensor_set", ["fsr3", "load_cell"])
@pytest.mark.parametrize("shape", list(SHAPES))
def test_every_event_once_per_stride_on_shapes_the_simulator_lacks(shape, sensor_set):
    walk = syn.walk(strides=12, shape=SHAPES[shape], noise_bw=0.01, seed=3)
    _, _, events = run(walk.samples, sensor_set)
    sc = score(events, walk.truth)
    for ev, s in sc.items():
        assert s.missed == 0, (ev, s.summary())
        assert s.false == 0, (ev, s.summary())
    # a heel bounce shorter than confirm_time is not a contact: HS comes with the second
    # touch; a slow loading ramp crosses the contact level later (onset extrapolation helps)
    hs_tol = 0.015 if shape in ("double_bump", "slow_loading") else 0.010
    assert sc[Event.HS].summary()["stamp_median"] < hs_tol
    assert sc[Event.TO].summary()["stamp_median"] < 0.010
    assert sc[Event.HS].summary()["stamp_p95"] < 0.025
    # the load cell's FF and HO are estimates (ankle turn, load climb): only bounded here
    tol = 0.060 if sensor_set == "fsr3" else 0.120
    for ev in (Event.FF, Event.MS, Event.HO):
        assert sc[ev].summary()["stamp_median"] < tol, (ev, sc[ev].summary())


def test_events_come_in_gait_order_and_phases_follow_them():
    walk = syn.walk(strides=8, noise_bw=0.01)
    _, outs, events = run(walk.samples)
    names = [e.event for e in events]
    assert names[0] is Event.HS
    for a, b in itertools.pairwise(names):
        assert b is NEXT_EVENT[PHASE_AFTER[a]]
    for o in outs:
        if o.events:
            assert o.phase is PHASE_AFTER[o.events[-1].event]
            assert o.changed
    assert all(e.time <= e.detected_time for e in events)


def test_heel_dropout_falls_back_and_says_so():
    walk = syn.walk(strides=10, shape=syn.HEEL_DROPOUT, noise_bw=0.01)
    det, _, events = run(walk.samples)
    sc = score(events, walk.truth, window=0.2)
    assert sc[Event.HS].missed == 0
    assert sc[Event.HS].false == 0
    assert sc[Event.TO].missed == 0
    assert sc[Event.HO].missed == 0
    # HS is seen late (at forefoot contact) but still once per stride
    assert 0.005 < sc[Event.HS].summary()["stamp_median"] < 0.06
    assert det.counts.fallbacks.get("ff_without_heel", 0) >= 9
    assert det.counts.fallbacks.get("ho_from_cycle", 0) >= 9
    assert det.counts.fallbacks.get("ms_from_cycle", 0) >= 9


def test_cadence_adapts_to_a_30_percent_change():
    times = [1.1] * 6 + [0.8] * 8 + [1.45] * 8
    walk = syn.walk(strides=len(times), stride_time=times, noise_bw=0.015, seed=5)
    det, _outs, events = run(walk.samples)
    sc = score(events, walk.truth)
    assert all(s.false == 0 and s.missed == 0 for s in sc.values())
    assert det.stride_time == pytest.approx(1.45, abs=0.02)


def test_cycle_percent_rises_through_the_stride():
    walk = syn.walk(strides=6, noise_bw=0.005)
    _, outs, _ = run(walk.samples)
    known = [o for o in outs if o.phase is not Phase.UNKNOWN]
    assert len(known) > 0.9 * len(outs)  # UNKNOWN only until the first heel strike
    assert all(0.0 <= o.cycle_percent <= 100.0 for o in known)
    late = [o for o in known if o.stride_count >= 3]
    compared = 0
    for a, b in itertools.pairwise(late):
        if b.stride_count == a.stride_count:
            assert b.cycle_percent >= a.cycle_percent
            compared += 1
    assert compared > len(late) // 2  # most of three strides compared, not a few samples
    at_to = [o.cycle_percent for o in late if o.event_now is Event.TO]
    assert len(at_to) >= 3  # toe-off of strides 3, 4 and 5 at least
    assert all(55.0 < c < 65.0 for c in at_to)
    unknown = [o for o in outs if o.phase is Phase.UNKNOWN]
    assert unknown  # the walk starts before a heel strike has been seen
    assert all(math.isnan(o.cycle_percent) for o in unknown)


def _walk_with(mutate, index_from, index_to):
    walk = syn.walk(strides=8, noise_bw=0.01, seed=2)
    s = list(walk.samples)
    for i in range(index_from, index_to):
        s[i] = mutate(s[i])
    return walk, s


@pytest.mark.parametrize(
    ("mutate", "reason"),
    [
        (lambda s: replace(s, heel=math.nan), "heel_force is NaN"),
        (lambda s: replace(s, forefoot=math.inf), "forefoot_force is inf"),
        (lambda s: replace(s, heel=1e5), "heel_force outside"),
        (lambda s: replace(s, heel=400.0), "heel_force stuck at 400"),
    ],
)
def test_bad_input_goes_unknown_with_reason_then_recovers_at_next_heel_strike(mutate, reason):
    i0 = 3000  # about 2.7 s in: mid-way through the third stride
    _walk, samples = _walk_with(mutate, i0, i0 + 800)
    det, outs, _events = run(samples)
    bad = outs[i0 + 799]
    assert bad.phase is Phase.UNKNOWN
    assert reason in bad.reason
    assert math.isnan(bad.cycle_percent)
    after = [o for o in outs[i0 + 800 :] if o.phase is not Phase.UNKNOWN]
    assert after, "never recovered"
    first = after[0]
    assert first.event_now is Event.HS
    assert first.stride_count == 1  # counts restart at the recovery
    assert first.reason == ""
    assert det.counts.recoveries == 1
    assert sum(det.counts.faults.values()) == 1


def test_time_going_backwards_is_a_fault():
    walk = syn.walk(strides=5, noise_bw=0.01)
    s = list(walk.samples)
    s[2500] = replace(s[2500], time=s[2400].time)
    _, outs, _ = run(s)
    assert outs[2500].phase is Phase.UNKNOWN
    assert outs[2500].reason.startswith("time went backwards")
    assert any(o.phase is not Phase.UNKNOWN for o in outs[2600:])


def test_stuck_requires_a_loaded_sensor_not_a_quiet_one():
    # An unloaded FSR reading exactly zero all through swing is not stuck.
    walk = syn.walk(strides=4, noise_bw=0.0)
    det, outs, _ = run(walk.samples)
    assert det.counts.faults == {}
    assert outs[-1].phase is not Phase.UNKNOWN


def test_standing_still_ends_in_unknown_after_the_stall_time():
    walk = syn.walk(strides=4, noise_bw=0.01)
    last = walk.samples[-1]
    stand = [
        DetectorInput(
            time=last.time + 0.001 * (k + 1),
            tick=last.tick + k + 1,
            heel=350.0 + (k % 7),
            forefoot=330.0 + (k % 5),
            toe=5.0 + (k % 3),
            ankle_angle=0.01 * (k % 11) / 11,
        )
        for k in range(5000)
    ]
    _, outs, _ = run(walk.samples + stand)
    assert outs[-1].phase is Phase.UNKNOWN
    assert outs[-1].reason.startswith("no gait event for")


def test_waits_unknown_until_the_first_heel_strike():
    walk = syn.walk(strides=2, noise_bw=0.01, lead_in=0.5)
    _, outs, _ = run(walk.samples)
    assert outs[0].phase is Phase.UNKNOWN
    assert outs[0].reason == NO_HS_YET
    first = next(o for o in outs if o.phase is not Phase.UNKNOWN)
    assert first.event_now is Event.HS
    assert first.stride_count == 1


def test_same_samples_same_outputs():
    walk = syn.walk(strides=5, noise_bw=0.02, seed=9)
    _, a, _ = run(walk.samples)
    _, b, _ = run(walk.samples)
    assert a == b


def test_load_cell_set_needs_the_ankle_angle():
    walk = syn.walk(strides=3, noise_bw=0.01)
    samples = [replace(s, ankle_angle=math.nan) for s in walk.samples]
    _, outs, _ = run(samples, "load_cell")
    assert all(o.phase is Phase.UNKNOWN for o in outs)
    assert outs[-1].reason == "ankle_angle is NaN"


finite = st.floats(allow_nan=True, allow_infinity=True, width=64)


@given(
    st.lists(
        st.tuples(st.floats(-1.0, 0.01), finite, finite, finite, finite, finite),
        min_size=1,
        max_size=200,
    ),
    st.sampled_from(["fsr3", "load_cell"]),
)
def test_garbage_never_raises_and_outputs_stay_valid(rows, sensor_set):
    det = GaitPhaseDetector(DetectorParams(sensor_set=sensor_set))
    t = 0.0
    for dt, h, f, to, v, a in rows:
        t += dt
        out: DetectorOutput = det.update(
            DetectorInput(time=t, heel=h, forefoot=f, toe=to, vertical_load=v, ankle_angle=a)
        )
        assert out.phase in Phase
        assert (out.phase is Phase.UNKNOWN) == bool(out.reason)
        assert math.isnan(out.cycle_percent) or 0.0 <= out.cycle_percent <= 100.0


def test_heel_sensor_dropping_out_mid_run_and_coming_back():
    walk = syn.walk(strides=12, noise_bw=0.01, seed=8)
    hs = [t for e, t in walk.truth if e is Event.HS]
    lo, hi = hs[4] - 0.1, hs[8] - 0.1  # strides 5..8 with a dead heel sensor (reads ~0)
    samples = [replace(s, heel=0.0) if lo <= s.time < hi else s for s in walk.samples]
    det, outs, events = run(samples)
    sc = score(events, walk.truth, window=0.2)
    for ev, s in sc.items():
        assert (s.missed, s.false) == (0, 0), (ev, s.summary())
    assert det.counts.fallbacks.get("ff_without_heel", 0) == 4
    assert all(o.phase is not Phase.UNKNOWN for o in outs if o.time > hs[0] + 0.01)
    # once the heel is back, HO is measured again (no cycle fallback after it returns)
    late = [e for e in events if e.time > hi + 1.2 and e.event is Event.HO]
    assert late
    assert all(e.fallback == "" for e in late)


@given(
    st.lists(
        st.tuples(st.floats(0.0, 0.01), finite, finite, finite, finite),
        min_size=1,
        max_size=100,
    )
)
def test_recovers_after_any_garbage(rows):
    det = GaitPhaseDetector(DetectorParams(body_mass=70.0))
    t = 0.0
    for dt, h, f, to, a in rows:
        t += dt
        det.update(DetectorInput(time=t, heel=h, forefoot=f, toe=to, ankle_angle=a))
    walk = syn.walk(strides=3, noise_bw=0.01, seed=1)
    start = t + 1.0
    outs = [det.update(replace(s, time=start + s.time)) for s in walk.samples]
    assert outs[-1].phase is not Phase.UNKNOWN
    hs = [o for o in outs if o.event_now is Event.HS]
    assert len(hs) >= 2
