"""One step of the walker: phase sequence, event detection, impacts, fall and running checks.

A step starts just after heel strike (leg 0 = stance, its heel at the origin) and ends just
after the next heel strike, with the legs relabelled and the frame moved to the new stance heel:
that is the Poincare section of `gait.py`. Events are located by scipy's dense-output root
finding; the swing heel only counts once it is ahead of the stance ankle (scuffing at mid-stance
is ignored, as in the paper and in Garcia et al.'s heel-strike condition phi = 2 theta).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from scipy.integrate import solve_ivp

from .dynamics import Constraint, Dynamics
from .errors import SimulationError
from .kinematics import N_Q, FloatArray, Point, foot_angle, leg_angle, point_index, toe_angle
from .params import WalkerParams
from .phases import Phase, first_phase, release, stance_constraints

LEG_SWAP = np.array([0, 1, 3, 2, 5, 4, 7, 6])
FORCE_TOL = 1e-9  # a normal force or impulse below -FORCE_TOL is tensile
NUDGE = 1e-4  # time skipped after a heel-strike crossing that does not count (scuffing)


@dataclass(frozen=True)
class ImpactRecord:
    """Eq. 14 at one impact: energies and multipliers, to check it did what it should."""

    kind: str  # "heel_strike" | "foot_strike"
    time: float
    phase_after: Phase
    kinetic_before: float
    kinetic_after: float
    energy_before: float
    energy_after: float  # after the impact and, at heel strike, the swing-foot straightening
    normal_impulses: tuple[float, ...]  # impulses of the ground-normal constraints
    velocity_residual: float  # max |Phi q-dot plus|: constrained velocities after the impact


@dataclass
class StepResult:
    q: FloatArray  # section state after the step (relabelled, moved to the new stance heel)
    v: FloatArray
    period: float = 0.0
    hip_advance: float = 0.0
    step_length: float = 0.0
    failure: str | None = None
    impacts: list[ImpactRecord] = field(default_factory=list)
    phases: list[tuple[Phase, float]] = field(default_factory=list)
    max_energy_drift: float = 0.0  # |Delta E| / (m_total g l) over any continuous phase

    @property
    def energy_lost(self) -> float:
        return sum(i.energy_before - i.energy_after for i in self.impacts)


class _Event:
    """A terminal scipy event with a direction."""

    def __init__(self, fn: Callable[[float, FloatArray], float], direction: float, name: str):
        self.fn = fn
        self.direction = direction
        self.terminal = True
        self.name = name

    def __call__(self, t: float, y: FloatArray) -> float:
        return self.fn(t, y)


class Simulator:
    """Integrates steps of one walker with a given integrator tolerance."""

    def __init__(
        self,
        params: WalkerParams,
        rtol: float = 1e-10,
        atol: float = 1e-11,
        t_max: float = 20.0,
        min_step: float = 1e-3,
    ) -> None:
        self.params = params
        self.dyn = Dynamics(params)
        self.kin = self.dyn.kin
        self.rtol = rtol
        self.atol = atol
        self.t_max = t_max
        self.min_step = min_step

    # -- section coordinates ----------------------------------------------------------------------
    @property
    def flat_foot(self) -> bool:
        return self.params.foot != "point"

    def section_state(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Full (q, q-dot) on the section from the independent coordinates z.

        Point foot: z = (alpha_s, alpha_w, alpha_s dot, alpha_w dot); flat foot:
        z = (alpha_s, alpha_sf, alpha_w, and their rates). Stance heel at the origin, stance toe
        in line with its foot, swing foot and toe straight.
        """
        z = np.asarray(z, dtype=float)
        q = np.zeros(N_Q)
        v = np.zeros(N_Q)
        if self.flat_foot:
            a_s, a_sf, a_w, w_s, w_sf, w_w = z
        else:
            a_s, a_w, w_s, w_w = z
            a_sf, w_sf = a_s, w_s
        q[2:] = (a_s, a_w, a_sf, a_w, a_sf, a_w)
        v[2:] = (w_s, w_w, w_sf, w_w, w_sf, w_w)
        heel = point_index(0, Point.HEEL)
        q[:2] = -self.kin.positions(q, np.array([heel]))[0]
        jac = self.kin.jacobians(q, np.array([heel]))[0]
        v[:2] = -jac[:, 2:] @ v[2:]
        return q, v

    def reduce(self, q: FloatArray, v: FloatArray) -> FloatArray:
        if self.flat_foot:
            return np.array([q[2], q[4], q[3], v[2], v[4], v[3]])
        return np.array([q[2], q[3], v[2], v[3]])

    # -- one step ---------------------------------------------------------------------------------
    def step(self, q0: FloatArray, v0: FloatArray, ground_next: float = 0.0) -> StepResult:
        """Integrate from just after heel strike to just after the next one.

        ground_next is the ground height (per leg length, along the slope normal) where the swing
        foot lands: -h for a step-down of height h.
        """
        foot = self.params.foot
        q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
        res = StepResult(q=q, v=v)
        x_hip0 = q[0]
        t = 0.0
        phase = first_phase(foot)
        res.phases.append((phase, t))
        scale = max(self.kin.total_mass, 1e-12)
        while True:
            cons = stance_constraints(foot, phase, self.params.lock_ankle_in_heel_phase)
            lost = self._tensile(q, v, cons, use_impulse=None)
            if lost is not None:
                nxt = release(foot, phase, cons[lost].point)
                if not isinstance(nxt, Phase):
                    return self._fail(res, nxt, t)
                phase = nxt
                res.phases.append((phase, t))
                continue
            events = self._events(cons, phase, ground_next)
            e_start = self.dyn.energy(q, v)
            sol = solve_ivp(
                self._rhs(cons),
                (t, self.t_max),
                np.concatenate([q, v]),
                method="DOP853",
                events=events,
                rtol=self.rtol,
                atol=self.atol,
            )
            if sol.status == -1:
                raise SimulationError(f"integrator failed in phase {phase}: {sol.message}")
            fired = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
            if not fired:
                return self._fail(res, "timeout", float(sol.t[-1]))
            t, k = min(fired)
            y = sol.y_events[k][0]
            q, v = y[:N_Q].copy(), y[N_Q:].copy()
            drift = abs(self.dyn.energy(q, v) - e_start) / scale
            res.max_energy_drift = max(res.max_energy_drift, drift)
            name = events[k].name
            if name == "heel_strike":
                if not self._heel_ahead(q):
                    q, v, t = self._nudge(cons, q, v, t)
                    continue
                return self._heel_strike(res, q, v, t=t, x_hip0=x_hip0)
            if name == "foot_strike":
                out = self._foot_strike(res, q, v, t)
                if isinstance(out, str):
                    return self._fail(res, out, t)
                phase, v = out
                res.phases.append((phase, t))
                continue
            if name.startswith("release:"):
                point = Point[name.split(":", 1)[1]]
                nxt = release(foot, phase, point)
                if not isinstance(nxt, Phase):
                    return self._fail(res, nxt, t)
                phase = nxt
                res.phases.append((phase, t))
                continue
            return self._fail(res, name, t)

    # -- pieces of a step -------------------------------------------------------------------------
    def _rhs(self, cons: tuple[Constraint, ...]) -> Callable[[float, FloatArray], FloatArray]:
        dyn = self.dyn

        def rhs(_t: float, y: FloatArray) -> FloatArray:
            acc, _ = dyn.accelerations(y[:N_Q], y[N_Q:], cons)
            return np.concatenate([y[N_Q:], acc])

        return rhs

    def _events(self, cons: tuple[Constraint, ...], phase: Phase, ground: float) -> list[_Event]:
        kin, dyn = self.kin, self.dyn
        swing_heel = np.array([point_index(1, Point.HEEL)])
        stance_tip = np.array([point_index(0, Point.TOE_TIP)])
        max_angle = self.params.max_leg_angle
        cache: dict[bytes, FloatArray] = {}

        def heel_gap(_t: float, y: FloatArray) -> float:
            return float(kin.positions(y[:N_Q], swing_heel)[0, 1] - ground)

        def tip_height(_t: float, y: FloatArray) -> float:
            return float(kin.positions(y[:N_Q], stance_tip)[0, 1])

        def fall_margin(_t: float, y: FloatArray, i: int) -> float:
            return float(max_angle - abs(y[i]))

        def force(_t: float, y: FloatArray, i: int) -> float:
            key = y.tobytes()
            if key not in cache:
                cache.clear()
                cache[key] = dyn.accelerations(y[:N_Q], y[N_Q:], cons)[1]
            return float(cache[key][i])

        events = [_Event(heel_gap, -1.0, "heel_strike")]
        if phase == Phase.HEEL:
            events.append(_Event(tip_height, -1.0, "foot_strike"))
        for leg in (0, 1):
            events.append(_Event(partial(fall_margin, i=leg_angle(leg)), -1.0, "fall"))
        for i, c in enumerate(cons):
            if c.kind == "y":
                events.append(_Event(partial(force, i=i), -1.0, f"release:{c.point.name}"))
        return events

    def _tensile(
        self,
        q: FloatArray,
        v: FloatArray,
        cons: tuple[Constraint, ...],
        use_impulse: FloatArray | None,
    ) -> int | None:
        """Index of the most tensile ground-normal constraint, or None if all are compressive."""
        lam = self.dyn.accelerations(q, v, cons)[1] if use_impulse is None else use_impulse
        worst, idx = -FORCE_TOL, None
        for i, c in enumerate(cons):
            if c.kind == "y" and lam[i] < worst:
                worst, idx = lam[i], i
        return idx

    def _heel_ahead(self, q: FloatArray) -> bool:
        heel_x = self.kin.point(q, 1, Point.HEEL)[0]
        ankle_x = self.kin.point(q, 0, Point.ANKLE)[0]
        return bool(heel_x - ankle_x > self.min_step)

    def _nudge(
        self, cons: tuple[Constraint, ...], q: FloatArray, v: FloatArray, t: float
    ) -> tuple[FloatArray, FloatArray, float]:
        sol = solve_ivp(
            self._rhs(cons),
            (t, t + NUDGE),
            np.concatenate([q, v]),
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol,
        )
        y = sol.y[:, -1]
        return y[:N_Q].copy(), y[N_Q:].copy(), float(sol.t[-1])

    def _impact(
        self,
        res: StepResult,
        kind: str,
        q: FloatArray,
        v: FloatArray,
        *,
        t: float,
        cons: tuple[Constraint, ...],
        phase: Phase,
    ) -> FloatArray:
        v_plus, imp = self.dyn.impact(q, v, cons)
        phi, _ = self.dyn.constraint_rows(q, v_plus, cons)
        normal = tuple(float(imp[i]) for i, c in enumerate(cons) if c.kind == "y")
        res.impacts.append(
            ImpactRecord(
                kind=kind,
                time=t,
                phase_after=phase,
                kinetic_before=self.dyn.kinetic_energy(q, v),
                kinetic_after=self.dyn.kinetic_energy(q, v_plus),
                energy_before=self.dyn.energy(q, v),
                energy_after=self.dyn.energy(q, v_plus),
                normal_impulses=normal,
                velocity_residual=float(np.max(np.abs(phi @ v_plus))),
            )
        )
        return v_plus

    def _foot_strike(
        self, res: StepResult, q: FloatArray, v: FloatArray, t: float
    ) -> tuple[Phase, FloatArray] | str:
        """Impact of the whole sole; a tensile impulse releases that contact and is redone."""
        foot = self.params.foot
        phase = Phase.FLAT
        for _ in range(3):
            cons = stance_constraints(foot, phase, self.params.lock_ankle_in_heel_phase)
            v_plus, imp = self.dyn.impact(q, v, cons)
            lost = self._tensile(q, v_plus, cons, use_impulse=imp)
            if lost is None:
                return phase, self._impact(res, "foot_strike", q, v, t=t, cons=cons, phase=phase)
            nxt = release(foot, phase, cons[lost].point)
            if not isinstance(nxt, Phase):
                return nxt
            phase = nxt
        return "contact_loss"

    def _heel_strike(
        self, res: StepResult, q: FloatArray, v: FloatArray, *, t: float, x_hip0: float
    ) -> StepResult:
        phase = first_phase(self.params.foot)
        lock = self.params.lock_ankle_in_heel_phase
        cons = tuple(c.swapped() for c in stance_constraints(self.params.foot, phase, lock))
        heel = self.kin.point(q, 1, Point.HEEL)
        res.step_length = float(heel[0])
        res.hip_advance = float(q[0] - x_hip0)
        res.period = t
        v_plus = self._impact(res, "heel_strike", q, v, t=t, cons=cons, phase=phase)
        last = res.impacts[-1]
        if any(p < -FORCE_TOL for p in last.normal_impulses):
            return self._fail(res, "heel_strike_tensile", t)
        # The trailing foot leaves the ground and is held straight from now on: its angles are
        # reset to the leg's (its rates already equal the leg's after the lock impact).
        q = q.copy()
        q[foot_angle(0)] = q[leg_angle(0)]
        q[toe_angle(0)] = q[leg_angle(0)]
        energy_after = self.dyn.energy(q, v_plus)
        res.impacts[-1] = ImpactRecord(**{**last.__dict__, "energy_after": energy_after})
        q, v_plus = q[LEG_SWAP], v_plus[LEG_SWAP]
        heel = self.kin.point(q, 0, Point.HEEL)
        q[0] -= heel[0]
        q[1] -= heel[1]
        res.q, res.v = q, v_plus
        return res

    def _fail(self, res: StepResult, reason: str, t: float) -> StepResult:
        res.failure = reason
        res.period = t
        return res


def walk(
    sim: Simulator, q: FloatArray, v: FloatArray, steps: int, grounds: list[float] | None = None
) -> list[StepResult]:
    """Several steps; stops at the first failure. grounds[i] is the landing height of step i."""
    out: list[StepResult] = []
    for i in range(steps):
        g = grounds[i] if grounds is not None and i < len(grounds) else 0.0
        r = sim.step(q, v, g)
        out.append(r)
        if r.failure is not None:
            break
        q, v = r.q, r.v
    return out
