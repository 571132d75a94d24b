"""The energy book's per-substep booking, compiled (numba): `EnergyBook.after_step`'s arithmetic.

One implementation: `EnergyBook` (energy.py, whose docstring has the model) checks the model,
keeps the views into MuJoCo's arrays and calls `book` once per substep; a dozen small numpy
calls cost more than the arithmetic they do (issue 14, "Determinism and speed").

Floating point: numba without fastmath keeps IEEE semantics. The sums are plain left-to-right
loops, where the numpy version's dot products went through BLAS (whose summation order differs
in the last bits): the same on every run of the same machine and wheel, not the same bits as
that version.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

Array = npt.NDArray[np.float64]
Index = npt.NDArray[np.int64]

# rows of the book's accumulator array (`acc`): the last step's works and their positive
# parts, the running sums of both
STEP, STEP_POSITIVE, WORK, POSITIVE = 0, 1, 2, 3


# One explicit signature, compiled (or loaded from the cache) at import (see sea_kernel)
_F, _I = "float64[::1]", "int64[::1]"
_BOOK = (
    f"void(float64[:, ::1], {_F}, {_F}, float64, boolean, {_F}, {_I}, {_F}, boolean, {_F}, "
    f"{_F}, {_F}, {_F}, {_I}, {_I}, int64, {_F}, {_F}, {_F}, int64, int64, int64, "
    "float64[:, ::1])"
)


# positional: a compiled function takes no keyword-only parameters
@njit(_BOOK, cache=True)
def book(  # noqa: PLR0917
    acc: Array,
    v0: Array,
    v1: Array,
    scale: float,
    mid: bool,
    qderiv: Array,
    ddiag: Index,
    damp: Array,
    passive: bool,
    qfrc_act: Array,
    qfrc_passive: Array,
    qfrc_spring: Array,
    qfrc_app: Array,
    dev: Index,
    adof: Index,
    i_act: int,
    qfrc_con: Array,
    efc_force: Array,
    efc_j: Array,
    nl: int,
    nefc: int,
    split_rows: int,
    scratch: Array,
) -> None:
    """Book one substep: acc[STEP] = each term's work over it [J] (EnergyBook.names' order),
    acc[STEP_POSITIVE] its positive part, added to acc[WORK] and acc[POSITIVE].

    v0, v1: velocities at the step's start and end; scale: h / 2 with `mid` (v_mid booking),
    else h (start velocity). qderiv[ddiag]: implicitfast's D diagonal; damp: joint damping,
    booked as `damping` with qfrc_passive - qfrc_spring when `passive`. The device terms are
    qfrc_app at `dev`, the actuators' qfrc_act at `adof` (from row i_act on). Constraint work:
    qfrc_con . v_mid; with joint-limit rows (nl > 0, the first rows of efc_force / efc_j,
    efc_j flat nefc x nv) their share is `limits`; split_rows > 0: the contact rows are blocks
    of that many facets, and the normal work is each block's force sum x its mean facet
    velocity (`contact_normal`), the rest `contact_friction`. The efc arrays are read only if
    nl or split_rows. scratch: (2, nv), the step's scaled mid velocities and actuator works
    (the caller's, so that a substep allocates nothing but the rare rows' J v_mid)."""
    nv = v0.shape[0]
    w = acc[STEP]
    i_lim = i_act + adof.shape[0]
    vm = scratch[0]
    act = scratch[1]
    total = 0.0
    passive_work = 0.0
    for j in range(nv):
        dv = v1[j] - v0[j]
        vm_j = (v0[j] + v1[j]) * scale if mid else v0[j] * scale
        vm[j] = vm_j
        # the step's actuator force: start-of-step force + its implicit part D dv (D's
        # diagonal less the joint damping's share)
        if passive:
            act[j] = (qfrc_act[j] + (qderiv[ddiag[j]] + damp[j]) * dv) * vm_j
            passive_work += (qfrc_passive[j] - qfrc_spring[j] - damp[j] * dv) * vm_j
        else:
            act[j] = (qderiv[ddiag[j]] * dv + qfrc_act[j]) * vm_j
        # constraint work: qfrc_constraint = J' f, so (J' f) . v_mid = sum over rows f J v_mid
        total += qfrc_con[j] * vm_j
    for k in range(dev.shape[0]):
        w[k] = qfrc_app[dev[k]] * vm[dev[k]]
    for a in range(adof.shape[0]):
        w[i_act + a] = act[adof[a]]
    if passive:
        w[i_lim + 1] = passive_work
    limits = 0.0
    if nl or split_rows:
        # the rows themselves (J v_mid per row) only for the limits (rare) and the split
        jv = np.empty(nefc)
        for r in range(nefc):
            s = 0.0
            for j in range(nv):
                s += efc_j[r * nv + j] * vm[j]
            jv[r] = s
        for r in range(nl):
            limits += efc_force[r] * jv[r]
        if split_rows:
            normal = 0.0
            for c in range(nl, nefc, split_rows):
                fsum = 0.0
                vsum = 0.0
                for r in range(c, c + split_rows):
                    fsum += efc_force[r]
                    vsum += jv[r]
                normal += fsum * (vsum / split_rows)
            w[i_lim + 2] = normal
            w[i_lim + 3] = total - limits - normal
        else:
            w[i_lim + 2] = total - limits
    else:
        w[i_lim + 2] = total
    w[i_lim] = limits
    wpos = acc[STEP_POSITIVE]
    work = acc[WORK]
    positive = acc[POSITIVE]
    for t in range(w.shape[0]):
        x = w[t]
        wpos[t] = x if (x >= 0.0 or math.isnan(x)) else 0.0  # as np.maximum(x, 0.0)
        work[t] += x
        positive[t] += wpos[t]
