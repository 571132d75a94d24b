"""gait_phase_detector in-process: tick pairing, lockstep one-per-tick, realtime change +
heartbeat, and live == offline (the same samples through the node, the core and the CLI)."""

from __future__ import annotations

import csv
import functools
import itertools
import math
import threading
import time
from typing import Any

import pytest
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter

from exo_pantoe_control.common import topics
from exo_pantoe_control.common.qos import DIAGNOSTICS_QOS, STATE_QOS
from exo_pantoe_control.gait_phase import cli
from exo_pantoe_control.gait_phase.detector import GaitPhaseDetector
from exo_pantoe_control.gait_phase.node import GaitPhaseDetectorNode
from exo_pantoe_control.gait_phase.params import DetectorParams
from exo_pantoe_msgs.msg import FootSensors, GaitPhase, SeaState
from tests.rosutil import Spinner, wait_for

from . import synthetic as syn
from .bagmaker import stamp_of, via_stamp

pytestmark = pytest.mark.ros

OK = TransitionCallbackReturn.SUCCESS


class Rig:
    def __init__(self, overrides: dict[str, Any]) -> None:
        self.context = Context()
        rclpy.init(context=self.context)
        params = [Parameter(k, value=v) for k, v in overrides.items()]
        self.node = GaitPhaseDetectorNode(context=self.context, parameter_overrides=params)
        self.probe = Node("gait_phase_test_probe", context=self.context)
        self.lock = threading.Lock()
        self.phases: list[GaitPhase] = []
        self.diags: list[DiagnosticArray] = []
        self.probe.create_subscription(GaitPhase, topics.GAIT_PHASE, self._on_phase, STATE_QOS)
        self.probe.create_subscription(
            DiagnosticArray, topics.DIAGNOSTICS, self.diags.append, DIAGNOSTICS_QOS
        )
        self.foot = self.probe.create_publisher(FootSensors, topics.FOOT_SENSORS, STATE_QOS)
        self.ankle = self.probe.create_publisher(SeaState, topics.SEA_STATE["ankle"], STATE_QOS)
        self.spinner = Spinner(self.context, self.node, self.probe)

    def _on_phase(self, msg: GaitPhase) -> None:
        with self.lock:
            self.phases.append(msg)

    def close(self) -> None:
        self.spinner.stop()
        self.node.destroy_node()
        self.probe.destroy_node()
        rclpy.shutdown(context=self.context)

    def samples_seen(self) -> int:
        det = self.node._detector
        return det.counts.samples if det is not None else 0

    def _seen_at_least(self, n: int) -> bool:
        return self.samples_seen() >= n

    def feed(self, samples, batch: int = 25) -> None:
        assert wait_for(lambda: self.foot.get_subscription_count() > 0)
        assert wait_for(lambda: self.ankle.get_subscription_count() > 0)
        for start in range(0, len(samples), batch):
            chunk = samples[start : start + batch]
            for i, s in enumerate(chunk):
                sec, ns = stamp_of(s.time)
                foot = FootSensors(
                    tick=s.tick,
                    heel_force=s.heel,
                    forefoot_force=s.forefoot,
                    toe_force=s.toe,
                    vertical_load=s.vertical_load,
                )
                foot.header.stamp = Time(sec=sec, nanosec=ns)
                sea = SeaState(tick=s.tick, joint_angle=s.ankle_angle)
                sea.header.stamp = Time(sec=sec, nanosec=ns)
                # the two streams arrive in either order
                if (start + i) % 3 == 0:
                    self.ankle.publish(sea)
                    self.foot.publish(foot)
                else:
                    self.foot.publish(foot)
                    self.ankle.publish(sea)
            done = start + len(chunk)
            assert wait_for(functools.partial(self._seen_at_least, done)), "detector fell behind"


@pytest.fixture
def rig_factory():
    rigs: list[Rig] = []

    def make(**overrides: Any) -> Rig:
        rig = Rig(overrides)
        rigs.append(rig)
        return rig

    yield make
    for r in rigs:
        r.close()


def walk_samples():
    walk = syn.walk(strides=3, stride_time=0.8, noise_bw=0.01, lead_in=0.2, seed=4)
    return via_stamp(walk.samples)


def core_outputs(samples):
    det = GaitPhaseDetector(DetectorParams(body_mass=70.0))
    return [det.update(s) for s in samples]


def msg_key(m: GaitPhase) -> tuple:
    lt = m.last_event_time
    return (m.tick, m.phase, m.last_event, m.stride_count, None if math.isnan(lt) else lt)


def out_key(o) -> tuple:
    lt = o.last_event_time
    return (o.tick, int(o.phase), int(o.last_event), o.stride_count, None if math.isnan(lt) else lt)


def test_lockstep_publishes_one_phase_per_tick_equal_to_the_core_and_the_cli(rig_factory, tmp_path):
    samples = walk_samples()
    rig = rig_factory(clock="lockstep", body_mass=70.0)
    assert rig.node.trigger_configure() == OK
    assert rig.node.trigger_activate() == OK
    rig.feed(samples)
    assert wait_for(lambda: len(rig.phases) >= len(samples))
    time.sleep(0.05)
    with rig.lock:
        phases = list(rig.phases)
    assert [m.tick for m in phases] == [s.tick for s in samples]
    assert [m.seq for m in phases] == list(range(len(samples)))
    assert all(
        (m.header.stamp.sec, m.header.stamp.nanosec) == stamp_of(s.time)
        for m, s in zip(phases, samples, strict=True)
    )
    outs = core_outputs(samples)
    assert [msg_key(m) for m in phases] == [out_key(o) for o in outs]
    # the offline CLI over the same samples: its events are the node's event transitions
    src = tmp_path / "in.csv"
    with src.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "tick", "heel_n", "forefoot_n", "toe_n", "ankle_angle_rad"])
        for s in samples:
            w.writerow(
                [
                    repr(s.time),
                    s.tick,
                    repr(s.heel),
                    repr(s.forefoot),
                    repr(s.toe),
                    repr(s.ankle_angle),
                ]
            )
    out = tmp_path / "ev.csv"
    assert cli.main([str(src), "--body-mass", "70", "-o", str(out)]) == 0
    with out.open() as fh:
        cli_events = [(round(float(r["time_s"]), 6), r["event"]) for r in csv.DictReader(fh)]
    names = {1: "HS", 2: "FF", 3: "MS", 4: "HO", 5: "TO"}
    node_events = []
    for prev, m in itertools.pairwise(phases):
        if m.last_event and msg_key(m)[2:] != msg_key(prev)[2:]:
            node_events.append((round(m.last_event_time, 6), names[m.last_event]))
    assert len(node_events) >= 12
    # every event the node showed is in the CLI's list, in the same order; the CLI may list
    # more only where two events fell on one tick (GaitPhase shows the last)
    assert [e for e in cli_events if e in set(node_events)] == node_events
    assert len(cli_events) - len(node_events) <= 3


def test_realtime_publishes_changes_and_heartbeats(rig_factory):
    samples = walk_samples()
    rig = rig_factory(clock="realtime", body_mass=70.0, heartbeat_ticks=10)
    assert rig.node.trigger_configure() == OK
    assert rig.node.trigger_activate() == OK
    rig.feed(samples)
    outs = core_outputs(samples)
    expected_changes = sum(1 for o in outs if o.changed)
    time.sleep(0.1)
    with rig.lock:
        phases = list(rig.phases)
    ticks = [m.tick for m in phases]
    assert len(phases) < len(samples) / 5
    assert max(b - a for a, b in itertools.pairwise(ticks)) <= 10
    changed_ticks = {o.tick for o in outs if o.changed}
    assert changed_ticks <= set(ticks)
    # live == core: every published phase equals the core's output for that tick
    by_tick = {o.tick: out_key(o) for o in outs}
    assert [msg_key(m) for m in phases] == [by_tick[m.tick] for m in phases]
    assert expected_changes >= 12
    assert rig.diags, "no /diagnostics"
    values = {kv.key: kv.value for kv in rig.diags[-1].status[0].values}
    assert int(values["samples"]) > 0
    assert "events.HS" in values


def test_configure_refuses_a_heartbeat_too_slow_for_the_staleness_limit(rig_factory):
    rig = rig_factory(heartbeat_ticks=25, phase_stale_ticks=50)
    assert rig.node.trigger_configure() == TransitionCallbackReturn.FAILURE
    rig2 = rig_factory(heartbeat_ticks=24, phase_stale_ticks=50, sensor_set="load_cell")
    assert rig2.node.trigger_configure() == OK
