"""The e-stop latch: set by the topic (std_msgs/Bool true) or the service; cleared only by a
reset, and only while the topic no longer holds true."""

from __future__ import annotations


class EStop:
    def __init__(self) -> None:
        self.latched = False
        self.input_active = False  # newest value on the e-stop topic
        self.reason = ""
        self.count = 0  # times it was triggered

    def trigger(self, reason: str) -> None:
        if not self.latched:
            self.count += 1
            self.reason = reason
        self.latched = True

    def set_input(self, active: bool, reason: str = "e-stop topic") -> None:
        self.input_active = active
        if active:
            self.trigger(reason)

    def cause(self) -> str | None:
        """Why a reset must be refused now, or None."""
        return "e-stop topic still holds true" if self.input_active else None

    def reset(self) -> None:
        self.latched = False
        self.reason = ""
