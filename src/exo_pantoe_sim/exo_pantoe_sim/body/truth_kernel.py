"""The dynamic wearer's ground truth and a foot's contact forces, compiled (numba).

One implementation each: `FootForceSensors.read` (foot_forces.py, whose docstring has the
regions and the centre of pressure's model) calls `foot_forces`; `DynamicWearer.ground_truth`
calls `fill`, which uses `foot_forces` for the exo foot. In CPython the ground truth was a
list of 60-odd floats picked from MuJoCo's arrays, a fifth of a tick's cost (issue 14,
"Determinism and speed"; bench/dynamic_wearer.py).

Floating point: numba without fastmath keeps IEEE semantics; each expression is the one the
CPython version evaluated, in the same order, so the values are the same bits.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

Array = npt.NDArray[np.float64]
Index = npt.NDArray[np.int64]

# `foot_forces`'s `index`: the columns of sensordata it reads, in this order
FOOT_COLUMNS = (
    "heel_fx",
    "heel_fz",
    "forefoot_fx",
    "forefoot_fz",
    "rear_fx",
    "rear_fz",
    "rear_ty",
    "rear_px",
    "rear_pz",
    "toe_fx",
    "toe_fz",
    "toe_ty",
    "toe_px",
    "toe_pz",
)
# the energy book's accumulator rows (energy_kernel.STEP, .WORK)
_STEP, _WORK = 0, 2

_F, _F2, _I = "float64[::1]", "float64[:, ::1]", "int64[::1]"
_FOOT = "UniTuple(float64, 10)(" + f"{_F}, {_I}, {_F2}, {_F2}, int64, float64)"
_FILL = (
    f"int64({_F}, {_F}, {_I}, int64, int64, float64, float64, {_F2}, {_F}, {_F}, {_F}, {_F}, "
    f"{_I}, {_I}, {_I}, {_I}, {_I}, {_F}, int64, float64, int64, int64, int64, int64, {_I}, "
    f"{_F2}, {_F2}, "
    f"int64, float64, {_F}, boolean, float64, {_F2})"
)


@njit(_FOOT, cache=True)
def foot_forces(  # noqa: PLR0917
    sens: Array, index: Index, xpos: Array, xmat: Array, rear: int, heel_offset: float
) -> tuple[float, ...]:
    """One foot's forces from its contact sensors (sensordata columns `index`, FOOT_COLUMNS'
    order) and its rearfoot's pose (body `rear` of xpos, xmat): (centre of pressure from the
    heel end [m], normal heel, forefoot, toe [N], tangential heel, forefoot, toe [N],
    vertical, horizontal [N], centre of pressure's world x [m]); the centres of pressure NaN
    when the foot carries 1e-9 N or less. The regions' sensors give the foot's force on the
    world: negated."""
    hx = sens[index[0]]
    hz = sens[index[1]]
    fx = sens[index[2]]
    fz = sens[index[3]]
    rx = sens[index[4]]
    rz = sens[index[5]]
    rty = sens[index[6]]
    rpx = sens[index[7]]
    rpz = sens[index[8]]
    tx = sens[index[9]]
    tz = sens[index[10]]
    tty = sens[index[11]]
    tpx = sens[index[12]]
    tpz = sens[index[13]]
    vertical = rz + tz
    if vertical <= 1e-9:
        return (math.nan, -hz, -fz, tz, -hx, -fx, tx, vertical, rx + tx, math.nan)
    # moment balance about the floor point (c, 0): c Fz = sum p_x Fz - tau_y - p_z Fx
    moment = rpx * rz - rty - rpz * rx + tpx * tz - tty - tpz * tx
    cop_x = moment / vertical
    s = (cop_x - xpos[rear, 0]) * xmat[rear, 0] - xpos[rear, 2] * xmat[rear, 6] + heel_offset
    return (s, -hz, -fz, tz, -hx, -fx, tx, vertical, rx + tx, cop_x)


@njit(cache=True)
def _pick(values: Array, at: int) -> float:
    """values[at], or 0.0 for at < 0 (what a welded toe reads)."""
    return 0.0 if at < 0 else values[at]


@njit(_FILL, cache=True)
def fill(  # noqa: PLR0917
    out: Array,
    built: Array,
    order: Index,
    k: int,
    n: int,
    speed: float,
    stride_time: float,
    intended: Array,
    demand: Array,
    qpos: Array,
    qvel: Array,
    sens: Array,
    q_at: Index,
    qd_at: Index,
    tau_at: Index,
    body: Index,
    root: Index,
    torques: Array,
    ankle_k: int,
    toe_device: float,
    ankle: int,
    toe: int,
    sole0: int,
    sole1: int,
    foot_index: Index,
    xpos: Array,
    xmat: Array,
    rear: int,
    heel_offset: float,
    energy: Array,
    booked: bool,
    energy0: float,
    acc: Array,
) -> int:
    """out = the ground truth's floats in GroundTruth's field order (`order`: the build
    order's index per field, dynamic_wearer._field_order), from phase index k of n; the
    joints' angle, velocity and wearer torque at columns q_at, qd_at, tau_at of qpos, qvel,
    sens (WEARER_JOINTS order; -1: a welded toe, 0.0); `ankle`, `toe` their positions there
    and `body` the other joints'; the pelvis at qpos[root]; the coupled ankle's torque
    torques[ankle_k], the toe's `toe_device`; the exo foot's forces (`foot_forces`); the
    energy change since the book's first step (0 before: `booked` False) and its settled
    works (acc's WORK - STEP rows). `built` is the scratch in build order. Returns the number
    of NaN values."""
    nj = q_at.shape[0]
    built[0] = 100.0 * k / n
    built[1] = speed
    built[2] = stride_time
    built[3] = intended[k, 0]
    built[4] = intended[k, 1]
    built[5] = _pick(qpos, q_at[ankle])
    built[6] = _pick(qpos, q_at[toe])
    built[7] = torques[ankle_k]
    built[8] = toe_device
    built[9] = _pick(sens, tau_at[ankle])
    built[10] = _pick(sens, tau_at[toe])
    built[11] = demand[k]
    built[12] = sens[sole0] + sens[sole1]
    cop, n0, n1, n2, t0, t1, t2, _, _, _ = foot_forces(
        sens, foot_index, xpos, xmat, rear, heel_offset
    )
    built[13] = n0
    built[14] = n1
    built[15] = n2
    built[16] = t0
    built[17] = t1
    built[18] = t2
    built[19] = (energy[0] + energy[1]) - energy0 if booked else 0.0
    built[20] = 0.0  # work_exo_toe when a welded toe has no wearer actuator (else unused)
    i = 21
    for r in range(root.shape[0]):
        built[i] = qpos[root[r]]
        i += 1
    for b in range(body.shape[0]):
        built[i] = _pick(qpos, q_at[body[b]])
        i += 1
    for b in range(body.shape[0]):
        built[i] = _pick(sens, tau_at[body[b]])
        i += 1
    for j in range(nj):
        built[i] = _pick(sens, tau_at[j]) * _pick(qvel, qd_at[j])
        i += 1
    for t in range(acc.shape[1]):
        built[i] = acc[_WORK, t] - acc[_STEP, t]
        i += 1
    built[i] = cop
    nans = 0
    for f in range(order.shape[0]):
        x = built[order[f]]
        out[f] = x
        if math.isnan(x):
            nans += 1
    return nans
