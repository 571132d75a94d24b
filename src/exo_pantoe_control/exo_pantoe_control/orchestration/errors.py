"""Errors of the orchestrator; each names the node or field at fault."""

from __future__ import annotations


class OrchestrationError(RuntimeError):
    """The run could not go on; the message names the node and the reason."""


class ScenarioError(ValueError):
    """A scenario file is malformed; the message names the field and what is allowed."""
