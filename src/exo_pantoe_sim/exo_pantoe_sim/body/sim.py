"""Stepping the body: the wearer's joint control, the pelvis guide, contact sensing, run checks.

Per 1 ms tick (`BodySim.tick`): the controls for the tick's phase index are one row of a table
precomputed from the reference gait (wearer: feedforward + stiffness q_ref + damping
qdot_ref; the stiffness and damping themselves sit in the actuators' bias, so MuJoCo integrates
the damping implicitly), plus the guide's moving horizontal target; `substeps` mj_steps; then
one read of `data.sensordata` (all touch and actuator-force sensors) and the fall/instability
checks. A check that trips raises RunEndedError naming the cause and the time.
With a device attached (`BodySim.device`, body/coupling.py) the tick calls it before and after
each mj_step instead of holding `device_torque`.

State: `get_state()` / `set_state()` use only mj_getState / mj_setState with
mjSTATE_INTEGRATION (time, qpos, qvel, act, warm start, ctrl, applied forces...), so a restored
run continues bit for bit. MuJoCo runs single-threaded here (no thread pool is created).

Foot cases (mjcf.py): the model's joints follow `foot_case`; the arrays this module returns
keep the 8 columns of WEARER_JOINTS, a welded toe reading 0 (angle, velocity, torque).
An energy book (body/energy.py) attached as `energy_book` is updated around every substep.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NoReturn, Protocol

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body import tick_kernel
from exo_pantoe_sim.body.errors import RunEndedError
from exo_pantoe_sim.body.mjcf import (
    DEFAULT_FOOT_CASE,
    EXO_TOE,
    GUIDE_AXES,
    JOINTS,
    LEGS,
    ROOT_JOINTS,
    WEARER_JOINTS,
    generate,
    model_joints,
    sensor_names,
    standing_pelvis_height,
)
from exo_pantoe_sim.body.params import BodyParams
from exo_pantoe_sim.body.reference import ReferenceGait

if TYPE_CHECKING:
    from exo_pantoe_sim.body.energy import EnergyBook

Array = npt.NDArray[np.float64]
AXIS_SIGN_PITCH = 1.0  # root_pitch turns about +y (mjcf.AXIS_Y["root_pitch"])
PELVIS_LOW_FRACTION = 0.7  # issue 13: pelvis below 0.7 x standing height = fall
TRUNK_PITCH_LIMIT = math.radians(30.0)
GUIDE_FORCE_LIMIT_BW = 0.5


def _mujoco() -> Any:
    import mujoco  # lazy: only the body model needs the engine

    return mujoco


def compile_model(p: BodyParams, foot_case: str = DEFAULT_FOOT_CASE) -> Any:
    """The MjModel of the body file with the exo foot of `foot_case`."""
    return _mujoco().MjModel.from_xml_string(generate(p, foot_case))


@dataclass(frozen=True)
class SensorIndex:
    """Column slices of the sensordata array."""

    grf: dict[str, tuple[int, int]]  # leg -> (sole_rear, sole_toe) columns
    regions: dict[str, tuple[int, int, int]]  # leg -> heel, forefoot, toe
    tau: slice  # wearer joint actuator forces, WEARER_JOINTS order
    guide: slice  # guide forces x [N], z [N], pitch [N m]


def sensor_index(foot_case: str = DEFAULT_FOOT_CASE) -> SensorIndex:
    """tau covers the model's joints (model_joints(foot_case)), in their order."""
    c = {name: i for i, name in enumerate(sensor_names(foot_case))}
    joints = model_joints(foot_case)
    return SensorIndex(
        grf={leg: (c[f"sole_rear_{leg}"], c[f"sole_toe_{leg}"]) for leg in LEGS},
        regions={leg: (c[f"heel_{leg}"], c[f"forefoot_{leg}"], c[f"toe_{leg}"]) for leg in LEGS},
        tau=slice(c[f"tau_{joints[0]}"], c[f"tau_{joints[-1]}"] + 1),
        guide=slice(c["guide_x"], c["guide_pitch"] + 1),
    )


class SubstepHook(Protocol):
    """What `BodySim.tick` calls around each mj_step when a device is attached
    (body/coupling.py: it writes its joints' qfrc_applied itself)."""

    def before_substep(self) -> None: ...

    def after_substep(self) -> None: ...


class BodySim:
    """One walk of the body about a reference gait. Not thread-safe; one per run."""

    def __init__(
        self,
        params: BodyParams,
        gait: ReferenceGait,
        phase0: int = 0,
        guide_limit: bool = True,
        foot_case: str = DEFAULT_FOOT_CASE,
    ) -> None:
        mj = _mujoco()
        self.mj = mj
        self.params = params
        self.gait = gait
        if abs(gait.tick - params["tick"]) > 1e-12:
            raise ValueError(f"reference gait tick {gait.tick} s != body tick {params['tick']} s")
        self.foot_case = foot_case
        self.model = compile_model(params, foot_case)
        self.data = mj.MjData(self.model)
        m = self.model
        # the model's wearer joints (a welded toe has none) and their WEARER_JOINTS columns
        self.joints = model_joints(foot_case)
        self.cols = np.array([WEARER_JOINTS.index(j) for j in self.joints])
        self.n_wearer = len(self.joints)
        jid = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, j) for j in self.joints]
        self.qadr = np.array([m.jnt_qposadr[i] for i in jid])
        self.dadr = np.array([m.jnt_dofadr[i] for i in jid])
        rid = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, j) for j in ROOT_JOINTS]
        self.root_q = np.array([m.jnt_qposadr[i] for i in rid])
        self.root_d = np.array([m.jnt_dofadr[i] for i in rid])
        names = sensor_names(foot_case)
        if m.nsensordata != len(names):
            raise RuntimeError(f"sensor layout: {m.nsensordata} values, expected {len(names)}")
        self.sensors = sensor_index(foot_case)
        self.energy_book: EnergyBook | None = None  # updated around every substep if set
        self.weight = float(mj.mj_getTotalmass(m)) * params["gravity"]
        self.pelvis_low = PELVIS_LOW_FRACTION * standing_pelvis_height(params)
        self.phase0 = phase0
        self.guide_limit = guide_limit  # off only while searching for a gait (find_gait)
        self.substeps = int(params["substeps"])
        self.device: SubstepHook | None = None  # None: `device_torque` is held over the tick
        self.tick_count = 0
        self.guide_scale = 1.0
        self.path_x0 = 0.0
        self.path_t0 = 0.0
        self._build_table()
        self.start()

    # ---- control table --------------------------------------------------------------------
    def _build_table(self) -> None:
        p, g = self.params, self.gait
        k = np.array([p[f"{j.rsplit('_', 1)[0]}_stiffness"] for j in WEARER_JOINTS])
        b = np.array([p[f"{j.rsplit('_', 1)[0]}_damping"] for j in WEARER_JOINTS])
        kg = self.guide_scale * np.array([p[f"guide_{a}_stiffness"] for a in GUIDE_AXES])
        bg = self.guide_scale * np.array([p[f"guide_{a}_damping"] for a in GUIDE_AXES])
        ng = self.n_wearer  # guide actuators follow the wearer's
        self.model.actuator_biasprm[ng : ng + 3, 1] = -kg
        self.model.actuator_biasprm[ng : ng + 3, 2] = -bg
        gv = g.guide_velocity()
        gv[:, 0] += g.speed
        wearer = g.ff + k * g.q + b * g.qd
        guide = kg * g.guide + bg * gv
        self.table = np.ascontiguousarray(np.concatenate([wearer[:, self.cols], guide], axis=1))
        # the guide's x target: offset(phase) + path, the path moving at the gait speed from
        # (path_t0, path_x0); retarget() restarts it where it is so a speed change is continuous
        self.kx_speed = kg[0] * g.speed
        self.kx_const = kg[0] * (self.path_x0 - g.speed * self.path_t0)
        self.stiffness, self.damping = k, b
        self._pitch_ref = np.ascontiguousarray(g.guide[:, 2])
        self._kt = float(p["trunk_balance_stiffness"])
        self._bt = float(p["trunk_balance_damping"])

    def retarget(self, gait: ReferenceGait, guide_scale: float = 1.0) -> None:
        """Walk on with another reference (same stride length in ticks) and guide gains x scale.

        Used by the gait search between strides; a validation walk never retargets.
        """
        if gait.n != self.gait.n:
            raise ValueError(f"retarget needs a gait of {self.gait.n} ticks, got {gait.n}")
        now = self.tick_count * self.params["tick"]
        self.path_x0 += self.gait.speed * (now - self.path_t0)
        self.path_t0 = now
        self.gait = gait
        self.guide_scale = guide_scale
        self._build_table()
        self._pack_kernel_args()

    def phase_index(self, tick_count: int | None = None) -> int:
        t = self.tick_count if tick_count is None else tick_count
        return (t + self.phase0) % self.gait.n

    # ---- start, state ---------------------------------------------------------------------
    def start(self) -> None:
        """Reset to the reference pose and velocity at phase0, lowest sole point on the ground."""
        mj, m, d = self.mj, self.model, self.data
        mj.mj_resetData(m, d)
        k = self.phase_index(0)
        g = self.gait
        d.qpos[self.qadr] = g.q[k, self.cols]
        d.qvel[self.dadr] = g.qd[k, self.cols]
        gv = g.guide_velocity()[k]
        d.qpos[self.root_q] = [g.guide[k, 0], 0.0, g.guide[k, 2]]
        d.qvel[self.root_d] = [g.speed + gv[0], 0.0, gv[2]]
        root_vz = gv[1]
        if g.start is not None and k == 0:  # on the orbit; position: guide target, sole down
            d.qpos[self.qadr] = g.start[:8][self.cols]
            d.qvel[self.dadr] = g.start[8:16][self.cols]
            d.qvel[self.root_d] = g.start[16:19]
            root_vz = g.start[17]
        mj.mj_kinematics(m, d)
        lowest = min(
            d.geom_xpos[i, 2] - m.geom_size[i, 0] for i in range(m.ngeom) if m.geom_contype[i] == 1
        )
        d.qpos[self.root_q[1]] -= lowest + 0.0005  # slight preload
        d.qvel[self.root_d[1]] = root_vz
        self.tick_count = 0
        self.device_torque = np.zeros(2)  # exo ankle, exo toe [N m] (zero in this issue)
        self._warnings = self.data.warning.number  # a view: counts MuJoCo's warnings
        self._cache_views()
        mj.mj_forward(m, d)
        self._store_share()

    def _cache_views(self) -> None:
        d = self.data
        self._ctrl, self._qfrc, self._qpos, self._sens = (
            d.ctrl,
            d.qfrc_applied,
            d.qpos,
            d.sensordata,
        )
        self._dt = float(self.params["tick"])
        dof = dict(zip(self.joints, (int(i) for i in self.dadr), strict=True))
        # the welded toe of rigid_plate: a device toe torque would be internal to one body
        self._ankle_dof, self._toe_dof = dof["ankle_r"], dof.get(EXO_TOE, -1)
        self._leg_dofs = [np.array([dof[f"{j}_{leg}"] for j in JOINTS[:3]]) for leg in LEGS]
        self._ctrl_gx = self.n_wearer  # the guide's x actuator
        self._ctrl_hip_l = self.joints.index("hip_l")
        self._z_adr, self._pitch_adr = int(self.root_q[1]), int(self.root_q[2])
        self._gx = self.sensors.guide.start
        self._grf_r, self._grf_l = self.sensors.grf["r"], self.sensors.grf["l"]
        self._grf_cols = (*self._grf_r, *self._grf_l)
        self._qvel = d.qvel
        self._pitch_dof = int(self.root_d[2])
        self._ud = d.userdata
        mj = self.mj
        self._foot_body = [
            mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_BODY, f"rearfoot_{leg}") for leg in LEGS
        ]
        self._guide_limit_sq = (GUIDE_FORCE_LIMIT_BW * self.weight) ** 2
        self._pack_kernel_args()

    def _pack_kernel_args(self) -> None:
        """tick_kernel's arguments that are fixed between retargets: `controls_tail` (after
        ctrl, table, row and guide_x) and `check_args` (all of them; guide_limit and the
        pelvis height as constructed)."""
        balance = self._kt > 0.0 or self._bt > 0.0
        self.controls_tail = (
            balance,
            self._kt,
            self._bt,
            self._ctrl_gx,
            self._ctrl_hip_l,
            self._qpos,
            self._qvel,
            self._pitch_adr,
            self._pitch_dof,
            self._pitch_ref,
            self._ud,
        )
        self.check_args = (
            self._qpos,
            self._sens,
            self._ud,
            self._warnings,
            balance,
            *self._grf_cols,
            self._z_adr,
            self._pitch_adr,
            self.pelvis_low,
            TRUNK_PITCH_LIMIT,
            self.guide_limit,
            self._gx,
            self._guide_limit_sq,
        )

    def get_state(self) -> Array:
        mj = self.mj
        spec = mj.mjtState.mjSTATE_INTEGRATION
        buf = np.empty(mj.mj_stateSize(self.model, spec))
        mj.mj_getState(self.model, self.data, buf, spec)
        return buf

    def set_state(self, state: Array) -> None:
        mj = self.mj
        mj.mj_setState(self.model, self.data, state, mj.mjtState.mjSTATE_INTEGRATION)
        self.tick_count = round(self.data.time / self.params["tick"])
        mj.mj_forward(self.model, self.data)

    # ---- one tick -----------------------------------------------------------------------
    def tick(self) -> Array:
        """Advance one control tick; returns sensordata (a view, valid until the next tick).

        Written for cost (bench/body.py, bench/dynamic_wearer.py): the controls and the run
        checks are compiled (tick_kernel.py) on cached array views.
        """
        tick_kernel.controls(*self.controls_args())
        step, m, d = self.mj.mj_step, self.model, self.data
        device = self.device
        book = self.energy_book
        if device is None:
            qfrc = self._qfrc
            qfrc[self._ankle_dof] = self.device_torque[0]
            if self._toe_dof >= 0:
                qfrc[self._toe_dof] = self.device_torque[1]
        for _ in range(self.substeps):
            if device is not None:
                device.before_substep()  # a hook's torques into qfrc_applied
            if book is not None:
                book.before_step()
            step(m, d)
            if book is not None:
                book.after_step()
            if device is not None:
                device.after_substep()
        self.tick_count += 1
        if tick_kernel.checks(*self.check_args):
            self.raise_ended()
        return self._sens

    def controls_args(self) -> tuple[Any, ...]:
        """tick_kernel.controls's arguments for this tick."""
        return (self._ctrl, self.table, *self.controls_at(self.tick_count), *self.controls_tail)

    def controls_at(self, tick: int) -> tuple[int, float]:
        """The control table's row and the guide's moving x target term of tick `tick`
        (tick_kernel.controls's row and guide_x)."""
        return (tick + self.phase0) % self.gait.n, self.kx_speed * (tick * self._dt) + self.kx_const

    def _store_share(self) -> None:
        """userdata[0] = the right leg's share of the vertical GRF in sensordata, -1 if no
        foot is loaded (the balance's input at the next tick; the ticks store it in
        tick_kernel.checks)."""
        tick_kernel.store_share(self._sens, self._ud, *self._grf_cols)

    def raise_ended(self) -> NoReturn:
        """Raise RunEndedError naming the first run check that trips (cold path of `tick`)."""
        d = self.data
        t = self.tick_count * self._dt
        z = float(d.qpos[self._z_adr])
        pitch = float(d.qpos[self._pitch_adr])
        if self._warnings.any() or not math.isfinite(z):
            raise RunEndedError(
                "instability", t, "MuJoCo warning (bad qacc / contact overflow) or NaN state"
            )
        if z < self.pelvis_low:
            raise RunEndedError("pelvis_low", t, f"pelvis at {z:.3f} m < {self.pelvis_low:.3f} m")
        if abs(pitch) > TRUNK_PITCH_LIMIT:
            raise RunEndedError(
                "trunk_pitch", t, f"trunk pitch {math.degrees(pitch):.1f} deg beyond 30 deg"
            )
        f = math.hypot(d.sensordata[self._gx], d.sensordata[self._gx + 1])
        raise RunEndedError(
            "guide_force", t, f"guide force {f:.0f} N > 0.5 BW ({0.5 * self.weight:.0f} N)"
        )

    def guide_transfer(self) -> Array:
        """Wearer joint torques (8) that would exert the guide's current generalized force on
        the pelvis through the legs in contact, each foot held where it is and weighted by its
        share of the vertical GRF: per leg tau = B^T W, B = -J_root^-1 J_leg, J the planar
        (x, z, pitch) Jacobian of the foot (the gait search moves the guide's work into the
        feedforward with it; see find_gait)."""
        mj, m, d = self.mj, self.model, self.data
        w = self._sens[self.sensors.guide]
        out = np.zeros(8)
        grf = [
            self._sens[a] + self._sens[b] for a, b in (self.sensors.grf["r"], self.sensors.grf["l"])
        ]
        total = grf[0] + grf[1]
        if total <= 1.0:
            return out
        jp = np.zeros((3, m.nv))
        jr = np.zeros((3, m.nv))
        for li in range(len(LEGS)):
            if grf[li] <= 0.0:
                continue
            body = self._foot_body[li]
            mj.mj_jacBody(m, d, jp, jr, body)
            rows = np.stack([jp[0], jp[2], jr[1] * AXIS_SIGN_PITCH])
            cols = self._leg_dofs[li]
            j_root = rows[:, self.root_d]
            j_leg = rows[:, cols]
            b = -np.linalg.solve(j_root, j_leg)
            out[4 * li : 4 * li + 3] = (grf[li] / total) * (b.T @ w)
        return out

    # ---- convenience reads ----------------------------------------------------------------
    def device_dofs(self) -> tuple[int, int]:
        """DOF indices of the exo ankle and toe (toe -1: the rigid plate's welded toe)."""
        return self._ankle_dof, self._toe_dof

    def joint_angles(self) -> Array:
        """(8,) WEARER_JOINTS order; a welded toe reads 0."""
        out = np.zeros(len(WEARER_JOINTS))
        out[self.cols] = self.data.qpos[self.qadr]
        return out

    def joint_velocities(self) -> Array:
        out = np.zeros(len(WEARER_JOINTS))
        out[self.cols] = self.data.qvel[self.dadr]
        return out

    def root(self) -> tuple[Array, Array]:
        return self.data.qpos[self.root_q], self.data.qvel[self.root_d]


@dataclass
class Trace:
    """What a walk recorded, one row per tick (SI)."""

    t: Array
    phase: Array  # reference phase index
    q: Array  # (n, 8) joint angles
    qd: Array
    tau: Array  # (n, 8) wearer joint torques
    root_q: Array  # (n, 3) x, z, pitch
    root_qd: Array
    guide: Array  # (n, 3) guide force x, z [N], pitch torque [N m]
    grf: Array  # (n, 2) vertical GRF per leg (r, l) [N]
    regions: Array  # (n, 6) heel, forefoot, toe of r then l [N]
    ended: RunEndedError | None = None


def walk(
    sim: BodySim,
    ticks: int,
    raise_on_end: bool = True,
    after_tick: Callable[[int], None] | None = None,
) -> Trace:
    """Run `ticks` ticks from the current state and record them (`after_tick(i)` after each)."""
    nj = len(WEARER_JOINTS)
    q = np.zeros((ticks, nj))  # a welded toe's column stays 0
    qd = np.zeros((ticks, nj))
    sens = np.empty((ticks, sim.model.nsensordata))
    cols = sim.cols
    rq = np.empty((ticks, 3))
    rqd = np.empty((ticks, 3))
    ph = np.empty(ticks)
    t = np.empty(ticks)
    ended: RunEndedError | None = None
    n = ticks
    d = sim.data
    for i in range(ticks):
        ph[i] = sim.phase_index()
        try:
            sens[i] = sim.tick()
        except RunEndedError as exc:
            if raise_on_end:
                raise
            ended, n = exc, i
            break
        t[i] = d.time
        q[i, cols] = d.qpos[sim.qadr]
        qd[i, cols] = d.qvel[sim.dadr]
        rq[i] = d.qpos[sim.root_q]
        rqd[i] = d.qvel[sim.root_d]
        if after_tick is not None:
            after_tick(i)
    si = sim.sensors
    grf = np.stack([sens[:n, a] + sens[:n, b] for a, b in (si.grf["r"], si.grf["l"])], axis=1)
    regions = np.concatenate([sens[:n, list(si.regions[leg])] for leg in LEGS], axis=1)
    tau = np.zeros((n, nj))
    tau[:, cols] = sens[:n, si.tau]
    return Trace(
        t[:n],
        ph[:n],
        q[:n],
        qd[:n],
        tau,
        rq[:n],
        rqd[:n],
        sens[:n, si.guide],
        grf,
        regions,
        ended,
    )
