"""The `frozen` backend: wraps another backend and, from `freeze_after` seconds of its time on,
stops updating the feedback: `read()` keeps returning the last feedback from before the freeze,
marked `feedback_frozen=True`, while writes still reach the inner backend. For testing the
HAL's and the controllers' handling of a sensor bus that stalls.

Parameters: `inner` (registered backend name, default "sim", not "frozen"), `freeze_after` [s]
(>= 0, default 1.0); every other parameter is passed to the inner backend.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from exo_pantoe_control.hardware.backend import (
    Backend,
    BackendError,
    Feedback,
    JointCommand,
    available_backends,
    load_backend,
)

MAX_FREEZE_AFTER = 1.0e6  # [s]


class FrozenBackend:
    """A backend whose feedback freezes (see the module docstring)."""

    name = "frozen"

    def __init__(self) -> None:
        self.inner: Backend | None = None
        self.freeze_after = 1.0
        self._frozen: Feedback | None = None
        self._last: Feedback | None = None
        self._closed = False

    def configure(self, params: Mapping[str, Any]) -> None:
        inner_name = params.get("inner", "sim")
        if not isinstance(inner_name, str) or inner_name == self.name:
            raise BackendError(
                f"frozen backend: inner must be the name of another registered backend"
                f" ({[b for b in available_backends() if b != self.name]}), got {inner_name!r}"
            )
        freeze_after = params.get("freeze_after", 1.0)
        if (
            isinstance(freeze_after, bool)
            or not isinstance(freeze_after, int | float)
            or not (math.isfinite(freeze_after) and 0.0 <= freeze_after <= MAX_FREEZE_AFTER)
        ):
            raise BackendError(
                f"frozen backend: freeze_after: {freeze_after!r} is outside the allowed range"
                f" [0, {MAX_FREEZE_AFTER:g}] s"
            )
        if self.inner is not None:
            self.inner.close()
        inner = load_backend(inner_name)
        inner.configure({k: v for k, v in params.items() if k not in ("inner", "freeze_after")})
        self.inner = inner
        self.freeze_after = float(freeze_after)
        self._frozen = None
        self._closed = False
        self._last = inner.read()

    def read(self) -> Feedback:
        inner = self._require()
        if self._frozen is not None:
            return self._frozen
        fb = inner.read()
        if fb.time >= self.freeze_after:
            last = fb if self._last is None else self._last
            self._frozen = dataclasses.replace(last, feedback_frozen=True)
            return self._frozen
        self._last = fb
        return fb

    def write(self, commands: Mapping[str, JointCommand], dt: float) -> None:
        inner = self._require()
        if self._frozen is None:
            self._last = inner.read()  # the newest feedback from before a freeze
        inner.write(commands, dt)

    def close(self) -> None:
        """Close the inner backend. Idempotent; configure() again to reuse it."""
        self._closed = True
        if self.inner is not None:
            self.inner.close()

    def _require(self) -> Backend:
        if self.inner is None:
            raise BackendError("frozen backend: configure() must be called first")
        if self._closed:  # the frozen feedback is cached here: the inner cannot refuse it
            raise BackendError("frozen backend: closed; configure() again to reuse it")
        return self.inner
