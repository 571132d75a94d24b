"""One tick of the dynamic wearer in one compiled call after each mj_step.

`BodySim.tick` with the device coupling and the energy book attached, followed by the event
marker, is a sequence of compiled kernels with Python between them: the controls
(tick_kernel.controls), per substep the book's start velocity, mj_step, the book
(energy_kernel.book) and the SEAs (sea_kernel.step_coupled), then the run checks
(tick_kernel.checks) and the events (events_kernel.update_sensed). Here the same kernels run
in the same order with the same arguments from `after`, called after each mj_step (book,
SEAs, and on the last substep the checks, the events and the next tick's controls and start
velocity, which read nothing that changes before that tick), and `before` (controls, start
velocity) where no tick has set them. The Python between the kernels was half of the tick's
cost (issue 14, "Determinism and speed"; bench/dynamic_wearer.py);
tests/sim/test_coupled_tick.py checks that both ways give the same bits.

Caching: numba's cache does not see an edit of a file whose compiled functions a cached one
calls (numba issue #1833), so each function here is named after a hash of those files' text:
an edited kernel gets a new cache entry instead of a stale one.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from numba import njit

from exo_pantoe_sim import sea_kernel
from exo_pantoe_sim.body import energy_kernel, events_kernel, tick_kernel

Array = npt.NDArray[np.float64]
Index = npt.NDArray[np.int64]

RUN_CHECK_TRIPPED = -100  # `after`'s answer when a run check trips (events_kernel's are >= -2)

# the modules whose compiled functions these call
DEPENDENCIES = (sea_kernel, energy_kernel, events_kernel, tick_kernel)


def stamp(files: Sequence[Path]) -> str:
    """A short hash of the files' text, in their order."""
    return hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()[:12]


_STAMP = stamp([Path(str(m.__file__)) for m in DEPENDENCIES])


def _stamped(f: Callable[..., Any]) -> Callable[..., Any]:
    """f, named for numba's cache after the dependencies' stamp (the module docstring)."""
    f.__qualname__ = f"{f.__name__}_{_STAMP}"
    return f


_F, _F2, _I = "float64[::1]", "float64[:, ::1]", "int64[::1]"
_BEFORE = (
    f"void({_F}, {_F2}, int64, float64, boolean, float64, float64, int64, int64, {_F}, {_F}, "
    f"int64, int64, {_F}, {_F}, {_F})"
)
_BOOK_ROWS = f"{_F}, {_F}, int64, int64, int64"
_BOOK_HEAD = (
    f"float64[:, ::1], {_F}, {_F}, float64, boolean, {_F}, {_I}, {_F}, boolean, {_F}, {_F}, "
    f"{_F}, {_F}, {_I}, {_I}, int64, {_F}"
)
_SEA_ARGS = f"{_F2}, {_F2}, {_F2}, {_F}, {_F2}, {_F}, {_F}, {_F}, {_I}, {_I}, float64"
_CHECK_ARGS = (
    f"{_F}, {_F}, {_F}, int32[:], boolean, int64, int64, int64, int64, int64, int64, float64, "
    "float64, boolean, int64, float64"
)
_NEXT_CONTROLS = f"{_F}, {_F2}, float64, float64, int64, int64, int64, {_F}"
_AFTER = (
    f"int64(boolean, float64, int64, float64, {_BOOK_ROWS}, {_BOOK_HEAD}, float64[:, ::1], "
    f"{_SEA_ARGS}, {_CHECK_ARGS}, {_F}, {_F}, int64, int64, int64, int64, {_NEXT_CONTROLS})"
)


def _before(  # noqa: PLR0917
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
    v0: Array,
) -> None:
    """tick_kernel.controls (BodySim.tick's arguments), then the book's start velocity
    v0 = qvel (EnergyBook.before_step)."""
    tick_kernel.controls(
        ctrl, table, row, guide_x, balance, kt, bt, gx, hip_l, qpos, qvel, pitch_adr, pitch_dof,
        pitch_ref, userdata,
    )  # fmt: skip
    v0[:] = qvel


def _after(  # noqa: PLR0917
    last: bool,
    t: float,
    # the next tick's control table row and guide x term (BodySim.controls_at)
    next_row: int,
    next_guide_x: float,
    # energy_kernel.book's: those of this step (EnergyBook.step_rows), the fixed ones
    # (EnergyBook.kernel_head, .scratch)
    efc_force: Array,
    efc_j: Array,
    nl: int,
    nefc: int,
    split_rows: int,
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
    scratch: Array,
    # sea_kernel.step_coupled's (DeviceCoupling.kernel_args)
    params: Array,
    state: Array,
    inputs: Array,
    torques: Array,
    books: Array,
    qpos: Array,
    qvel: Array,
    qfrc_applied: Array,
    qadr: Index,
    dadr: Index,
    h: float,
    # tick_kernel.checks's (BodySim.check_args)
    c_qpos: Array,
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
    # events_kernel.update_sensed's, but time (GroundTruthEvents.state, .params; the columns)
    ev_state: Array,
    ev_params: Array,
    heel: int,
    forefoot: int,
    sole0: int,
    sole1: int,
    # tick_kernel.controls's for the next tick, less those above (BodySim.controls_tail)
    ctrl: Array,
    table: Array,
    kt: float,
    bt: float,
    ctrl_gx: int,
    hip_l: int,
    pitch_dof: int,
    pitch_ref: Array,
) -> int:
    """After an mj_step: the book, then the SEAs; on the `last` substep of the tick the run
    checks, the events at time t and, unless a check tripped or the marker refused, the next
    tick's controls and start velocity (what `before` does at its start: nothing in between
    changes what they read). Returns RUN_CHECK_TRIPPED if a check trips (no events marked),
    else the events' answer on the last substep (events_kernel.update_sensed), else
    events_kernel.NONE. Between substeps the next one's start velocity is set (v0 = v1)."""
    energy_kernel.book(
        acc, v0, v1, scale, mid, qderiv, ddiag, damp, passive, qfrc_act, qfrc_passive,
        qfrc_spring, qfrc_app, dev, adof, i_act, qfrc_con, efc_force, efc_j, nl, nefc,
        split_rows, scratch,
    )  # fmt: skip
    sea_kernel.step_coupled(
        params, state, inputs, torques, books, qpos, qvel, qfrc_applied, qadr, dadr, h
    )
    if not last:
        v0[:] = v1
        return events_kernel.NONE
    if tick_kernel.checks(
        c_qpos, sens, userdata, warnings, balance, grf_r0, grf_r1, grf_l0, grf_l1, z_adr,
        pitch_adr, pelvis_low, pitch_limit, guide_limit, gx, guide_limit_sq,
    ):  # fmt: skip
        return RUN_CHECK_TRIPPED
    event = events_kernel.update_sensed(ev_state, ev_params, t, sens, heel, forefoot, sole0, sole1)
    if event >= 0:
        before(
            ctrl, table, next_row, next_guide_x, balance, kt, bt, ctrl_gx, hip_l, c_qpos, v1,
            pitch_adr, pitch_dof, pitch_ref, userdata, v0,
        )  # fmt: skip
    return event


# positional: a compiled function takes no keyword-only parameters
before = njit(_BEFORE, cache=True)(_stamped(_before))
after = njit(_AFTER, cache=True)(_stamped(_after))
