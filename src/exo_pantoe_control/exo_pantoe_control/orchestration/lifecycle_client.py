"""Drive nodes through their lifecycle services, with timeouts that name the node."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.node import Node

from ..common import topics
from ..common.lifecycle import GOAL_STATE
from .errors import OrchestrationError, TransitionRefusedError

TRANSITIONS: dict[str, int] = {
    "configure": Transition.TRANSITION_CONFIGURE,
    "activate": Transition.TRANSITION_ACTIVATE,
    "deactivate": Transition.TRANSITION_DEACTIVATE,
    "cleanup": Transition.TRANSITION_CLEANUP,
    "shutdown": Transition.TRANSITION_UNCONFIGURED_SHUTDOWN,
}
# The states each transition can be asked from (where it ends: common.lifecycle.GOAL_STATE).
START = {
    "configure": ("unconfigured",),
    "activate": ("inactive",),
    "deactivate": ("active",),
    "cleanup": ("inactive",),
    "shutdown": ("unconfigured", "inactive", "active"),
}
ANSWER_GRACE = 2.0  # s without an answer before the node's state is asked
STATE_NAMES: dict[int, str] = {
    State.PRIMARY_STATE_UNKNOWN: "unknown",
    State.PRIMARY_STATE_UNCONFIGURED: "unconfigured",
    State.PRIMARY_STATE_INACTIVE: "inactive",
    State.PRIMARY_STATE_ACTIVE: "active",
    State.PRIMARY_STATE_FINALIZED: "finalized",
}


class LifecycleClient:
    """Synchronous lifecycle calls from a helper node spun by the caller's `spin_once`."""

    def __init__(self, node: Node, spin_once: Callable[[float], None]) -> None:
        self._node = node
        self._spin_once = spin_once
        self._change: dict[str, Any] = {}
        self._get: dict[str, Any] = {}

    def _clients(self, name: str) -> tuple[Any, Any]:
        if name not in self._change:
            self._change[name] = self._node.create_client(
                ChangeState, topics.change_state_service(name)
            )
            self._get[name] = self._node.create_client(GetState, topics.get_state_service(name))
        return self._change[name], self._get[name]

    def wait_ready(self, name: str, timeout: float, alive: Callable[[], bool]) -> None:
        change, get = self._clients(name)
        deadline = time.monotonic() + timeout
        while not (change.service_is_ready() and get.service_is_ready()):
            if not alive():
                raise OrchestrationError(f"{name}: exited during start-up")
            if time.monotonic() > deadline:
                raise OrchestrationError(
                    f"{name}: hung at start-up (no lifecycle services after {timeout:.0f} s)"
                )
            self._spin_once(0.05)

    def _call(self, client: Any, request: object, name: str, what: str, timeout: float) -> Any:
        future = client.call_async(request)
        deadline = time.monotonic() + timeout
        while not future.done():
            if time.monotonic() > deadline:
                client.remove_pending_request(future)
                raise OrchestrationError(f"{name}: no answer to {what} within {timeout:.0f} s")
            self._spin_once(0.02)
        if future.exception() is not None:
            raise OrchestrationError(f"{name}: {what} failed: {future.exception()}")
        return future.result()

    def get_state(self, name: str, timeout: float = 5.0) -> str:
        _, get = self._clients(name)
        result = self._call(get, GetState.Request(), name, "get_state", timeout)
        state_id, label = int(result.current_state.id), str(result.current_state.label)
        return STATE_NAMES.get(state_id, label)

    def transition(self, name: str, transition: str, timeout: float = 10.0) -> None:
        """Ask for `transition` and wait for its answer, surviving a lost one.

        A service that has just matched can drop an answer: Fast DDS refuses to send a response
        before the server has matched the client's response reader ("failed to send response
        (timeout)" in the node's log), which `service_is_ready()` does not cover. So when no
        answer comes within ANSWER_GRACE, the node's state is asked: at the transition's goal,
        it happened; still where it started, the request is sent again; otherwise (mid-way)
        the wait goes on. Every request stays pending, and the first answer counts."""
        change, _ = self._clients(name)
        request = ChangeState.Request()
        request.transition.id = TRANSITIONS[transition]
        goal, start = GOAL_STATE[transition], START[transition]
        deadline = time.monotonic() + timeout
        pending = [change.call_async(request)]
        try:
            while True:
                grace = time.monotonic() + ANSWER_GRACE
                while time.monotonic() < min(grace, deadline):
                    done = [f for f in pending if f.done()]
                    if done:
                        self._answered(name, transition, done[0], timeout)
                        return
                    self._spin_once(0.02)
                if time.monotonic() >= deadline:
                    raise OrchestrationError(
                        f"{name}: no answer to {transition} within {timeout:.0f} s"
                    )
                try:
                    state = self.get_state(name, ANSWER_GRACE)
                except OrchestrationError:
                    continue  # that answer can be lost too; the deadline still bounds it all
                if state == goal:
                    return
                if state in start:
                    pending.append(change.call_async(request))
        finally:
            for f in pending:
                if not f.done():
                    change.remove_pending_request(f)

    def _answered(self, name: str, transition: str, future: Any, timeout: float) -> None:
        if future.exception() is not None:
            raise OrchestrationError(f"{name}: {transition} failed: {future.exception()}")
        if not future.result().success:
            state = self.get_state(name, timeout)
            raise TransitionRefusedError(name, transition, state)
