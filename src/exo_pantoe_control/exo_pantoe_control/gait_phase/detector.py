"""The gait-phase detector: a pure state machine over HS -> FF -> MS -> HO -> TO -> HS.

    UNKNOWN --(clean unloaded >= min swing, then load rises)--> LOADING
    LOADING -FF-> MID_STANCE -MS-> TERMINAL_STANCE -HO-> PUSH_OFF -TO-> SWING -HS-> LOADING
    any --(NaN / out of range / stuck / time not advancing / no event for too long)--> UNKNOWN

Time and samples are inputs: `update()` never reads a clock, so live, lockstep and offline runs
over the same samples give the same events. Each event carries two times: `time`, the instant
it is attributed to (the first sample of the threshold crossing, or the valley of the load for
MS, back-dated by the filter delay) and `detected_time`, the sample at which it was recognised
(what a controller sees). See docs/gait_phase.md.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

from .events import PHASE_AFTER, Event, Phase
from .features import Comparator, LowPass, RateEstimator, StuckWatch
from .params import DetectorParams

NAN = math.nan


@dataclass(frozen=True, slots=True)
class DetectorInput:
    """One paired sample (foot sensors + joint angles of the same HAL tick); NaN = absent."""

    time: float  # HAL clock [s]
    tick: int = 0
    heel: float = NAN  # [N]
    forefoot: float = NAN  # [N]
    toe: float = NAN  # [N]
    vertical_load: float = NAN  # [N]
    ankle_angle: float = NAN  # [rad], + = plantarflexion
    toe_angle: float = NAN  # [rad], + = toe dorsiflexion (not used by the events yet)


@dataclass(frozen=True, slots=True)
class DetectedEvent:
    event: Event
    time: float  # attributed time [s]
    detected_time: float  # time of the sample that recognised it [s]
    stride: int  # stride count after the event
    fallback: str = ""  # non-empty when a fallback rule produced it


@dataclass(frozen=True, slots=True)
class DetectorOutput:
    time: float
    tick: int
    phase: Phase
    last_event: Event
    events: tuple[DetectedEvent, ...]  # recognised at this sample, in order
    stride_count: int
    last_event_time: float  # NaN before the first event
    cycle_percent: float  # NaN when unknown
    reason: str  # why the phase is UNKNOWN, "" otherwise
    changed: bool  # phase, last event or reason differ from the previous output

    @property
    def event_now(self) -> Event:
        return self.events[-1].event if self.events else Event.NONE


@dataclass
class DetectorCounts:
    """What /diagnostics reports."""

    samples: int = 0
    events: dict[str, int] = field(default_factory=lambda: {e.name: 0 for e in Event if e})
    faults: dict[str, int] = field(default_factory=dict)
    fallbacks: dict[str, int] = field(default_factory=dict)
    recoveries: int = 0


# Channels each sensor set needs from the first sample on, and the ones it uses when present.
REQUIRED = {"fsr3": ("heel", "forefoot"), "load_cell": ("vertical_load", "ankle_angle")}
OPTIONAL = {"fsr3": ("toe", "ankle_angle"), "load_cell": ()}
FIELD_NAMES = {
    "heel": "heel_force",
    "forefoot": "forefoot_force",
    "toe": "toe_force",
    "vertical_load": "vertical_load",
    "ankle_angle": "ankle_angle",
}
NO_HS_YET = "no heel strike yet"
FALLBACK_SLACK_PERCENT = 8.0  # wait this much past the normative time before falling back
BASELINE_TAU = 0.05  # [s] averaging of the unloaded (swing) foot load
BASELINE_SETTLE = 0.05  # [s] after TO before the swing load counts as the baseline
BASELINE_LIMIT_BW = 0.03  # the swing baseline is never taken above this [BW]


def fault_kind(reason: str) -> str:
    """A short key for counting faults: "time", "nan:heel_force", "stuck:toe_force", ..."""
    if reason.startswith("time"):
        return "time"
    channel = reason.split(" ", maxsplit=1)[0]
    if "stuck" in reason:
        return f"stuck:{channel}"
    if "NaN" in reason or "inf" in reason:
        return f"nonfinite:{channel}"
    return f"range:{channel}"


class GaitPhaseDetector:
    def __init__(self, params: DetectorParams) -> None:
        self.p = params
        bw = params.body_weight
        c = params.confirm_time
        self._contact = Comparator(params.contact_on_bw * bw, params.contact_off_bw * bw, c)
        self._heel = Comparator(params.heel_on_bw * bw, params.heel_off_bw * bw, c)
        self._forefoot = Comparator(params.forefoot_on_bw * bw, params.forefoot_off_bw * bw, c)
        self._load = LowPass(params.load_filter_hz)
        self._ankle = RateEstimator(params.angle_filter_hz)
        self._channels = REQUIRED[params.sensor_set] + OPTIONAL[params.sensor_set]
        floor = params.contact_off_bw * bw
        self._stuck = {
            ch: StuckWatch(
                params.stuck_time, params.stuck_tolerance, -math.inf if "angle" in ch else floor
            )
            for ch in self._channels
        }
        self._seen: set[str] = set()
        self._baseline = 0.0
        self._t_base = -math.inf
        self.counts = DetectorCounts()
        self._strides: deque[float] = deque(maxlen=params.stride_average_count)
        self._t_prev = NAN
        self.phase = Phase.UNKNOWN
        self.reason = NO_HS_YET
        self.last_event = Event.NONE
        self.last_event_time = NAN
        self.stride_count = 0
        self._t_hs = NAN  # attributed time of the last HS
        self._t_entry = NAN  # attributed time of the event that opened the current phase
        self._t_last_detect = NAN
        self._recover_from: float | None = None  # clean and unloaded since (UNKNOWN only)
        self._heel_seen = False  # the heel sensor loaded during this stance
        self._valley_reset(NAN)
        self._ankle_peak = -math.inf

    # ---- public ------------------------------------------------------------------------
    @property
    def stride_time(self) -> float:
        """Running average of the last strides [s] (the initial guess before any)."""
        if not self._strides:
            return self.p.initial_stride_time
        return sum(self._strides) / len(self._strides)

    def update(self, s: DetectorInput) -> DetectorOutput:
        before = (self.phase, self.last_event, self.reason)
        self.counts.samples += 1
        self._events: list[DetectedEvent] = []
        fault = self._check(s)
        if fault is not None:
            self._fault(fault)
        else:
            load = self._features(s)
            if self.phase is Phase.UNKNOWN:
                self._try_recover(s.time)
            else:
                self._step(s, load)
                self._check_stall(s.time)
        if self.phase is Phase.UNKNOWN:
            cycle = NAN
        else:
            cycle = min(100.0, max(0.0, 100.0 * (s.time - self._t_hs) / self.stride_time))
        return DetectorOutput(
            time=s.time,
            tick=s.tick,
            phase=self.phase,
            last_event=self.last_event,
            events=tuple(self._events),
            stride_count=self.stride_count,
            last_event_time=self.last_event_time,
            cycle_percent=cycle,
            reason=self.reason,
            changed=(self.phase, self.last_event, self.reason) != before,
        )

    # ---- input checks ------------------------------------------------------------------
    def _check(self, s: DetectorInput) -> str | None:
        t = s.time
        if not math.isfinite(t):
            return f"time is {t!r}"
        prev, self._t_prev = self._t_prev, t
        if not math.isnan(prev) and t <= prev:
            return f"time went backwards: {t:.6f} s after {prev:.6f} s"
        bw = self.p.body_weight
        lo, hi = self.p.min_load_bw * bw, self.p.max_load_bw * bw
        for ch in self._channels:
            x = getattr(s, ch)
            name = FIELD_NAMES[ch]
            if math.isnan(x):
                if ch in REQUIRED[self.p.sensor_set] or ch in self._seen:
                    return f"{name} is NaN"
                continue
            self._seen.add(ch)
            if math.isinf(x):
                return f"{name} is {x!r}"
            if "angle" in ch:
                if abs(x) > math.pi:
                    return f"{name} outside [-pi, pi] rad"
            elif not lo <= x <= hi:
                return f"{name} outside [{lo:.0f}, {hi:.0f}] N"
            if self._stuck[ch].update(t, x):
                return f"{name} stuck at {x:g} for {self.p.stuck_time:g} s"
        return None

    def _fault(self, reason: str) -> None:
        if reason != self.reason:
            key = fault_kind(reason)
            self.counts.faults[key] = self.counts.faults.get(key, 0) + 1
        self.phase = Phase.UNKNOWN
        self.reason = reason
        self._recover_from = None
        # A bad sample must not poison the filters: they restart from the next clean one.
        self._load.reset()
        self._ankle.reset()

    # ---- features ----------------------------------------------------------------------
    def _features(self, s: DetectorInput) -> float:
        t = s.time
        if self.p.sensor_set == "fsr3":
            toe = 0.0 if math.isnan(s.toe) else s.toe
            load = s.heel + s.forefoot + toe
            self._heel.update(t, s.heel)
            self._forefoot.update(t, s.forefoot)
        else:
            load = s.vertical_load
        # Contact is judged against the load seen in swing: clipped FSR noise, a residual zero
        # offset or drift would otherwise sit on the (low) toe-off threshold.
        # Only well into swing (the toe-off tail has died away) and only samples below the
        # contact level (the start of the next loading ramp must not lift the baseline).
        quiet = not self._contact.state and load - self._baseline < self._contact.on
        settled = self.phase is Phase.UNKNOWN or (
            self.phase is Phase.SWING and t - self._t_entry > BASELINE_SETTLE
        )
        if quiet and settled:
            a = 1.0 - math.exp(-(t - self._t_base) / BASELINE_TAU) if self._t_base < t else 1.0
            lim = BASELINE_LIMIT_BW * self.p.body_weight
            self._baseline = min(lim, max(-lim, self._baseline + a * (load - self._baseline)))
        self._t_base = t
        self._contact.update(t, load - self._baseline)
        self._load.update(t, load)
        if not math.isnan(s.ankle_angle):
            self._ankle.update(t, s.ankle_angle)
        return load

    # ---- recovery, stall ---------------------------------------------------------------
    def _try_recover(self, t: float) -> None:
        """Back to LOADING at the first clean heel strike after a clean unloaded spell."""
        if not self._contact.state:
            if self._recover_from is None:
                self._recover_from = t
            return
        start = self._recover_from
        if start is None:
            return
        if self._contact.since - start >= self.p.min_swing_time:
            if self.reason != NO_HS_YET:
                self.counts.recoveries += 1
            self.reason = ""
            self.stride_count = 0
            self._t_hs = NAN  # no stride time across the gap
            self._heel_strike(self._contact.since, t, "")
        else:
            self._recover_from = None  # loaded too soon: wait for the next unloaded spell

    def _check_stall(self, t: float) -> None:
        limit = max(self.p.stall_min_time, self.p.stall_strides * self.stride_time)
        if t - self._t_last_detect > limit:
            self.counts.faults["stall"] = self.counts.faults.get("stall", 0) + 1
            self.phase = Phase.UNKNOWN
            self.reason = f"no gait event for {limit:.1f} s"
            self._recover_from = None

    # ---- the state machine -------------------------------------------------------------
    def _cycle(self, t: float) -> float:
        return 100.0 * (t - self._t_hs) / self.stride_time

    def _min_phase(self) -> float:
        return max(self.p.min_phase_time, self.p.min_phase_fraction * self.stride_time)

    def _emit(self, event: Event, stamp: float, t: float, fallback: str) -> None:
        stamp = min(max(stamp, self._t_entry if not math.isnan(self._t_entry) else stamp), t)
        self.phase = PHASE_AFTER[event]
        self.last_event = event
        self.last_event_time = stamp
        self._t_entry = stamp
        self._t_last_detect = t
        self.counts.events[event.name] += 1
        if fallback:
            self.counts.fallbacks[fallback] = self.counts.fallbacks.get(fallback, 0) + 1
        self._events.append(DetectedEvent(event, stamp, t, self.stride_count, fallback))

    def _heel_strike(self, stamp: float, t: float, fallback: str) -> None:
        if not math.isnan(self._t_hs):
            interval = stamp - self._t_hs
            if self.p.min_stride_time <= interval <= self.p.max_stride_time:
                self._strides.append(interval)
        self._t_hs = stamp
        self.stride_count += 1
        self._t_entry = NAN
        self._heel_seen = self._heel.state
        self._valley_reset(stamp)
        self._ankle_peak = -math.inf
        self._emit(Event.HS, stamp, t, fallback)

    def _foot_flat(self, stamp: float, t: float, fallback: str) -> None:
        # The MS valley lies between the loading peak and the push-off peak: track it from FF
        # on, so an impact transient or heel bounce before FF cannot pass for it.
        self._valley_reset(stamp)
        self._emit(Event.FF, stamp, t, fallback)

    def _valley_reset(self, t: float) -> None:
        self._peak = -math.inf
        self._valley = math.inf
        self._valley_t = t
        self._descending = False

    def _step(self, s: DetectorInput, load: float) -> None:
        t = s.time
        since = t - self._t_entry
        fsr = self.p.sensor_set == "fsr3"
        if fsr and self._heel.state:
            self._heel_seen = True
        if self.phase is Phase.SWING:
            min_swing = max(self.p.min_swing_time, self.p.min_swing_fraction * self.stride_time)
            if self._contact.state and since >= min_swing:
                stamp = self._contact.onset if self.p.extrapolate_onset else self._contact.since
                self._heel_strike(max(stamp, self._t_entry), t, "")
            return
        if not self._contact.state:
            if self.phase is Phase.PUSH_OFF:
                self._emit(Event.TO, self._contact.since, t, "")
                return
            # The foot left the ground before the stance events were all seen (a shuffle, a
            # stumble): close the stance once it stays unloaded, so a heel bounce does not.
            if t - self._contact.since >= self.p.min_swing_time:
                fallback = f"to_from_{self.phase.name.lower()}"
                self._emit(Event.TO, self._contact.since, t, fallback)
            return
        self._track_valley(t)
        self._track_ankle(t)
        if since < self._min_phase():
            return
        heel_silent = fsr and not self._heel_seen
        if self.phase is Phase.LOADING:
            if fsr:
                if self._forefoot.state:
                    stamp = (
                        self._forefoot.onset if self.p.extrapolate_onset else self._forefoot.since
                    )
                    self._foot_flat(stamp, t, "" if self._heel_seen else "ff_without_heel")
            elif self._ankle_peak_confirmed():
                # The foot stops rotating at FF and the shank's forward roll turns the ankle
                # from loading-response plantarflexion to dorsiflexion: FF is stamped when the
                # ankle has come back `ff_angle_margin` from that peak (not back-dated: the
                # peak itself comes a little before the foot is flat).
                self._foot_flat(t, t, "")
        elif self.phase is Phase.MID_STANCE:
            if self._descending and self._load.value > self._valley + self._margin():
                self._emit(Event.MS, self._valley_t - self._load.delay, t, "")
            elif self._heel_off(fsr):
                # Heel already off, valley never confirmed: MS at the lowest load seen so far.
                stamp = self._valley_t - self._load.delay if self._descending else t
                self._emit(Event.MS, stamp, t, "ms_at_heel_off")
                self._emit(Event.HO, self._heel_off_time(fsr, t), t, "")
            elif (
                heel_silent
                and self._cycle(t) >= self.p.fallback_ms_percent + FALLBACK_SLACK_PERCENT
            ):
                # No valley at all (a heel sensor that reads nothing takes the heel's share
                # out of the load): keep the phases going at the normative timing.
                stamp = self._t_hs + self.p.fallback_ms_percent / 100.0 * self.stride_time
                self._emit(Event.MS, stamp, t, "ms_from_cycle")
        elif self.phase is Phase.TERMINAL_STANCE:
            if self._heel_off(fsr):
                fallback = "" if (not fsr or self._heel_seen) else "ho_from_load"
                self._emit(Event.HO, self._heel_off_time(fsr, t), t, fallback)
            elif (
                heel_silent
                and self._cycle(t) >= self.p.fallback_ho_percent + FALLBACK_SLACK_PERCENT
            ):
                stamp = self._t_hs + self.p.fallback_ho_percent / 100.0 * self.stride_time
                self._emit(Event.HO, stamp, t, "ho_from_cycle")

    # ---- MS: valley of the vertical load between its two peaks --------------------------
    def _margin(self) -> float:
        return self.p.valley_margin_bw * self.p.body_weight

    def _track_valley(self, t: float) -> None:
        y = self._load.value
        if not self._descending:
            if y > self._peak:
                self._peak = y
            elif y < self._peak - self._margin():
                self._descending = True
        if self._descending and y < self._valley:
            self._valley = y
            self._valley_t = t

    # ---- the ankle angle: FF and HO without a heel sensor -------------------------------
    def _track_ankle(self, t: float) -> None:
        a = self._ankle.value
        if math.isnan(a):
            return
        if self.phase is Phase.LOADING and a > self._ankle_peak:
            self._ankle_peak = a

    def _ankle_peak_confirmed(self) -> bool:
        a = self._ankle.value
        return not math.isnan(a) and a < self._ankle_peak - self.p.ff_angle_margin

    def _heel_off(self, fsr: bool) -> bool:
        if fsr and self._heel_seen:
            return not self._heel.state
        # No heel signal: the heel rises as the load climbs out of the mid-stance valley
        # towards the push-off peak; HO is taken where it has regained `ho_rise_fraction` of
        # the drop from the loading peak to the valley (an estimate, see docs/gait_phase.md).
        if not self._descending:
            return False
        depth = self._peak - self._valley
        return self._load.value >= self._valley + self.p.ho_rise_fraction * depth

    def _heel_off_time(self, fsr: bool, t: float) -> float:
        if fsr and self._heel_seen:
            return self._heel.since
        return t - self._load.delay
