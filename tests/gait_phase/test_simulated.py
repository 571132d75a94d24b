"""The detector against the simulated wearer's exact events (short runs; bench/ does 200+)."""

from __future__ import annotations

import pytest

from exo_pantoe_control.gait_phase.detector import DetectedEvent, GaitPhaseDetector
from exo_pantoe_control.gait_phase.events import Event
from exo_pantoe_control.gait_phase.params import DetectorParams
from exo_pantoe_control.gait_phase.scoring import score

from . import simwalk


@pytest.fixture(scope="module")
def walk():
    return simwalk.true_walk(12, speed=1.1, seed=4)


@pytest.mark.parametrize("sensor_set", ["fsr3", "load_cell"])
@pytest.mark.parametrize("noise", [1.0, 3.0])
def test_no_missed_or_false_events_and_tight_hs_to(walk, sensor_set, noise):
    det = GaitPhaseDetector(DetectorParams(sensor_set=sensor_set, body_mass=walk.body_mass))
    events: list[DetectedEvent] = []
    for sample in simwalk.inputs(walk, sensor_set, noise, seed=11):
        events.extend(det.update(sample).events)
    events = [e for e in events if e.time > walk.truth[0][1] - 0.1]
    sc = score(events, walk.truth)
    for ev, s in sc.items():
        assert (s.missed, s.false) == (0, 0), (ev, s.summary())
    for ev in (Event.HS, Event.TO):
        assert sc[ev].summary()["stamp_median"] <= 0.010, sc[ev].summary()
    for ev in (Event.FF, Event.MS, Event.HO):
        assert sc[ev].summary()["stamp_median"] <= 0.030, sc[ev].summary()
    assert det.counts.faults == {}
