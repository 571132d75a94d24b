"""Contact phases of one step and their constraint sets xi(q) (stance leg 0, swing leg 1).

Sequence (segmented foot): heel strike -> rotation about the heel -> foot strike -> foot flat
-> heel-off: rotation about the toe joint -> rotation about the toe tip -> next heel strike.
The rigid foot skips the toe-joint phase (its toe is locked to the foot); the point foot has a
single pivot phase. The swing foot and toe are always held straight (locked perpendicular to the
swing leg, toe in line with the foot), as the paper prescribes.
"""

from __future__ import annotations

from enum import StrEnum

from .dynamics import Constraint
from .kinematics import Point
from .params import FootKind


class Phase(StrEnum):
    PIVOT = "pivot"  # point foot: stance leg rotates about its foot
    HEEL = "heel"  # stance foot rotates about its heel (between heel strike and foot strike)
    FLAT = "flat"  # stance foot flat on the ground
    TOE_JOINT = "toe_joint"  # push-off, foot rotates about the toe joint, toe flat
    TOE_TIP = "toe_tip"  # push-off, foot and toe rotate about the toe tip


RUNNING = "running"
CONTACT_LOSS = "contact_loss"

SWING_LOCKS = (Constraint("lock_foot", 1), Constraint("lock_toe", 1))


def _xy(point: Point) -> tuple[Constraint, Constraint]:
    return Constraint("x", 0, point), Constraint("y", 0, point)


def stance_constraints(
    foot: FootKind, phase: Phase, lock_ankle_in_heel_phase: bool = True
) -> tuple[Constraint, ...]:
    """xi(q) of a phase: stance contacts, stance toe lock where the foot is rigid, swing locks.

    With lock_ankle_in_heel_phase the stance ankle stays locked from heel strike until foot
    strike (the foot rolls on its heel with the leg); otherwise its spring acts from heel strike.
    """
    lock_toe = (Constraint("lock_toe", 0),)
    lock_ankle: tuple[Constraint, ...] = (
        (Constraint("lock_foot", 0),) if lock_ankle_in_heel_phase else ()
    )
    heel, joint, tip = Point.HEEL, Point.TOE_JOINT, Point.TOE_TIP
    table: dict[tuple[str, Phase], tuple[Constraint, ...]] = {
        ("point", Phase.PIVOT): (*_xy(Point.ANKLE), Constraint("lock_foot", 0), *lock_toe),
        ("rigid", Phase.HEEL): (*_xy(heel), *lock_ankle, *lock_toe),
        ("rigid", Phase.FLAT): (*_xy(heel), Constraint("y", 0, tip), *lock_toe),
        ("rigid", Phase.TOE_TIP): (*_xy(tip), *lock_toe),
        ("segmented", Phase.HEEL): (*_xy(heel), *lock_ankle, *lock_toe),
        ("segmented", Phase.FLAT): (*_xy(heel), Constraint("y", 0, joint), Constraint("y", 0, tip)),
        ("segmented", Phase.TOE_JOINT): (*_xy(joint), Constraint("y", 0, tip)),
        ("segmented", Phase.TOE_TIP): _xy(tip),
    }
    try:
        return table[(foot, phase)] + SWING_LOCKS
    except KeyError as exc:
        raise ValueError(f"phase {phase} does not exist for the {foot} foot") from exc


def first_phase(foot: FootKind) -> Phase:
    """Phase just after heel strike."""
    return Phase.PIVOT if foot == "point" else Phase.HEEL


# When the normal force at (phase, point) would become tensile: the next phase, or a failure.
RELEASE: dict[tuple[str, Phase, Point], Phase | str] = {
    ("point", Phase.PIVOT, Point.ANKLE): RUNNING,
    ("rigid", Phase.HEEL, Point.HEEL): RUNNING,
    ("rigid", Phase.FLAT, Point.HEEL): Phase.TOE_TIP,
    ("rigid", Phase.FLAT, Point.TOE_TIP): Phase.HEEL,  # the foot rocks back
    ("rigid", Phase.TOE_TIP, Point.TOE_TIP): RUNNING,
    ("segmented", Phase.HEEL, Point.HEEL): RUNNING,
    ("segmented", Phase.FLAT, Point.HEEL): Phase.TOE_JOINT,
    ("segmented", Phase.FLAT, Point.TOE_JOINT): Phase.HEEL,  # the foot rocks back
    ("segmented", Phase.FLAT, Point.TOE_TIP): CONTACT_LOSS,
    ("segmented", Phase.TOE_JOINT, Point.TOE_JOINT): Phase.TOE_TIP,
    ("segmented", Phase.TOE_JOINT, Point.TOE_TIP): CONTACT_LOSS,
    ("segmented", Phase.TOE_TIP, Point.TOE_TIP): RUNNING,
}


def release(foot: FootKind, phase: Phase, point: Point) -> Phase | str:
    return RELEASE[(foot, phase, point)]
