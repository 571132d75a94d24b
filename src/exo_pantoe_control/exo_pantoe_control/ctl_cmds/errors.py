"""Errors of the control CLI: each one is printed as a single line and exits with its code."""

from __future__ import annotations


class CtlError(Exception):
    """Something the command could not do; the message names what is wrong."""

    exit_code = 2


class NodeNotFoundError(CtlError):
    """The named node is not in the ROS graph (within the timeout)."""


class ServiceTimeoutError(CtlError):
    """A service did not appear, or did not answer, within the timeout."""


class NoAnswerError(ServiceTimeoutError):
    """The request was sent and no answer came within the timeout: it may have taken effect."""


class UnknownTopicError(CtlError):
    """No publisher or subscriber of the topic is in the graph, or its type cannot be imported."""


class BadValueError(CtlError):
    """A value given on the command line cannot be used (field, type or range)."""


class RefusedError(CtlError):
    """The node answered and refused (failed transition, refused parameter, Trigger false)."""
