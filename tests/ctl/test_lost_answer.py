"""`state set` when the change_state answer is lost: the node's state decides."""

from __future__ import annotations

from typing import Any

import pytest
from lifecycle_msgs.msg import TransitionDescription
from lifecycle_msgs.srv import ChangeState, GetAvailableTransitions, GetState

from exo_pantoe_control.ctl_cmds.errors import ServiceTimeoutError
from exo_pantoe_control.ctl_cmds.lifecycle import set_state


class _Session:
    """Answers get_state and get_available_transitions; change_state never answers, but the
    transition happens when `moves`."""

    def __init__(self, moves: bool) -> None:
        self.state, self.moves = "unconfigured", moves

    def call(self, srv_type: Any, service: str, request: Any) -> Any:
        if srv_type is GetState:
            resp = GetState.Response()
            resp.current_state.label = self.state
            return resp
        if srv_type is GetAvailableTransitions:
            resp = GetAvailableTransitions.Response()
            desc = resp.available_transitions
            t = TransitionDescription()
            t.transition.id, t.transition.label = 1, "configure"
            desc.append(t)
            return resp
        assert srv_type is ChangeState
        if self.moves:
            self.state = "inactive"
        raise ServiceTimeoutError(f"service {service} did not answer within 5 s")


def test_lost_answer_after_the_transition_is_ok(capsys: pytest.CaptureFixture[str]) -> None:
    s = _Session(moves=True)
    assert set_state(s, "recorder", "configure") == "inactive"  # type: ignore[arg-type]
    assert "configure ok (unconfigured -> inactive; its answer was lost)" in capsys.readouterr().out


def test_lost_answer_without_the_transition_still_fails() -> None:
    with pytest.raises(ServiceTimeoutError, match="did not answer"):
        set_state(_Session(moves=False), "recorder", "configure")  # type: ignore[arg-type]
