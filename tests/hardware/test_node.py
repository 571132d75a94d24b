"""hardware_node in-process (own rclpy context, MultiThreadedExecutor) with a scripted backend
and a test-side echo controller. No timing assertions: watchdog behaviour is counted in ticks."""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable, Iterator
from typing import Any

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.context import Context
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from exo_pantoe_control.common import topics
from exo_pantoe_control.common.qos import COMMAND_QOS, LATCHED_QOS, STATE_QOS
from exo_pantoe_control.hardware.node import HardwareNode
from exo_pantoe_control.safety import SafetyLayer, SafetyOutcome, Status
from exo_pantoe_msgs.msg import MotorCommand, SeaState
from tests.rosutil import Spinner, wait_for

from .hal_fakes import ScriptedBackend

pytestmark = pytest.mark.ros

OK = TransitionCallbackReturn.SUCCESS
FAIL = TransitionCallbackReturn.FAILURE


class Probe(Node):
    """Records every sample and diagnostics message; optionally answers like a controller.

    `answer(joint, tick) -> (mode, current, answers_tick) | None` decides each reply."""

    def __init__(self, context: Context) -> None:
        super().__init__("hal_test_probe", context=context)
        self.lock = threading.Lock()
        self.samples: dict[str, list[SeaState]] = {j: [] for j in topics.JOINTS}
        self.diagnostics: list[DiagnosticArray] = []
        self.clock: list[Clock] = []
        self.answer: Callable[[str, int], tuple[int, float, int] | None] | None = None
        self.cmd_pubs = {
            j: self.create_publisher(MotorCommand, topics.MOTOR_COMMAND[j], COMMAND_QOS)
            for j in topics.JOINTS
        }
        self.estop_pub = self.create_publisher(Bool, topics.ESTOP, LATCHED_QOS)
        for j in topics.JOINTS:
            self.create_subscription(
                SeaState, topics.SEA_STATE[j], functools.partial(self._on_sample, j), STATE_QOS
            )
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diag, 10)
        self.create_subscription(Clock, topics.CLOCK, self.clock.append, 10)
        self.lifecycle_client = self.create_client(
            ChangeState, topics.change_state_service(topics.HARDWARE_NODE)
        )
        self.clients_ = {
            name: self.create_client(Trigger, name)
            for name in (topics.RESET_FAULT_SERVICE, topics.ESTOP_SERVICE, topics.CALIBRATE_SERVICE)
        }

    def _on_sample(self, joint: str, msg: SeaState) -> None:
        with self.lock:
            self.samples[joint].append(msg)
        if self.answer is not None:
            reply = self.answer(joint, msg.tick)
            if reply is not None:
                mode, current, answers = reply
                out = MotorCommand(mode=mode, current=current, answers_tick=answers)
                out.header.stamp = msg.header.stamp
                out.header.frame_id = joint
                self.cmd_pubs[joint].publish(out)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        with self.lock:
            self.diagnostics.append(msg)

    def ticks(self, joint: str = "ankle") -> list[int]:
        with self.lock:
            return [m.tick for m in self.samples[joint]]

    def last(self, joint: str = "ankle") -> SeaState | None:
        with self.lock:
            return self.samples[joint][-1] if self.samples[joint] else None

    def transition(self, transition_id: int) -> bool:
        """Ask for a transition through /hardware_node/change_state (runs on the executor)."""
        client = self.lifecycle_client
        assert client.wait_for_service(timeout_sec=5.0)
        req = ChangeState.Request()
        req.transition.id = transition_id
        future = client.call_async(req)
        assert wait_for(future.done)
        return bool(future.result().success)

    def call(self, service: str) -> Any:
        client = self.clients_[service]
        assert client.wait_for_service(timeout_sec=5.0)
        future = client.call_async(Trigger.Request())
        assert wait_for(future.done)
        return future.result()


class Harness:
    def __init__(self, overrides: dict[str, Any], backend: ScriptedBackend | None) -> None:
        self.context = Context()
        rclpy.init(context=self.context)
        self._backend = backend
        params = [Parameter(k, value=v) for k, v in overrides.items()]
        # backend None: the node finds the backend by name through the entry points.
        factory = None if backend is None else (lambda name: backend)
        self.hal = HardwareNode(
            backend_factory=factory, context=self.context, parameter_overrides=params
        )
        self.probe = Probe(self.context)
        # One thread, as in production (common.node_main): transitions requested through the
        # lifecycle service then run on the thread that spins.
        self.spinner = Spinner(self.context, self.hal, self.probe)

    @property
    def backend(self) -> ScriptedBackend:
        """The scripted backend (tests that use one)."""
        assert self._backend is not None
        return self._backend

    def matched(self) -> bool:
        hal_pubs = all(self.hal._pubs[j].subscription_count() > 0 for j in topics.JOINTS)
        cmds = all(p.get_subscription_count() > 0 for p in self.probe.cmd_pubs.values())
        return hal_pubs and cmds

    def configure_and_activate(self) -> None:
        assert self.hal.trigger_configure() == OK
        assert wait_for(self.matched)
        assert self.hal.trigger_activate() == OK

    def close(self) -> None:
        self.spinner.stop()
        self.hal.finalize()
        self.hal.destroy_node()
        self.probe.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def make() -> Iterator[Callable[..., Harness]]:
    made: list[Harness] = []

    def factory(
        scripted: ScriptedBackend | None = None, registered: bool = False, **overrides: Any
    ) -> Harness:
        base = {"clock": "lockstep", "backend": "scripted", "lockstep_wait_timeout": 3.0}
        base.update(overrides)
        h = Harness(base, None if registered else (scripted or ScriptedBackend()))
        made.append(h)
        return h

    yield factory
    for h in made:
        h.close()


def echo(current: float = 0.3, until: int | None = None) -> Callable[[str, int], Any]:
    def answer(joint: str, tick: int) -> tuple[int, float, int] | None:
        if until is not None and tick > until:
            return None
        return (1, current, tick)

    return answer


def test_lifecycle_walk_explicit_outcomes(make: Callable[..., Harness]) -> None:
    h = make()
    h.probe.answer = echo()
    hal, backend = h.hal, h.backend
    assert hal.trigger_configure() == OK
    assert hal._state_machine.current_state[1] == "inactive"
    assert wait_for(h.matched)
    assert hal.trigger_activate() == OK
    assert wait_for(lambda: len(h.probe.ticks()) > 20)
    assert hal.trigger_deactivate() == OK
    assert backend.writes[-1][0] == {"ankle": None, "toe": None}  # open circuit
    assert h.probe.transition(Transition.TRANSITION_CLEANUP)
    assert hal._state_machine.current_state[1] == "unconfigured"
    assert backend.closed
    assert hal.trigger_configure() == OK  # a cleaned-up node configures again
    assert h.probe.transition(Transition.TRANSITION_INACTIVE_SHUTDOWN)
    assert hal._state_machine.current_state[0] == State.PRIMARY_STATE_FINALIZED


def test_lockstep_echo_contiguous_ticks_clock_and_current(make: Callable[..., Harness]) -> None:
    h = make()
    h.probe.answer = echo(0.3)
    h.configure_and_activate()
    assert wait_for(lambda: len(h.probe.ticks("toe")) > 100)
    h.hal.trigger_deactivate()
    for j in topics.JOINTS:
        with h.probe.lock:
            msgs = list(h.probe.samples[j])
        assert [m.tick for m in msgs] == list(range(len(msgs)))  # tick 0 first, no gap
        assert [m.seq for m in msgs] == list(range(len(msgs)))
        assert all(m.header.stamp.nanosec == (m.tick * 1_000_000) % 10**9 for m in msgs)
        assert all(m.header.frame_id == j for m in msgs)
        assert msgs[-1].status & Status.ENABLED
    currents = [w[0]["ankle"] for w in h.backend.writes[1:50]]
    assert currents and all(c == 0.3 for c in currents)
    assert h.probe.clock  # /clock published in lockstep


def test_watchdog_trips_within_timeout_plus_one_tick(make: Callable[..., Harness]) -> None:
    """After tick 30 the ankle keeps replying but for tick 30: a stale command."""
    h = make(command_timeout=0.005)
    last_fresh = 30

    def answer(joint: str, tick: int) -> tuple[int, float, int]:
        if joint == "ankle" and tick > last_fresh:
            return (1, 0.3, last_fresh)
        return (1, 0.3, tick)

    h.probe.answer = answer
    h.configure_and_activate()

    def faulted() -> list[SeaState]:
        with h.probe.lock:
            return [m for m in h.probe.samples["ankle"] if m.status & Status.FAULT_WATCHDOG]

    assert wait_for(lambda: bool(faulted()))
    first = faulted()[0]
    # The sample of tick k shows what the step at tick k - 1 decided.
    tripped_at_step = first.tick - 1
    assert tripped_at_step - last_fresh <= round(0.005 / 0.001) + 1
    assert tripped_at_step - last_fresh >= round(0.005 / 0.001)  # not early either
    assert first.status & Status.FAULT_WATCHDOG
    # Latched, and the current stays zero while it is.
    assert wait_for(lambda: h.probe.ticks()[-1] > first.tick + 10)
    after = [w[0]["ankle"] for w in h.backend.writes[first.tick :]]
    assert after and all(c is None for c in after)


def test_realtime_watchdog_trips_at_the_first_tick_past_the_timeout(
    make: Callable[..., Harness], monkeypatch: pytest.MonkeyPatch
) -> None:
    """realtime: ticks are deadline slots, so the watchdog can be judged in ticks too. The
    timeout is long (0.5 s) so that late answers do not trip it before the answers stop: this
    VM stalls threads for up to ~80 ms (bench/ceiling.py), and once a 0.1 s timeout tripped at
    tick 216 on answers delayed that long (the probe then caught up to tick 200).

    What each step judged is read from the safety stage itself: every ankle apply is recorded
    with its HAL time, its outcome and the newest answered sample's time after it. Not from the
    probe's samples: under load its KEEP_LAST subscription drops some (once the sample before
    the first faulted one it got was 13 ticks before the tripping step). Not from the newest
    answer at the end either: answers arrive up to ~0.4 s late here and the stage still takes
    a valid one after the trip, so a late answer can move `newest` past the trip's."""
    applied: list[tuple[float, int, float]] = []  # (HAL time, status bits, newest answer time)
    original = SafetyLayer.apply

    def recording(self: SafetyLayer, joint: str, *args: Any, **kwargs: Any) -> SafetyOutcome:
        outcome = original(self, joint, *args, **kwargs)
        if joint == "ankle" and self.enabled:
            t = args[2] if len(args) > 2 else kwargs["t"]
            applied.append((t, int(outcome.status), self.newest_answer_time(joint)))
        return outcome

    monkeypatch.setattr(SafetyLayer, "apply", recording)
    timeout, stop_after = 0.5, 200
    h = make(clock="realtime", command_timeout=timeout)
    h.probe.answer = echo(0.0, until=stop_after)
    h.configure_and_activate()

    def tripped() -> int | None:
        faulted = (i for i, row in enumerate(list(applied)) if row[1] & Status.FAULT_WATCHDOG)
        return next(faulted, None)

    assert wait_for(lambda: tripped() is not None, timeout=8.0)
    assert h.hal.trigger_deactivate() == OK
    core = h.hal._core
    assert core is not None
    first = tripped()
    assert first is not None and first > 0

    def ticks(i: int) -> tuple[int, int]:  # (tick of step i, tick its newest answer answered)
        t, _, newest = applied[i]
        return round(t / core.dt), round(newest / core.dt)

    (judged, newest), (before, newest_before) = ticks(first), ticks(first - 1)
    assert 0 < newest <= stop_after  # answered until the answers stopped
    limit = round(timeout / core.dt)
    assert judged - newest > limit  # stale when it tripped ...
    assert before - newest_before <= limit  # ... and still fresh one step earlier
    assert judged - newest == limit + 1 or judged - before > 1  # one tick late, or slots skipped


def test_lockstep_timeout_latches_and_names_missing_joint(make: Callable[..., Harness]) -> None:
    h = make(lockstep_wait_timeout=0.2)
    h.probe.answer = lambda joint, tick: None if joint == "toe" and tick >= 5 else (1, 0.3, tick)
    h.configure_and_activate()
    assert wait_for(lambda: bool((h.probe.last() or SeaState()).status & Status.FAULT_LOCKSTEP))
    assert h.backend.writes[-1][0]["ankle"] is None
    ticks = h.probe.ticks()
    assert ticks[-1] == 6  # tick 5 published, no step, then the fault sample
    reasons = h.hal._core.safety.fault_reasons()["ankle"]  # type: ignore[union-attr]
    assert "toe" in reasons["FAULT_LOCKSTEP"]


def test_estop_topic_and_service_latch_and_current_stays_zero(
    make: Callable[..., Harness],
) -> None:
    h = make()
    h.probe.answer = echo(0.5)
    h.configure_and_activate()
    assert wait_for(lambda: len(h.probe.ticks()) > 10)
    h.probe.estop_pub.publish(Bool(data=True))
    assert wait_for(lambda: bool((h.probe.last() or SeaState()).status & Status.FAULT_ESTOP))
    n = len(h.backend.writes)
    assert wait_for(lambda: len(h.backend.writes) > n + 20)
    assert all(w[0]["ankle"] is None for w in h.backend.writes[n:])
    refused = h.probe.call(topics.RESET_FAULT_SERVICE)
    assert not refused.success
    assert "e-stop" in refused.message
    h.probe.estop_pub.publish(Bool(data=False))
    assert wait_for(lambda: not h.hal._core.safety.estop.input_active)  # type: ignore[union-attr]
    assert (h.probe.last() or SeaState()).status & Status.FAULT_ESTOP  # still latched
    assert h.probe.call(topics.RESET_FAULT_SERVICE).success
    assert wait_for(lambda: h.backend.writes[-1][0]["ankle"] == 0.5)
    # The service latches too.
    assert h.probe.call(topics.ESTOP_SERVICE).success
    assert wait_for(lambda: bool((h.probe.last() or SeaState()).status & Status.FAULT_ESTOP))
    n = len(h.backend.writes)
    assert wait_for(lambda: len(h.backend.writes) > n + 20)
    assert all(w[0]["ankle"] is None for w in h.backend.writes[n + 1 :])


def test_estop_service_before_configure_latches_and_resets(
    make: Callable[..., Harness],
) -> None:
    h = make()
    assert h.probe.call(topics.ESTOP_SERVICE).success
    assert h.hal.trigger_configure() == OK
    core = h.hal._core
    assert core is not None
    assert core.safety.status("ankle") & Status.FAULT_ESTOP
    assert h.probe.call(topics.RESET_FAULT_SERVICE).success  # the topic never held true
    assert not core.safety.status("ankle") & Status.FAULT_ESTOP


def test_frozen_backend_reported_on_diagnostics(make: Callable[..., Harness]) -> None:
    backend = ScriptedBackend()
    backend.frozen = True
    h = make(scripted=backend, diagnostics_rate_hz=10.0)
    h.probe.answer = echo()
    h.configure_and_activate()

    def frozen_reported() -> bool:
        with h.probe.lock:
            diags = list(h.probe.diagnostics)
        return any("frozen" in s.message and s.level == b"\x02" for d in diags for s in d.status)

    assert wait_for(frozen_reported)
    assert (h.probe.last() or SeaState()).status & Status.FEEDBACK_FROZEN


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("rate_hz", 0.0),
        ("clock", "sometimes"),
        ("command_timeout", 5.0),
        ("expected_commands", ["knee"]),
    ],
)
def test_bad_parameter_refused_at_configure_naming_it(
    make: Callable[..., Harness], name: str, value: Any
) -> None:
    h = make(**{name: value})
    assert h.hal.trigger_configure() == FAIL
    assert any(e.startswith(name) for e in h.hal.configure_errors), h.hal.configure_errors
    assert any("allowed range" in e or "one of" in e for e in h.hal.configure_errors)


def test_integer_values_for_float_parameters_are_accepted(make: Callable[..., Harness]) -> None:
    h = make(rate_hz=500, calibration_pose=[0, 0])  # as a YAML file would give them
    assert h.hal.trigger_configure() == OK, h.hal.configure_errors
    assert h.hal._core is not None
    assert h.hal._core.dt == pytest.approx(0.002)


def test_calibrate_service_zeroes_and_stores(make: Callable[..., Harness], tmp_path: Any) -> None:
    path = tmp_path / "cal.yaml"
    h = make(scripted=ScriptedBackend(encoder_offset=500), calibration_file=str(path))
    assert h.hal.trigger_configure() == OK
    reply = h.probe.call(topics.CALIBRATE_SERVICE)
    assert reply.success, reply.message
    assert path.exists()
    h.probe.answer = echo()
    assert wait_for(h.matched)
    assert h.hal.trigger_activate() == OK
    assert wait_for(lambda: h.probe.last() is not None)
    sample = h.probe.last()
    assert sample is not None
    assert sample.encoder_counts == 0
    assert not sample.status & Status.NOT_CALIBRATED


def test_realtime_walk_publishes_and_stops(make: Callable[..., Harness]) -> None:
    # A generous watchdog: on a loaded machine a DDS round trip can exceed 5 ms, and this test
    # is about the loop, not the watchdog.
    h = make(clock="realtime", command_timeout=0.5)
    h.probe.answer = echo(0.2)
    h.configure_and_activate()
    assert wait_for(lambda: len(h.probe.ticks()) > 200)
    assert h.hal.trigger_deactivate() == OK
    ticks = h.probe.ticks()
    assert ticks == sorted(set(ticks))  # increasing; gaps where slots were skipped (or dropped)
    stats = h.hal.loop_stats()
    assert stats["iterations"] >= len(ticks)
    assert h.backend.writes[-1][0] == {"ankle": None, "toe": None}
    assert any(w[0]["ankle"] == 0.2 for w in h.backend.writes)
