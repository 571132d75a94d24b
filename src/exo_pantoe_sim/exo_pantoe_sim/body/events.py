"""Ground-truth gait events of the exo foot, marked causally from its contact forces.

The dynamic wearer's ground truth (issue 14) uses DESIGN.md's definitions on what the contact
produces, not on a phase clock: HS the foot's load rises after a swing; FF the forefoot loaded
while the heel is; MS the valley of the vertical load between its two peaks; HO the heel
unloads; TO the toe (the whole foot) unloads. Each event is marked at the tick it is known:
HS, FF, HO and TO at their threshold crossing; MS only once the load has risen `valley_rise`
above its running minimum after the first peak, so it is published late, with the valley's
true time in `event_time`. A foot that unloads before push-off bounces (no TO); one that stays
off for a swing starts a new stride at its next contact. Thresholds have hysteresis (on above
`on`, off below `off`) so a contact that chatters in one tick does not mark an event twice.

Pure: forces in [N], time in [s], one `update` per tick, no clock of its own. The update is
compiled (events_kernel.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NoReturn

import numpy as np

from exo_pantoe_control.gait_phase.events import PHASE_AFTER, Event, Phase
from exo_pantoe_sim.body import events_kernel
from exo_pantoe_sim.body.errors import BodyError

CONTACT_ON = 20.0  # N: as validation.CONTACT_THRESHOLD, the foot is in stance above this
CONTACT_OFF = 10.0  # N: and leaves it below this
MIN_SWING = 0.2  # s: as validation.MIN_SWING, a heel strike ends an unloaded spell this long
VALLEY_RISE = 0.03  # body weights above the valley before MS is confirmed
VALLEY_DEPTH = 0.05  # body weights the load must fall below the first peak to make a valley


@dataclass(frozen=True)
class EventThresholds:
    """Validated thresholds of the marker."""

    on: float = CONTACT_ON  # [N]
    off: float = CONTACT_OFF  # [N]
    min_swing: float = MIN_SWING  # [s]
    valley_rise: float = VALLEY_RISE  # [BW]
    valley_depth: float = VALLEY_DEPTH  # [BW]

    def __post_init__(self) -> None:
        checks = {
            "on": (self.on, 1.0, 500.0),
            "off": (self.off, 0.0, 500.0),
            "min_swing": (self.min_swing, 0.0, 1.0),
            "valley_rise": (self.valley_rise, 0.001, 0.5),
            "valley_depth": (self.valley_depth, 0.001, 0.5),
        }
        for name, (value, lo, hi) in checks.items():
            if not (math.isfinite(value) and lo <= value <= hi):
                raise BodyError(f"event threshold {name} must be in [{lo}, {hi}], got {value}")
        if self.off >= self.on:
            raise BodyError(f"event threshold off ({self.off} N) must be below on ({self.on} N)")


@dataclass(frozen=True)
class Marked:
    """The marker's answer for one tick."""

    event: Event  # NONE when nothing happened this tick
    phase: Phase  # the phase the latest event opened (UNKNOWN before the first HS)
    event_time: float  # [s] true time of `event` (earlier than now for a confirmed MS); NaN if NONE


class GroundTruthEvents:
    """Causal HS / FF / MS / HO / TO marker of one foot (see the module docstring); the state
    machine is events_kernel.update, on this marker's `state` array."""

    def __init__(self, body_weight: float, thresholds: EventThresholds | None = None) -> None:
        if not (math.isfinite(body_weight) and body_weight > 0.0):
            raise BodyError(f"body_weight must be > 0 N, got {body_weight}")
        t = thresholds or EventThresholds()
        self.params = np.zeros(events_kernel.N_PARAMS)
        self.params[events_kernel.P_ON] = t.on
        self.params[events_kernel.P_OFF] = t.off
        self.params[events_kernel.P_MIN_SWING] = t.min_swing
        self.params[events_kernel.P_VALLEY_RISE] = t.valley_rise
        self.params[events_kernel.P_VALLEY_DEPTH] = t.valley_depth
        self.params[events_kernel.P_BODY_WEIGHT] = body_weight
        self.state = events_kernel.initial_state()
        # the answer of a tick without an event, per phase (Marked is frozen: shared)
        self._none = {phase: Marked(Event.NONE, phase, math.nan) for phase in Phase}

    @property
    def phase(self) -> Phase:
        """The phase the latest event opened (UNKNOWN before the first HS)."""
        return Phase(int(self.state[events_kernel.S_PHASE]))

    @property
    def event_time(self) -> float:
        """The last update's event's true time [s] (NaN if it marked none)."""
        return float(self.state[events_kernel.S_EVENT_TIME])

    def update(self, t: float, heel: float, forefoot: float, total: float) -> Marked:
        """One tick: the heel and forefoot regions' and the whole foot's normal force [N]."""
        event = events_kernel.update(self.state, self.params, t, heel, forefoot, total)
        if event < 0:
            self.refuse(event, t, {"heel": heel, "forefoot": forefoot, "total": total})
        if event == events_kernel.NONE:
            return self._none[self.phase]
        return Marked(Event(event), self.phase, self.event_time)

    def refuse(self, code: int, t: float, forces: dict[str, float]) -> NoReturn:
        """Raise BodyError for a refused update (`code` < 0), naming the value."""
        if code == events_kernel.BAD_TIME:
            last = float(self.state[events_kernel.S_LAST_TIME])
            raise BodyError(f"GroundTruthEvents.update: time must increase, got {t} after {last}")
        for name, value in forces.items():
            if not (math.isfinite(value) and value >= 0.0):
                raise BodyError(
                    f"GroundTruthEvents.update: {name} must be a force >= 0 N, got {value}"
                )
        raise BodyError(f"GroundTruthEvents.update: refused ({code}) at t = {t} s")


# events_kernel numbers events and phases as gait_phase.events does, and sets the phase an
# event opens to the event's own number
_K = events_kernel
if (  # pragma: no cover - a renumbering
    [int(e) for e in Event] != [_K.NONE, _K.HS, _K.FF, _K.MS, _K.HO, _K.TO]
    or [int(p) for p in Phase]
    != [_K.UNKNOWN, _K.LOADING, _K.MID_STANCE, _K.TERMINAL_STANCE, _K.PUSH_OFF, _K.SWING]
    or any(int(PHASE_AFTER[e]) != int(e) for e in PHASE_AFTER)
):
    raise BodyError("events_kernel: its event and phase numbers differ from gait_phase.events")
