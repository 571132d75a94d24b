"""The orchestrator's lifecycle calls survive a lost answer (Fast DDS drops a response sent
before the server has matched the client's response reader)."""

from __future__ import annotations

from typing import Any

import pytest
from lifecycle_msgs.msg import State
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.task import Future

from exo_pantoe_control.orchestration import lifecycle_client as lc
from exo_pantoe_control.orchestration.errors import OrchestrationError

IDS = {"unconfigured": State.PRIMARY_STATE_UNCONFIGURED, "inactive": State.PRIMARY_STATE_INACTIVE}


class FakeNode:
    """A lifecycle node seen through its two services; `lose` answers are dropped."""

    def __init__(self, lose: int, succeed: bool = True, moves: bool = True) -> None:
        self.state = "unconfigured"
        self.lose, self.succeed, self.moves = lose, succeed, moves
        self.requests = 0
        self.removed = 0
        self.on_request: Any = None  # called with the request count before it is handled

    def create_client(self, srv_type: Any, _name: str) -> Any:
        return _Client(self, srv_type)


class _Client:
    def __init__(self, node: FakeNode, srv_type: Any) -> None:
        self.node, self.srv_type = node, srv_type

    def call_async(self, _request: Any) -> Future:
        node, future = self.node, Future()
        if self.srv_type is GetState:
            response = GetState.Response()
            response.current_state.id = IDS[node.state]
            response.current_state.label = node.state
            future.set_result(response)
            return future
        node.requests += 1
        if node.on_request is not None:
            node.on_request(node.requests)
        if node.succeed and node.moves:
            node.state = "inactive"  # the transition happens even when its answer is lost
        if node.lose > 0:
            node.lose -= 1
            return future  # never answered
        response = ChangeState.Response()
        response.success = node.succeed
        future.set_result(response)
        return future

    def remove_pending_request(self, _future: Future) -> None:
        self.node.removed += 1


@pytest.fixture(autouse=True)
def _short_grace(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(lc, "ANSWER_GRACE", 0.05)


def _client(node: FakeNode) -> lc.LifecycleClient:
    return lc.LifecycleClient(node, lambda _t: None)  # type: ignore[arg-type]


def test_an_answer_lost_after_the_transition_happened_is_success() -> None:
    node = FakeNode(lose=1)
    _client(node).transition("recorder", "configure", timeout=2.0)
    assert node.requests == 1 and node.state == "inactive"
    assert node.removed == 1  # the unanswered request does not stay pending


def test_a_lost_request_is_sent_again() -> None:
    node = FakeNode(lose=1, moves=False)  # the first request is lost and does nothing
    client = _client(node)
    node.on_request = lambda n: setattr(node, "moves", n >= 2)  # the second one works
    client.transition("recorder", "configure", timeout=2.0)
    assert node.requests == 2 and node.state == "inactive"


def test_silence_ends_at_the_timeout_naming_node_and_transition() -> None:
    node = FakeNode(lose=10**6, moves=False)
    with pytest.raises(OrchestrationError, match="recorder: no answer to configure within 0 s"):
        _client(node).transition("recorder", "configure", timeout=0.3)
    assert node.requests >= 2  # asked again while the node stayed unconfigured
    assert node.removed == node.requests  # nothing left pending


def test_a_refusal_is_reported_with_the_state() -> None:
    node = FakeNode(lose=0, succeed=False)
    with pytest.raises(
        OrchestrationError, match=r"recorder: configure refused \(node is unconfigured\)"
    ):
        _client(node).transition("recorder", "configure", timeout=2.0)
