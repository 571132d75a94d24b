"""The body tick's own arithmetic around mj_step, compiled (numba): `BodySim.tick`'s controls
and run checks.

One implementation: `BodySim` (sim.py, whose docstring has the model) keeps the views into
MuJoCo's arrays and its parameters and calls `controls` before a tick's substeps and `checks`
after them. In CPython these were a few dozen numpy element reads and writes per tick, which
cost more than the arithmetic and slowed the mj_step after them (issue 14, "Determinism and
speed"; bench/dynamic_wearer.py).

Floating point: numba without fastmath keeps IEEE semantics; each expression is the one the
CPython version evaluated, in the same order, so a walk gives the same bits.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numba import njit

Array = npt.NDArray[np.float64]

# One explicit signature each, compiled (or loaded from the cache) at import (see sea_kernel)
_F, _F2 = "float64[::1]", "float64[:, ::1]"
_CONTROLS = (
    f"void({_F}, {_F2}, int64, float64, boolean, float64, float64, int64, int64, {_F}, {_F}, "
    f"int64, int64, {_F}, {_F})"
)
_CHECKS = (
    f"boolean({_F}, {_F}, {_F}, int32[:], boolean, int64, int64, int64, int64, int64, int64, "
    "float64, float64, boolean, int64, float64)"
)


_STORE_SHARE = f"void({_F}, {_F}, int64, int64, int64, int64)"


@njit(_STORE_SHARE, cache=True)
def store_share(  # noqa: PLR0917
    sens: Array, userdata: Array, r0: int, r1: int, l0: int, l1: int
) -> None:
    """userdata[0] = the right leg's share of the vertical GRF (its sole sensors r0 + r1
    against the left's l0 + l1 in sensordata), -1 if no foot carries 1 N."""
    fr = sens[r0] + sens[r1]
    fl = sens[l0] + sens[l1]
    total = fr + fl
    userdata[0] = fr / total if total > 1.0 else -1.0


# positional: a compiled function takes no keyword-only parameters
@njit(_CONTROLS, cache=True)
def controls(  # noqa: PLR0917
    ctrl: Array,
    table: Array,
    row: int,
    guide_x: float,
    balance: bool,
    kt: float,
    bt: float,
    gx: int,
    hip_l: int,
    qpos: Array,
    qvel: Array,
    pitch_adr: int,
    pitch_dof: int,
    pitch_ref: Array,
    userdata: Array,
) -> None:
    """ctrl = the table's row `row`, the guide's x actuator plus `guide_x` (its moving target's
    share); with `balance`, the stance hips' trunk-balance torque (sim.py's trunk balance):
    tau = -(kt (pitch - pitch_ref[row]) + bt pitch rate), split between the right hip
    (ctrl[0]) and the left (ctrl[hip_l]) by userdata[0], the right leg's share of last tick's
    vertical GRF (< 0: no foot loaded, no torque)."""
    for j in range(ctrl.shape[0]):
        ctrl[j] = table[row, j]
    ctrl[gx] = ctrl[gx] + guide_x
    if not balance:
        return
    share = userdata[0]
    if share < 0.0:
        return
    err = qpos[pitch_adr] - pitch_ref[row]
    tau = -(kt * err + bt * qvel[pitch_dof])
    ctrl[0] = ctrl[0] + tau * share
    ctrl[hip_l] = ctrl[hip_l] + tau * (1.0 - share)


@njit(_CHECKS, cache=True)
def checks(  # noqa: PLR0917
    qpos: Array,
    sens: Array,
    userdata: Array,
    warnings: npt.NDArray[np.int32],
    balance: bool,
    grf_r0: int,
    grf_r1: int,
    grf_l0: int,
    grf_l1: int,
    z_adr: int,
    pitch_adr: int,
    pelvis_low: float,
    pitch_limit: float,
    guide_limit: bool,
    gx: int,
    guide_limit_sq: float,
) -> bool:
    """After a tick: with `balance`, userdata[0] = the right leg's share of the vertical
    GRF in sensordata (-1 if no foot carries 1 N), the balance's input at the next tick. True
    if a run check trips: the pelvis below `pelvis_low` or NaN, the trunk pitch beyond
    +-pitch_limit, a MuJoCo warning counted, or (guide_limit) the guide's x-z force beyond
    sqrt(guide_limit_sq); BodySim names which."""
    if balance:
        store_share(sens, userdata, grf_r0, grf_r1, grf_l0, grf_l1)
    z = qpos[z_adr]
    pitch = qpos[pitch_adr]
    if not z >= pelvis_low or not -pitch_limit <= pitch <= pitch_limit:
        return True
    for n in warnings:
        if n != 0:
            return True
    if guide_limit:
        fx = sens[gx]
        fz = sens[gx + 1]
        if fx * fx + fz * fz > guide_limit_sq:
            return True
    return False
