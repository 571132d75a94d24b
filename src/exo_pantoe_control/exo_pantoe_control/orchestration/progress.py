"""A one-line progress bar on stderr: strides done and the real-time factor."""

from __future__ import annotations

import sys
from typing import TextIO


class ProgressBar:
    def __init__(self, total: int, label: str, stream: TextIO | None = None) -> None:
        self.total = max(1, total)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self._last = ""
        self._tty = self.stream.isatty()

    def render(self, done: int, sim_time: float, wall_time: float) -> str:
        frac = min(1.0, done / self.total)
        width = 30
        filled = round(frac * width)
        rtf = sim_time / wall_time if wall_time > 0 else 0.0
        return (
            f"{self.label} [{'#' * filled}{'.' * (width - filled)}] "
            f"{done}/{self.total} strides  sim {sim_time:7.2f} s  RTF {rtf:5.2f}x"
        )

    def update(self, done: int, sim_time: float, wall_time: float) -> None:
        line = self.render(done, sim_time, wall_time)
        if line == self._last:
            return
        self._last = line
        if self._tty:
            self.stream.write("\r" + line)
        elif done != getattr(self, "_last_done", -1):
            self.stream.write(line + "\n")  # not a terminal (CI logs): one line per stride
        self._last_done = done
        self.stream.flush()

    def close(self) -> None:
        if self._tty and self._last:
            self.stream.write("\n")
            self.stream.flush()
