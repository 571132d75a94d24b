"""Errors of the orchestrator; each names the node or field at fault."""

from __future__ import annotations


class OrchestrationError(RuntimeError):
    """The run could not go on; the message names the node and the reason."""


class TransitionRefusedError(OrchestrationError):
    """A node answered a lifecycle transition with failure (its log says why)."""

    def __init__(self, node: str, transition: str, state: str) -> None:
        super().__init__(f"{node}: {transition} refused (node is {state}); see its log")
        self.node, self.transition, self.state = node, transition, state


class ScenarioError(ValueError):
    """A scenario file is malformed; the message names the field and what is allowed."""
