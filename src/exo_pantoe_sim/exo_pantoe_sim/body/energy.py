"""Energy books of the body: a running work integral per force term, and the energy they close on.

`BodySim` calls `before_step()` / `after_step()` around every MuJoCo substep when an
`EnergyBook` is attached as `sim.energy_book`. Per substep of length h each term books
`h F . v_mid`, v_mid = (v_start + v_end) / 2, F the generalized force the step applied:
- After mj_step, MuJoCo's force arrays hold the forces at the step's start (its mj_forward ran at
  (q0, v0)). `implicitfast` integrates their velocity derivative D (data.qDeriv: the actuators'
  bias damping, joint damping) implicitly: M (v1 - v0) = h (F + D (v1 - v0)). The book adds
  that D dv part to the actuator and passive terms, so each is the force that acted.
- With v_mid, h F . v_mid = v_mid' M dv = the change of 1/2 v' M v at the step's mass matrix:
  the books close on the kinetic energy to the integrator's own order (start-of-step velocity
  does not; tests/sim/test_body_energy.py shows both).
Terms (`names`): device_ankle, device_toe (qfrc_applied on the exo ankle and toe: the device
torque; a welded toe has no DOF and books 0), wearer_<joint> per wearer actuator, guide_<axis>,
limits (joint-limit constraint rows), damping (qfrc_passive less the springs, whose energy is
potential: joint damping, gravity compensation; none in the body file), contact (all contact
rows, normal and friction: qfrc_constraint . v_mid less the limits = sum over rows of
force x J v_mid), or with `contact_split` contact_normal and contact_friction (with the
pyramidal cone each contact's facets are n +- mu t, so its normal work is the sum of its facet
forces times the mean of its facet velocities, friction the rest). Dissipation in
the contact = minus the contact work. Coriolis forces do no work (they are part of the change
of kinetic energy) and gravity is in the potential energy.

Energy: data.energy = (potential: gravity + MuJoCo springs, kinetic), mj_energyPos/Vel with the
model's energy flag on. MuJoCo computes it inside mj_step at the step's start, so after step k
data.energy is E at the start of step k: `settled_work` (steps 0..k-1) is what pairs with it,
one substep behind `work` (all steps). Closure: `residual()` = E - E0 - sum(settled_work).
A book starts at the first step after it is attached; after `set_state` or `start` make a new
one (the integrals would mix two runs).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body import energy_kernel
from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.mjcf import GUIDE_AXES

if TYPE_CHECKING:
    from exo_pantoe_sim.body.sim import BodySim

Array = npt.NDArray[np.float64]
BOOKINGS = ("mid", "start")


class EnergyBook:
    """Work integrals [J] per term of one BodySim walk. Not thread-safe; one per walk."""

    def __init__(self, sim: BodySim, booking: str = "mid", contact_split: bool = False) -> None:
        if booking not in BOOKINGS:
            raise BodyError(f"booking: {booking!r} is not one of {', '.join(BOOKINGS)}")
        m, d = sim.model, sim.data
        mj = sim.mj
        if not m.opt.enableflags & mj.mjtEnableBit.mjENBL_ENERGY:
            raise BodyError("energy book: the model's energy flag is off (mjcf.generate sets it)")
        if m.opt.cone != mj.mjtCone.mjCONE_PYRAMIDAL:
            raise BodyError("energy book: the normal/friction split needs the pyramidal cone")
        if m.neq or np.any(m.dof_frictionloss > 0.0):
            raise BodyError("energy book: equality and friction-loss rows are not booked")
        colliding = (m.geom_contype != 0) | (m.geom_conaffinity != 0)
        condims = set(m.geom_condim[colliding].tolist())
        if len(condims) != 1:
            raise BodyError(f"energy book: colliding geoms need one condim, got {sorted(condims)}")
        condim = condims.pop()
        self._rows_per_contact = 1 if condim == 1 else 2 * (condim - 1)
        self._booking_mid = booking == "mid"
        self._m, self._d = m, d
        self._h = float(m.opt.timestep)
        nv = m.nv
        adof = m.jnt_dofadr[m.actuator_trnid[:, 0]]
        if np.any(m.actuator_trntype != mj.mjtTrn.mjTRN_JOINT) or len(set(adof)) != m.nu:
            raise BodyError("energy book: needs one joint actuator per DOF at most")
        self._adof = np.ascontiguousarray(adof, dtype=np.int64)  # energy_kernel's int64[::1]
        ankle, toe = sim.device_dofs()
        self._dev = np.array([ankle, toe] if toe >= 0 else [ankle], dtype=np.int64)
        self.names: tuple[str, ...] = (
            "device_ankle",
            "device_toe",
            *(f"wearer_{j}" for j in sim.joints),
            *(f"guide_{a}" for a in GUIDE_AXES),
            "limits",
            "damping",
            *(("contact_normal", "contact_friction") if contact_split else ("contact",)),
        )
        self._split = contact_split
        if len(self.names) != 2 + m.nu + 3 + contact_split:
            raise BodyError(f"energy book: {m.nu} actuators, expected {len(sim.joints) + 3}")
        self._i_act = 2
        self._i_lim = 2 + m.nu
        # implicitfast's D: joint actuators and joint damping only give its diagonal (no tendons,
        # no fluid forces), stored among qDeriv's compressed rows (the mass matrix's pattern)
        if m.ntendon or m.opt.density or m.opt.viscosity:
            raise BodyError("energy book: tendons and fluid forces are not booked")
        rows = np.repeat(np.arange(nv), m.D_rownnz)
        self._ddiag = np.flatnonzero(rows == m.D_colind).astype(np.int64)
        if len(self._ddiag) != nv:
            raise BodyError("energy book: qDeriv has no full diagonal")
        self._damp = m.dof_damping  # its own share of D is -damping (passive, not actuator)
        # passive forces other than springs (whose energy is potential): joint damping,
        # gravity compensation; none in the body file, and then qfrc_passive is 0
        self._passive = bool(np.any(m.dof_damping) or np.any(m.body_gravcomp))
        # views into MuJoCo's fixed-size arrays (the efc arrays live in the arena: read per step)
        self._qvel, self._qderiv = d.qvel, d.qDeriv
        self._qfrc_act, self._qfrc_app = d.qfrc_actuator, d.qfrc_applied
        self._qfrc_con = d.qfrc_constraint
        self._qfrc_passive, self._qfrc_spring = d.qfrc_passive, d.qfrc_spring
        self._scale = 0.5 * self._h if self._booking_mid else self._h
        self._v0 = np.zeros(nv)
        self.scratch = np.zeros((2, nv))  # energy_kernel.book's per-step working rows
        # energy_kernel.book's rows: the last step's works and positive parts, their sums
        self._acc = np.zeros((4, len(self.names)))
        self._w = self._acc[energy_kernel.STEP]  # the last step's works
        self._wpos = self._acc[energy_kernel.STEP_POSITIVE]
        self.work = self._acc[energy_kernel.WORK]  # through the last step
        self.positive = self._acc[energy_kernel.POSITIVE]  # sum of each step's positive part
        self.energy0: float | None = None  # E at the start of the first step
        self.shadow0 = 0.0
        self._mg = mj.mj_getTotalmass(m) * np.array(m.opt.gravity)
        self._subtree_vel = mj.mj_subtreeVel
        self._no_rows = np.zeros(0)  # the efc arrays' stand-in when no row is read
        self.steps = 0
        # energy_kernel.book's arguments before the efc arrays (fixed; `scratch` after them)
        self.kernel_head = (
            self._acc,
            self._v0,
            self._qvel,
            self._scale,
            self._booking_mid,
            self._qderiv,
            self._ddiag,
            self._damp,
            self._passive,
            self._qfrc_act,
            self._qfrc_passive,
            self._qfrc_spring,
            self._qfrc_app,
            self._dev,
            self._adof,
            self._i_act,
            self._qfrc_con,
        )

    @property
    def settled_work(self) -> Array:
        """Work per term through the step before the last: pairs with `energy`."""
        return self.work - self._w

    @property
    def settled_positive(self) -> Array:
        return self.positive - self._wpos

    @property
    def energy(self) -> float:
        """E at the start of the last step [J]: MuJoCo's data.energy, valid until the next step."""
        e = self._d.energy
        return float(e[0]) + float(e[1])

    @property
    def shadow(self) -> float:
        """E - h/2 dPE/dt at the same instant [J] (see shadow_residual)."""
        return self.energy - 0.5 * self._h * self._potential_rate()

    @property
    def accumulators(self) -> Array:
        """energy_kernel.book's rows (STEP, STEP_POSITIVE, WORK, POSITIVE; the array itself)."""
        return self._acc

    @property
    def start_velocity(self) -> Array:
        """The velocities at the start of the step being booked (the array itself)."""
        return self._v0

    def before_step(self) -> None:
        np.copyto(self._v0, self._qvel)

    def after_step(self) -> None:
        """Book the step just taken (forces at its start, velocities across it):
        energy_kernel.book, the energies read only when asked for (data holds them until the
        next step)."""
        energy_kernel.book(*self.step_args())

    def step_args(self) -> tuple[Any, ...]:
        """`energy_kernel.book`'s arguments for the step just taken, counted as booked."""
        return (*self.kernel_head, *self.step_rows(), self.scratch)

    def step_rows(self) -> tuple[Array, Array, int, int, int]:
        """The arguments of `energy_kernel.book` that change from step to step (efc_force,
        efc_j, nl, nefc, split_rows; between `kernel_head` and `scratch`) for the step just
        taken, counted as booked (body/coupled_tick.py books with these)."""
        d = self._d
        if self.energy0 is None:
            self.energy0, self.shadow0 = self.energy, self.shadow
        nl = d.nl  # MuJoCo's row order: equality, friction (none: __init__), limits, contacts
        nefc = d.nefc
        split_rows = self._rows_per_contact if self._split else 0
        self.steps += 1
        if nl or split_rows:
            if split_rows and (nefc - nl) % split_rows:
                raise BodyError(
                    f"energy book: {nefc - nl} contact rows, not a multiple of {split_rows}"
                )
            # in the arena: views valid for this step
            return d.efc_force, d.efc_J, nl, nefc, split_rows
        return self._no_rows, self._no_rows, nl, nefc, split_rows

    def _potential_rate(self) -> float:
        """dPE/dt at the last step's start [W]: gravity on the total momentum, and the springs."""
        d = self._d
        self._subtree_vel(self._m, d)  # subtree_linvel from cvel: the step's start, as energy
        return -float(self._mg @ d.subtree_linvel[0]) - float(d.qfrc_spring @ self._v0)

    def residual(self) -> float:
        """E - E0 - sum(settled_work) [J]: what the books leave unexplained (0 before 2 steps)."""
        if self.energy0 is None:
            return 0.0
        return self.energy - self.energy0 - float(self.settled_work.sum())

    def shadow_residual(self) -> float:
        """As residual() on the integrator's shadow energy E - h/2 dPE/dt [J].

        Semi-implicit Euler moves q with the END velocity (q1 = q0 + h v1) while the kinetic
        energy changes by h F . v_mid: each step leaves (h/2) grad(PE) . dv unexplained, a
        first-order term that sums to nearly nothing over a stride but dominates a quiet tick.
        The -h/2 dPE/dt term is that step's own telescoping sum (its curvature terms cancel
        as well), so this residual is what the force books themselves leave.
        """
        if self.energy0 is None:
            return 0.0
        return self.shadow - self.shadow0 - float(self.settled_work.sum())

    def by_name(self, work: Array | None = None) -> dict[str, float]:
        """{term: work [J]} of `work` (default: the settled integrals)."""
        src = self.settled_work if work is None else work
        return {n: float(x) for n, x in zip(self.names, src, strict=True)}
