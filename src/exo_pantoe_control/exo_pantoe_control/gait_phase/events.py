"""Gait events and phases (the paper's Section II.A, DESIGN.md), as plain integers.

The values equal the constants of `exo_pantoe_msgs/GaitPhase` (a test checks it), so pure code
(simulator, detector, controllers) uses these without importing any ROS message module.
"""

from __future__ import annotations

from enum import IntEnum


class Phase(IntEnum):
    UNKNOWN = 0
    LOADING = 1  # HS -> FF
    MID_STANCE = 2  # FF -> MS
    TERMINAL_STANCE = 3  # MS -> HO
    PUSH_OFF = 4  # HO -> TO
    SWING = 5  # TO -> HS


class Event(IntEnum):
    NONE = 0
    HS = 1  # heel strike: heel load rises
    FF = 2  # foot flat: forefoot loaded while the heel is
    MS = 3  # mid-stance: valley of vertical load between its two peaks
    HO = 4  # heel off: heel unloads
    TO = 5  # toe off: toe unloads


# The phase each event opens.
PHASE_AFTER: dict[Event, Phase] = {
    Event.HS: Phase.LOADING,
    Event.FF: Phase.MID_STANCE,
    Event.MS: Phase.TERMINAL_STANCE,
    Event.HO: Phase.PUSH_OFF,
    Event.TO: Phase.SWING,
}

# The event that closes each phase (the next expected event).
NEXT_EVENT: dict[Phase, Event] = {
    Phase.LOADING: Event.FF,
    Phase.MID_STANCE: Event.MS,
    Phase.TERMINAL_STANCE: Event.HO,
    Phase.PUSH_OFF: Event.TO,
    Phase.SWING: Event.HS,
}

STANCE_PHASES: frozenset[Phase] = frozenset(
    {Phase.LOADING, Phase.MID_STANCE, Phase.TERMINAL_STANCE, Phase.PUSH_OFF}
)
