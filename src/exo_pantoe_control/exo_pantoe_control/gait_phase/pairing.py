"""Pair the foot sensors and joint angles of the same HAL tick into one detector input.

The node (live and lockstep) and the offline bag reader both feed messages through this one
pairer, in arrival order, so all three hand the core identical inputs. A tick is complete when
each required stream has delivered it; the input is stamped with the foot sample's stamp.
Incomplete ticks older than a completed one are dropped and counted (a lost message).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .detector import DetectorInput

STREAMS = ("foot", "ankle", "toe")


@dataclass
class _Partial:
    time: float = math.nan
    heel: float = math.nan
    forefoot: float = math.nan
    toe: float = math.nan
    vertical_load: float = math.nan
    ankle_angle: float = math.nan
    toe_angle: float = math.nan
    have: set[str] = field(default_factory=set)


class TickPairer:
    def __init__(self, streams: tuple[str, ...] = ("foot", "ankle"), max_pending: int = 1000):
        unknown = [s for s in streams if s not in STREAMS]
        if unknown or "foot" not in streams:
            raise ValueError(f"streams: {streams!r} must include 'foot' and be from {STREAMS}")
        self.streams = frozenset(streams)
        self.max_pending = max_pending
        self._pending: dict[int, _Partial] = {}
        self._last_done = -1
        self.dropped = 0  # ticks that never completed
        self.late = 0  # samples for ticks already completed or dropped

    def foot(
        self, tick: int, time: float, forces: tuple[float, float, float, float]
    ) -> DetectorInput | None:
        """forces = (heel, forefoot, toe, vertical_load) [N]"""
        p = self._slot(tick)
        if p is None:
            return None
        p.time = time
        p.heel, p.forefoot, p.toe, p.vertical_load = forces
        return self._add(tick, p, "foot")

    def joint(self, joint: str, tick: int, angle: float) -> DetectorInput | None:
        if joint not in self.streams:
            return None
        p = self._slot(tick)
        if p is None:
            return None
        if joint == "ankle":
            p.ankle_angle = angle
        else:
            p.toe_angle = angle
        return self._add(tick, p, joint)

    def _slot(self, tick: int) -> _Partial | None:
        if tick <= self._last_done:
            self.late += 1
            return None
        p = self._pending.get(tick)
        if p is None:
            if len(self._pending) >= self.max_pending:
                oldest = min(self._pending)
                del self._pending[oldest]
                self.dropped += 1
            p = self._pending[tick] = _Partial()
        return p

    def _add(self, tick: int, p: _Partial, stream: str) -> DetectorInput | None:
        p.have.add(stream)
        if p.have != self.streams:
            return None
        del self._pending[tick]
        stale = [k for k in self._pending if k < tick]
        for k in stale:
            del self._pending[k]
        self.dropped += len(stale)
        self._last_done = tick
        return DetectorInput(
            time=p.time,
            tick=tick,
            heel=p.heel,
            forefoot=p.forefoot,
            toe=p.toe,
            vertical_load=p.vertical_load,
            ankle_angle=p.ankle_angle,
            toe_angle=p.toe_angle,
        )
