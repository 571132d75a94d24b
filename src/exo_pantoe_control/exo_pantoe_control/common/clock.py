"""Clock modes (DESIGN.md "One tick, three ways to run it")."""

from __future__ import annotations

from enum import StrEnum

from .errors import ParameterError


class ClockMode(StrEnum):
    REALTIME = "realtime"  # hardware: the HAL holds rate_hz against the wall clock
    LOCKSTEP = "lockstep"  # simulation over DDS: the HAL steps when every expected answer is in

    @classmethod
    def parse(cls, value: str) -> ClockMode:
        try:
            return cls(value)
        except ValueError:
            allowed = ", ".join(m.value for m in cls)
            raise ParameterError(f"clock: {value!r} is not one of {allowed}") from None
