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

Pure: forces in [N], time in [s], one `update` per tick, no clock of its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from exo_pantoe_control.gait_phase.events import PHASE_AFTER, Event, Phase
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
    """Causal HS / FF / MS / HO / TO marker of one foot (see the module docstring)."""

    def __init__(self, body_weight: float, thresholds: EventThresholds | None = None) -> None:
        if not (math.isfinite(body_weight) and body_weight > 0.0):
            raise BodyError(f"body_weight must be > 0 N, got {body_weight}")
        self._t = thresholds or EventThresholds()
        self._bw = body_weight
        self._on_n, self._off_n = self._t.on, self._t.off  # read every tick
        # the answer of a tick without an event, per phase (Marked is frozen: shared)
        self._none = {phase: Marked(Event.NONE, phase, math.nan) for phase in Phase}
        self.phase = Phase.UNKNOWN
        self._loaded = False
        self._heel = False
        self._forefoot = False
        self._unloaded_since = 0.0  # the start of the current unloaded spell [s]
        self._last_time = -math.inf
        self._reset_valley()

    def _reset_valley(self) -> None:
        self._peak = 0.0
        self._valley = math.inf
        self._valley_time = math.nan

    def update(self, t: float, heel: float, forefoot: float, total: float) -> Marked:
        """One tick: the heel and forefoot regions' and the whole foot's normal force [N]."""
        if not t > self._last_time:
            raise BodyError(
                f"GroundTruthEvents.update: time must increase, got {t} after {self._last_time}"
            )
        # each force finite and >= 0 (a NaN fails every comparison); the message names it
        if not (0.0 <= heel < math.inf and 0.0 <= forefoot < math.inf and 0.0 <= total < math.inf):
            for name, value in (("heel", heel), ("forefoot", forefoot), ("total", total)):
                if not (math.isfinite(value) and value >= 0.0):
                    raise BodyError(
                        f"GroundTruthEvents.update: {name} must be a force >= 0 N, got {value}"
                    )
        self._last_time = t
        was_loaded = self._loaded
        # hysteresis: a region switches on above `on` and off below `off`
        on, off = self._on_n, self._off_n
        self._loaded = total > off if was_loaded else total > on
        self._heel = heel > off if self._heel else heel > on
        self._forefoot = forefoot > off if self._forefoot else forefoot > on
        if was_loaded and not self._loaded:
            self._unloaded_since = t
        event = self._next_event(t, was_loaded, total / self._bw)
        if event is Event.NONE:
            return self._none[self.phase]
        self.phase = PHASE_AFTER[event]
        when = self._valley_time if event is Event.MS else t
        if event is Event.MS or event is Event.HS:
            self._reset_valley()
        return Marked(event, self.phase, when)

    def _next_event(self, t: float, was_loaded: bool, load_bw: float) -> Event:
        phase = self.phase
        rising = self._loaded and not was_loaded
        if rising and (phase is Phase.UNKNOWN or t - self._unloaded_since >= self._t.min_swing):
            return Event.HS  # also ends a stance that lost contact for a whole swing
        if phase is Phase.PUSH_OFF and not self._loaded:
            return Event.TO
        if phase in (Phase.UNKNOWN, Phase.SWING) or not self._loaded:
            # Unloaded in an earlier stance phase: a bounce, not a toe-off; if it lasts a
            # swing, the next contact is a heel strike (above) and the skipped events stay
            # missing in that stride, as the contact produced them.
            return Event.NONE
        if phase is Phase.LOADING:
            return Event.FF if self._forefoot and self._heel else Event.NONE
        if phase is Phase.MID_STANCE:
            return self._mid_stance(t, load_bw)
        if phase is Phase.TERMINAL_STANCE and not self._heel:
            return Event.HO
        return Event.NONE

    def _mid_stance(self, t: float, load_bw: float) -> Event:
        if load_bw > self._peak and math.isinf(self._valley):
            self._peak = load_bw
        elif load_bw < self._peak - self._t.valley_depth or not math.isinf(self._valley):
            if load_bw < self._valley:
                self._valley, self._valley_time = load_bw, t
            elif load_bw > self._valley + self._t.valley_rise:
                return Event.MS
        if not self._heel:
            # The heel left before the valley was confirmed: the valley so far is the best
            # estimate (the load's minimum since the first peak, or now if it never fell);
            # HO follows on the next tick.
            if math.isnan(self._valley_time):
                self._valley_time = t
            return Event.MS
        return Event.NONE
