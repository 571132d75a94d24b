"""ankle_controller in-process (own rclpy context): lockstep pairing, transparency, lifecycle
gating and DISABLED on deactivate, live parameter validation. No timing assertions."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from typing import Any

import pytest
import rclpy
from rclpy.context import Context
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter

from exo_pantoe_control.common import topics
from exo_pantoe_control.common.qos import COMMAND_QOS, STATE_QOS
from exo_pantoe_control.gait_phase.events import Phase
from exo_pantoe_control.impedance.node import ImpedanceControllerNode
from exo_pantoe_msgs.msg import ControllerState, GaitPhase, MotorCommand, SeaState
from tests.rosutil import Spinner, wait_for

pytestmark = pytest.mark.ros

OK = TransitionCallbackReturn.SUCCESS


class Probe(Node):
    def __init__(self, context: Context) -> None:
        super().__init__("impedance_test_probe", context=context)
        self.lock = threading.Lock()
        self.commands: list[Any] = []
        self.states: list[Any] = []
        self.sample_pub = self.create_publisher(SeaState, topics.SEA_STATE["ankle"], STATE_QOS)
        self.phase_pub = self.create_publisher(GaitPhase, topics.GAIT_PHASE, STATE_QOS)
        self.create_subscription(
            MotorCommand, topics.MOTOR_COMMAND["ankle"], self._on_cmd, COMMAND_QOS
        )
        self.create_subscription(
            ControllerState, topics.CONTROLLER_STATE["ankle"], self._on_state, STATE_QOS
        )

    def _on_cmd(self, msg: Any) -> None:
        with self.lock:
            self.commands.append(msg)

    def _on_state(self, msg: Any) -> None:
        with self.lock:
            self.states.append(msg)

    def sample(self, tick: int, angle: float = -0.15) -> None:
        msg = SeaState(tick=tick, joint_angle=angle, moment_arm=-0.05, status=1)
        msg.header.stamp.sec = 0
        msg.header.stamp.nanosec = tick * 1_000_000
        msg.header.frame_id = "ankle"
        msg.current_limit = 8.0
        self.sample_pub.publish(msg)

    def phase(self, tick: int, phase: Phase) -> None:
        msg = GaitPhase(tick=tick, phase=int(phase), cycle_percent=20.0)
        msg.header.stamp.nanosec = tick * 1_000_000
        self.phase_pub.publish(msg)

    def n_commands(self) -> int:
        with self.lock:
            return len(self.commands)


class Harness:
    def __init__(self, **overrides: Any) -> None:
        self.context = Context()
        rclpy.init(context=self.context)
        params = [Parameter(k, value=v) for k, v in overrides.items()]
        self.node = ImpedanceControllerNode(
            "ankle", context=self.context, parameter_overrides=params
        )
        self.probe = Probe(self.context)
        self.spinner = Spinner(self.context, self.node, self.probe)

    def matched(self) -> bool:
        return (
            self.probe.sample_pub.get_subscription_count() > 0
            and self.probe.phase_pub.get_subscription_count() > 0
            and self.node._cmd_pub is not None
            and self.node._cmd_pub.subscription_count() > 0
        )

    def close(self) -> None:
        self.spinner.stop()
        self.node.destroy_node()
        self.probe.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def harness() -> Iterator[Harness]:
    h = Harness(clock="lockstep", blend_time=0.0)
    assert h.node.trigger_configure() == OK
    assert wait_for(h.matched)
    yield h
    h.close()


def test_no_output_unless_active_then_lockstep_pairs_by_tick(harness: Harness) -> None:
    p = harness.probe
    p.sample(0)
    p.phase(0, Phase.MID_STANCE)
    # Inactive: both are heard and ignored; nothing comes back for tick 0 later either.
    assert wait_for(lambda: harness.node.ignored >= 2)
    assert harness.node.trigger_activate() == OK
    p.sample(10)  # sample(10) alone: not answered yet
    p.phase(11, Phase.MID_STANCE)  # a phase of another tick: still nothing for 10
    p.sample(11)  # completes tick 11
    assert wait_for(lambda: p.n_commands() >= 1)
    p.phase(10, Phase.MID_STANCE)  # completes tick 10
    assert wait_for(lambda: p.n_commands() >= 2)
    with p.lock:
        ticks = [c.answers_tick for c in p.commands]
        seqs = [c.seq for c in p.commands]
        first = p.commands[0]
    assert ticks == [11, 10]  # each answered only once both halves were held; never tick 0
    assert seqs == [0, 1]
    assert first.mode == MotorCommand.MODE_CURRENT
    assert first.header.stamp.nanosec == 11_000_000  # the sample's stamp, not the wall clock
    with p.lock:
        state = p.states[0]
    assert state.tick == 11 and state.desired_torque > 0.0 and not state.transparent


def test_unknown_phase_is_transparent(harness: Harness) -> None:
    p = harness.probe
    assert harness.node.trigger_activate() == OK
    p.sample(3)
    p.phase(3, Phase.UNKNOWN)
    assert wait_for(lambda: p.n_commands() >= 1)
    assert wait_for(lambda: len(p.states) >= 1)
    with p.lock:
        state = p.states[0]
    assert state.transparent
    assert state.desired_torque == 0.0
    assert state.stiffness == 0.0


def test_deactivate_in_realtime_publishes_disabled() -> None:
    """Realtime: the HAL applies the newest command until its watchdog, so it is left DISABLED."""
    h = Harness(clock="realtime", blend_time=0.0)
    try:
        assert h.node.trigger_configure() == OK
        assert wait_for(h.matched)
        p = h.probe
        assert h.node.trigger_activate() == OK
        p.sample(7)
        p.phase(7, Phase.MID_STANCE)
        assert wait_for(lambda: p.n_commands() >= 1)
        assert h.node.trigger_deactivate() == OK
        assert wait_for(lambda: p.n_commands() >= 2)
        with p.lock:
            last = p.commands[-1]
        assert last.mode == MotorCommand.MODE_DISABLED
        assert last.answers_tick == 7
    finally:
        h.close()


def test_deactivate_in_lockstep_sends_no_second_answer(harness: Harness) -> None:
    """Lockstep: every sample is answered once; a second answer would be a repeated tick."""
    p = harness.probe
    assert harness.node.trigger_activate() == OK
    p.sample(7)
    p.phase(7, Phase.MID_STANCE)
    assert wait_for(lambda: p.n_commands() >= 1)
    assert harness.node.trigger_deactivate() == OK
    assert not wait_for(lambda: p.n_commands() >= 2, timeout=0.5)
    with p.lock:
        assert [c.answers_tick for c in p.commands] == [7]


def test_bad_live_parameter_refused_naming_field(harness: Harness) -> None:
    node = harness.node
    [bad] = node.set_parameters([Parameter("assistance", value=5.0)])
    assert not bad.successful
    assert "assistance" in bad.reason and "1.5" in bad.reason
    [cross] = node.set_parameters([Parameter("force_loop.integrator_limit", value=9.0)])
    assert not cross.successful and "force_loop.integrator_limit" in cross.reason
    [clock] = node.set_parameters([Parameter("clock", value="realtime")])
    assert not clock.successful and "clock" in clock.reason
    [good] = node.set_parameters([Parameter("assistance", value=0.2)])
    assert good.successful
    assert node._ctrl is not None and node._ctrl.params["assistance"] == 0.2


def test_node_and_fast_mode_give_identical_answers() -> None:
    """The node converts SeaState -> SeaSample; the fast mode hands the HAL's JointSample over
    directly. Same inputs -> bit-identical currents and states."""
    from exo_pantoe_control.device import DEVICE
    from exo_pantoe_control.hardware.convert import sea_state
    from exo_pantoe_control.impedance.controller import for_joint
    from exo_pantoe_control.impedance.convert import sample_from_msg
    from exo_pantoe_control.impedance.params import ControllerParams

    from .harness import run_closed_loop

    inputs = run_closed_loop("active_toe", 1, seed=4, keep_inputs=True)
    for joint in ("ankle", "toe"):
        direct = for_joint(ControllerParams.from_mapping(joint), DEVICE.joint(joint))
        via_msg = for_joint(ControllerParams.from_mapping(joint), DEVICE.joint(joint))
        for sample, phase in inputs[joint].inputs:
            a = direct.update(sample, phase)
            b = via_msg.update(sample_from_msg(sea_state(sample)), phase)
            assert a == b


def test_matched_subscribers_service_reports_its_publishers_endpoint_matches() -> None:
    """What the orchestrator waits on before tick 0 (`/<node>/matched_subscribers`)."""
    import json

    from std_srvs.srv import Trigger

    h = Harness(clock="lockstep")
    try:
        client = h.probe.create_client(
            Trigger, topics.matched_subscribers_service(h.node.get_name())
        )
        assert client.wait_for_service(timeout_sec=30.0)

        def ask() -> dict[str, int]:
            future = client.call_async(Trigger.Request())
            assert wait_for(future.done)
            return dict(json.loads(future.result().message))

        assert ask() == {}  # unconfigured: no publishers yet
        assert h.node.trigger_configure() == OK
        # the probe subscribes to both: each publisher has matched exactly that one reader
        assert wait_for(
            lambda: ask() == {topics.MOTOR_COMMAND["ankle"]: 1, topics.CONTROLLER_STATE["ankle"]: 1}
        )
    finally:
        h.close()
