"""Lifecycle helpers: explicit transition outcomes (as ros2/demos lifecycle_py does)."""

from __future__ import annotations

from typing import Any

from rclpy.lifecycle import Node, State, TransitionCallbackReturn

SUCCESS = TransitionCallbackReturn.SUCCESS
FAILURE = TransitionCallbackReturn.FAILURE
ERROR = TransitionCallbackReturn.ERROR

# Where each transition ends when it succeeds (asking for it again there is a no-op), for the
# tools that drive nodes from outside (orchestrator, exo-pantoe-ctl).
GOAL_STATE = {
    "configure": "inactive",
    "activate": "active",
    "deactivate": "inactive",
    "cleanup": "unconfigured",
    "shutdown": "finalized",
}


class ReleasingNode(Node):
    """A lifecycle node whose cleanup and shutdown both release what its configure created:
    subclasses implement `_teardown()` and keep their subscriptions in `_subs`."""

    _subs: list[Any]

    def on_cleanup(self, state: State) -> TransitionCallbackReturn:
        self._teardown()
        return SUCCESS

    def on_shutdown(self, state: State) -> TransitionCallbackReturn:
        self._teardown()
        return SUCCESS

    def _teardown(self) -> None:
        raise NotImplementedError

    def _destroy_subscriptions(self) -> None:
        for sub in self._subs:
            self.destroy_subscription(sub)
        self._subs = []
