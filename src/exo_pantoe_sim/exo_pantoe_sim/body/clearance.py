"""Minimum toe clearance of a walk's swings (the gait measure MTC), from its trace.

Why: the body's trips are swing-foot clearance failures (docs/wearer.md: the shipped gait
clears the ground by 2.2 mm at the toe, and with the toe welded the plate scuffs and the walk
ends), so a gait meant for every foot case needs its clearance measured, also for the toe it
was not found with. Per swing of a leg (the leg unloaded for at least validation.MIN_SWING)
the foot's toe height is the lowest point of its forefoot (the rearfoot's contact spheres from
the toe joint on, and the toe segment's), from the body model's forward kinematics of the
recorded pose; the minimum toe clearance is its minimum over the middle of the swing
(SWING_WINDOW of the spell, leaving out lift-off and landing, where the toe is near the ground
by design). `welded_toe=True` evaluates the same joint paths with that leg's toe held at 0 deg,
the clearance a rigid plate would have on them.

Typical human MTC in level walking is 1-2 cm (Winter, "Foot trajectory in human gait", 1992:
12.9 +- 6.2 mm in young adults; low trust here, from a secondary summary).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.mjcf import LEGS, WEARER_JOINTS
from exo_pantoe_sim.body.params import BodyParams
from exo_pantoe_sim.body.reference import _FootKinematics
from exo_pantoe_sim.body.validation import heel_strikes, toe_off

Array = npt.NDArray[np.float64]
SWING_WINDOW = (0.2, 0.8)  # fraction of each swing searched for the minimum


class ToeHeight(_FootKinematics):
    """Forward kinematics of the body model: the forefoot's lowest point for recorded poses."""

    def __init__(self, params: BodyParams) -> None:
        super().__init__(params)
        m, mj = self.m, self.mj
        # the forefoot: the rearfoot's sphere at the toe joint and the toe segment's spheres
        self.front: dict[str, Array] = {}
        for k, leg in enumerate(LEGS):
            toe = mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, f"toe_{leg}")
            on_toe = [i for i in self.geoms[k] if m.geom_bodyid[i] == toe]
            self.front[leg] = np.array([self.ends[k][1], *on_toe])
        self.radius = {leg: m.geom_size[self.front[leg], 0] for leg in LEGS}

    def toe_heights(
        self, trace: Any, rows: npt.NDArray[np.int64], leg: str, welded_toe: bool
    ) -> Array:
        """Forefoot lowest point above the ground [m] at trace rows `rows`."""
        d = self.d
        out = np.empty(rows.size)
        front, radius = self.front[leg], self.radius[leg]
        for k, r in enumerate(rows.tolist()):
            q = trace.q[r]
            if welded_toe:
                q = q.copy()
                q[WEARER_JOINTS.index(f"toe_{leg}")] = 0.0
            self.pose(q, trace.root_q[r])
            out[k] = float(np.min(d.geom_xpos[front, 2] - radius))
        return out


def swings(grf: Array, tick: float) -> list[tuple[int, int]]:
    """(first, last + 1) trace rows of each swing: the unloaded spell that each of the check's
    heel strikes (validation.heel_strikes: at least MIN_SWING unloaded) ends."""
    return [(toe_off(grf, 0, int(r)), int(r)) for r in heel_strikes(grf, tick)]


def minimum_toe_clearance(
    params: BodyParams, trace: Any, leg: str = "r", welded_toe: bool = False
) -> Array:
    """The minimum toe clearance [m] of each swing of `leg` in `trace` (body/sim.walk's Trace),
    in walking order; negative = the forefoot's lowest point below the ground."""
    if leg not in LEGS:
        raise BodyError(f"toe clearance: leg {leg!r} is not one of {', '.join(LEGS)}")
    tick = float(params["tick"])
    fk = ToeHeight(params)
    out = []
    for a, b in swings(trace.grf[:, LEGS.index(leg)], tick):
        lo = a + int(SWING_WINDOW[0] * (b - a))
        hi = a + int(SWING_WINDOW[1] * (b - a))
        out.append(float(fk.toe_heights(trace, np.arange(lo, hi), leg, welded_toe).min()))
    return np.array(out)
