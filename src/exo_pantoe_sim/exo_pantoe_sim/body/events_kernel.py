"""The ground-truth event marker's per-tick update, compiled (numba): `GroundTruthEvents`'s
state machine (events.py, whose docstring has the model and the thresholds' meaning).

One implementation: `GroundTruthEvents` validates its thresholds, keeps its state in one array
(`state`, the S_ columns) and calls `update`; the dynamic wearer calls `update_sensed` on the
contact sensors' array itself each tick (issue 14, "Determinism and speed": the CPython
marker was a tenth of a tick's cost). Event and phase are the IntEnum values of
gait_phase.events; each event opens the phase of the same number (events.py checks it).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

Array = npt.NDArray[np.float64]

# gait_phase.events: Event and Phase values
NONE, HS, FF, MS, HO, TO = range(6)
UNKNOWN, LOADING, MID_STANCE, TERMINAL_STANCE, PUSH_OFF, SWING = range(6)
# `update`'s refusals (the marker's state is left as it was)
BAD_TIME, BAD_FORCE = -1, -2

# columns of the state array
(
    S_PHASE,
    S_LOADED,
    S_HEEL,
    S_FOREFOOT,
    S_UNLOADED_SINCE,  # the start of the current unloaded spell [s]
    S_LAST_TIME,
    S_PEAK,  # [BW]
    S_VALLEY,  # [BW]
    S_VALLEY_TIME,
    S_EVENT_TIME,  # the last update's event's true time [s] (NaN: no event)
) = range(10)
N_STATE = 10
# columns of the parameter array
P_ON, P_OFF, P_MIN_SWING, P_VALLEY_RISE, P_VALLEY_DEPTH, P_BODY_WEIGHT = range(6)
N_PARAMS = 6


def initial_state() -> Array:
    """The state before the first update: phase unknown, nothing loaded, no valley."""
    s = np.zeros(N_STATE)
    s[S_LAST_TIME] = -math.inf
    s[S_VALLEY] = math.inf
    s[S_VALLEY_TIME] = math.nan
    s[S_EVENT_TIME] = math.nan
    return s


_F = "float64[::1]"
_UPDATE = f"int64({_F}, {_F}, float64, float64, float64, float64)"
_UPDATE_SENSED = f"int64({_F}, {_F}, float64, {_F}, int64, int64, int64, int64)"


@njit(cache=True)
def _next_event(  # noqa: PLR0917
    state: Array,
    p: Array,
    t: float,
    was_loaded: bool,
    loaded: bool,
    heel_on: bool,
    forefoot_on: bool,
    load_bw: float,
) -> int:
    phase = state[S_PHASE]
    rising = loaded and not was_loaded
    if rising and (phase == UNKNOWN or t - state[S_UNLOADED_SINCE] >= p[P_MIN_SWING]):
        return HS  # also ends a stance that lost contact for a whole swing
    if phase == PUSH_OFF and not loaded:
        return TO
    if phase == UNKNOWN or phase == SWING or not loaded:  # noqa: PLR1714, SIM109 (float phase)
        # Unloaded in an earlier stance phase: a bounce, not a toe-off; if it lasts a swing,
        # the next contact is a heel strike (above) and the skipped events stay missing in
        # that stride, as the contact produced them.
        return NONE
    if phase == LOADING:
        return FF if forefoot_on and heel_on else NONE
    if phase == MID_STANCE:
        return _mid_stance(state, p, t, heel_on, load_bw)
    if phase == TERMINAL_STANCE and not heel_on:
        return HO
    return NONE


@njit(cache=True)
def _mid_stance(state: Array, p: Array, t: float, heel_on: bool, load_bw: float) -> int:
    if load_bw > state[S_PEAK] and math.isinf(state[S_VALLEY]):
        state[S_PEAK] = load_bw
    elif load_bw < state[S_PEAK] - p[P_VALLEY_DEPTH] or not math.isinf(state[S_VALLEY]):
        if load_bw < state[S_VALLEY]:
            state[S_VALLEY] = load_bw
            state[S_VALLEY_TIME] = t
        elif load_bw > state[S_VALLEY] + p[P_VALLEY_RISE]:
            return MS
    if not heel_on:
        # The heel left before the valley was confirmed: the valley so far is the best
        # estimate (the load's minimum since the first peak, or now if it never fell); HO
        # follows on the next tick.
        if math.isnan(state[S_VALLEY_TIME]):
            state[S_VALLEY_TIME] = t
        return MS
    return NONE


@njit(_UPDATE, cache=True)
def update(  # noqa: PLR0917
    state: Array, p: Array, t: float, heel: float, forefoot: float, total: float
) -> int:
    """One tick: the heel and forefoot regions' and the whole foot's normal force [N]. Returns
    the event (NONE if nothing happened; its true time in state[S_EVENT_TIME]), or BAD_TIME /
    BAD_FORCE without a change if t does not increase or a force is not finite and >= 0."""
    if not t > state[S_LAST_TIME]:
        return BAD_TIME
    # a NaN fails every comparison
    if not (0.0 <= heel < math.inf and 0.0 <= forefoot < math.inf and 0.0 <= total < math.inf):
        return BAD_FORCE
    state[S_LAST_TIME] = t
    was_loaded = state[S_LOADED] != 0.0
    # hysteresis: a region switches on above `on` and off below `off`
    on = p[P_ON]
    off = p[P_OFF]
    loaded = total > off if was_loaded else total > on
    heel_on = heel > off if state[S_HEEL] != 0.0 else heel > on
    forefoot_on = forefoot > off if state[S_FOREFOOT] != 0.0 else forefoot > on
    state[S_LOADED] = 1.0 if loaded else 0.0
    state[S_HEEL] = 1.0 if heel_on else 0.0
    state[S_FOREFOOT] = 1.0 if forefoot_on else 0.0
    if was_loaded and not loaded:
        state[S_UNLOADED_SINCE] = t
    event = _next_event(
        state, p, t, was_loaded, loaded, heel_on, forefoot_on, total / p[P_BODY_WEIGHT]
    )
    if event == NONE:
        state[S_EVENT_TIME] = math.nan
        return NONE
    state[S_PHASE] = event  # the phase it opens has its number
    state[S_EVENT_TIME] = state[S_VALLEY_TIME] if event == MS else t
    if event == MS or event == HS:  # noqa: PLR1714, SIM109 (as the branches above)
        state[S_PEAK] = 0.0
        state[S_VALLEY] = math.inf
        state[S_VALLEY_TIME] = math.nan
    return event


@njit(_UPDATE_SENSED, cache=True)
def update_sensed(  # noqa: PLR0917
    state: Array, p: Array, t: float, sens: Array, heel: int, forefoot: int, sole0: int, sole1: int
) -> int:
    """`update` on a sensordata array: the regions' touch sensors `heel` and `forefoot`, the
    foot's load the sum of its soles' `sole0` + `sole1`, each clipped at 0 (a touch sensor
    reads no pull; max(x, 0.0) as CPython evaluates it)."""
    h = sens[heel]
    f = sens[forefoot]
    s = sens[sole0] + sens[sole1]
    return update(
        state,
        p,
        t,
        0.0 if h < 0.0 else h,
        0.0 if f < 0.0 else f,
        0.0 if s < 0.0 else s,
    )
