"""The reference periodic gait of the body: what the wearer's joint control tracks.

A `ReferenceGait` is one stride sampled at every control tick (phase index k = 0 .. n-1, the
stride lasting n ticks, right heel strike of the reference at k = 0): per wearer joint the
reference angle [rad] and velocity [rad/s] and the feedforward torque [N m] (full strength),
and for the pelvis guide the reference height, pitch and the horizontal offset from the
constant-speed path x = speed t. `normative_start` builds the starting point of the search
from the normative hip/knee/ankle/toe curves; the shipped gait (data/reference_gait_*.csv) is
what `find_gait` made of it for this model, with its provenance in the file header.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body.errors import BodyParameterError
from exo_pantoe_sim.body.mjcf import FOOT_CASES, JOINTS, LEGS, ROOT_JOINTS, WEARER_JOINTS
from exo_pantoe_sim.body.params import BodyParams
from exo_pantoe_sim.gait_data import (
    OFM_TOE_OFF,
    TOE_OFF,
    WINTER_TOE_OFF,
    fourier_eval,
    fourier_fit,
    read_csv,
    warp_cycle,
)

Array = npt.NDArray[np.float64]
HARMONICS = 10
GUIDE_CHANNELS = ("x_offset", "z", "pitch")
START_FIELDS = 19  # joint angles (8), joint velocities (8), root x, z, pitch velocities (3)


@dataclass
class ReferenceGait:
    """One stride of references on the tick grid. Arrays are (n, 8) for joints, (n,) guide."""

    speed: float  # [m/s] of the guide's constant-speed path
    tick: float  # [s]
    q: Array  # reference joint angles [rad], columns WEARER_JOINTS
    qd: Array  # reference joint velocities [rad/s]
    ff: Array  # feedforward torques at full strength [N m]
    guide: Array  # (n, 3): x offset from speed t [m], pelvis height [m], pitch [rad]
    provenance: dict[str, str] = field(default_factory=dict)
    # the walk's state at phase 0 on the orbit the gait was found on (START_FIELDS), or None:
    # BodySim starts there instead of on the reference (a start off the orbit is a transient
    # the run checks may end)
    start: Array | None = None

    @property
    def n(self) -> int:
        return int(self.q.shape[0])

    @property
    def stride_time(self) -> float:
        return self.n * self.tick

    def guide_velocity(self) -> Array:
        """d/dt of the guide channels on the periodic grid (central differences) [SI]."""
        g = self.guide
        return (np.roll(g, -1, axis=0) - np.roll(g, 1, axis=0)) / (2.0 * self.tick)

    def check(self) -> None:
        n = self.n
        for name, a, cols in (
            ("q", self.q, 8),
            ("qd", self.qd, 8),
            ("ff", self.ff, 8),
            ("guide", self.guide, 3),
        ):
            if a.shape != (n, cols) or not np.all(np.isfinite(a)):
                raise BodyParameterError(
                    f"reference gait {name}: expected finite ({n}, {cols}), got {a.shape}"
                )
        if self.start is not None and (
            self.start.shape != (START_FIELDS,) or not np.all(np.isfinite(self.start))
        ):
            raise BodyParameterError(
                f"reference gait start: expected {START_FIELDS} finite values, "
                f"got {self.start.shape}"
            )
        if not (0.3 <= self.speed <= 2.0):
            raise BodyParameterError(
                f"reference gait speed must be in [0.3, 2.0] m/s, got {self.speed}"
            )

    # ---- file form -------------------------------------------------------------------
    def to_csv(self) -> str:
        out = io.StringIO()
        for k, v in self.provenance.items():
            out.write(f"# {k}: {v}\n")
        out.write(f"# speed_mps: {self.speed!r}\n# tick_s: {self.tick!r}\n")
        if self.start is not None:
            out.write("# start_state: " + " ".join(f"{x!r}" for x in self.start.tolist()) + "\n")
        w = csv.writer(out, lineterminator="\n")
        w.writerow(
            ["k"]
            + [f"q_{j}" for j in WEARER_JOINTS]
            + [f"qd_{j}" for j in WEARER_JOINTS]
            + [f"ff_{j}" for j in WEARER_JOINTS]
            + [f"guide_{c}" for c in GUIDE_CHANNELS]
        )
        for i in range(self.n):
            row = np.concatenate([self.q[i], self.qd[i], self.ff[i], self.guide[i]])
            w.writerow([str(i)] + [f"{x:.9g}" for x in row])
        return out.getvalue()

    @classmethod
    def from_csv(cls, text: str) -> ReferenceGait:
        meta: dict[str, str] = {}
        lines = text.splitlines()
        body = []
        for line in lines:
            if line.startswith("#"):
                key, _, value = line[1:].partition(":")
                meta[key.strip()] = value.strip()
            elif line.strip():
                body.append(line)
        try:
            speed = float(meta.pop("speed_mps"))
            tick = float(meta.pop("tick_s"))
            start_text = meta.pop("start_state", None)
            start = (
                None
                if start_text is None
                else np.array([float(x) for x in start_text.split()], dtype=np.float64)
            )
            rows = np.array([[float(x) for x in r] for r in csv.reader(body[1:])], dtype=np.float64)
        except (KeyError, ValueError) as exc:
            raise BodyParameterError(f"reference gait file is malformed: {exc}") from exc
        g = cls(
            speed, tick, rows[:, 1:9], rows[:, 9:17], rows[:, 17:25], rows[:, 25:28], meta, start
        )
        g.check()
        return g


def shipped_name(speed: float = 1.1, foot_case: str | None = None, strength: float = 1.0) -> str:
    """The data file `load` reads for this speed, foot case and strength (data/<name>).

    With a foot case (mjcf.FOOT_CASES), that foot's own gait for the speed when one is shipped:
    first one trained at exactly this strength (reference_gait_<speed>_<foot_case>_s<strength>.csv),
    then one trained at full strength (reference_gait_<speed>_<foot_case>.csv: a gait the body
    was trained on with that foot, docs/wearer.md "Rigid plate"). Else, with a `strength` other
    than 1 (body params: the exo ankle's torque capacity), the hinged-toe feet (no foot case,
    passive_toe, active_toe) walk the gait trained with that weak ankle when one is shipped for
    exactly that strength (reference_gait_<speed>_s<strength>.csv, docs/wearer.md "A weak
    ankle's own gait"); where the rigid plate has a gait of its own it keeps it. Else the speed's
    shared gait (reference_gait_<speed>.csv)."""
    if not (math.isfinite(strength) and strength >= 0.0):
        raise BodyParameterError(f"strength: {strength!r} must be a finite value >= 0")
    data = resources.files("exo_pantoe_sim.body").joinpath("data")
    tag = f"{speed:.1f}mps".replace(".", "p", 1)
    candidates = []
    if foot_case is not None:
        if foot_case not in FOOT_CASES:
            raise BodyParameterError(
                f"foot_case: {foot_case!r} is not one of {', '.join(FOOT_CASES)}"
            )
        if strength != 1.0:
            candidates.append(f"reference_gait_{tag}_{foot_case}_{strength_tag(strength)}.csv")
        candidates.append(f"reference_gait_{tag}_{foot_case}.csv")
    if strength != 1.0 and foot_case != "rigid_plate":
        candidates.append(f"reference_gait_{tag}_{strength_tag(strength)}.csv")
    candidates.append(f"reference_gait_{tag}.csv")
    for name in candidates:
        if data.joinpath(name).is_file():
            return name
    raise BodyParameterError(
        f"no shipped reference gait for {speed} m/s (looked for data/{candidates[-1]})"
    )


def load(
    speed: float = 1.1,
    path: str | Path | None = None,
    foot_case: str | None = None,
    strength: float = 1.0,
) -> ReferenceGait:
    """The shipped reference gait for `speed`, `foot_case` and `strength` (the file
    `shipped_name` names), or the gait file at `path`."""
    if path is not None:
        return ReferenceGait.from_csv(Path(path).read_text())
    name = shipped_name(speed, foot_case, strength)
    data = resources.files("exo_pantoe_sim.body").joinpath("data")
    return ReferenceGait.from_csv(data.joinpath(name).read_text())


def strength_tag(strength: float) -> str:
    """A strength's file-name tag: 0.25 -> s0p25 (repr's shortest digits, so exact)."""
    return "s" + repr(float(strength)).replace(".", "p", 1)


def time_scaled(
    gait: ReferenceGait, speed: float, stride_time: float | None = None, name: str | None = None
) -> ReferenceGait:
    """The same stride path at another speed: time scaled by gait.speed / speed.

    Joint paths and the pelvis path are unchanged in space; velocities (and the start state's)
    scale with the speed and the feedforward is kept (a stated simplification, docs/wearer.md).
    With `stride_time` the stride lasts that long instead (the speed model's stride time: the
    joint paths are retimed to it and the guide path moves at `speed`, so the stride length
    the joints make and the guide's no longer agree; the start of a search, optimise_gait).
    `name` (e.g. the shipped file's) says in the provenance which gait was retimed.
    """
    ratio = gait.speed / speed if stride_time is None else stride_time / gait.stride_time
    n = max(round(gait.n * ratio), 10)
    if stride_time is not None:
        ratio = n / gait.n  # the ticks' ratio: velocities scale with what the grid holds
    old = np.arange(gait.n) / gait.n
    new = np.arange(n) / n

    def resample(a: Array) -> Array:
        ext_x = np.concatenate([old, [1.0]])
        return np.stack(
            [np.interp(new, ext_x, np.concatenate([a[:, i], a[:1, i]])) for i in range(a.shape[1])],
            1,
        )

    prov = dict(gait.provenance)
    which = f"the {gait.speed} m/s gait" + ("" if name is None else f" ({name})")
    prov["time_scaled"] = (
        f"from {which} by {ratio:.4f} (not re-optimised)"
        if stride_time is None
        else f"from {which} retimed to {n} ticks ({ratio:.4f}) at {speed} m/s"
    )
    return ReferenceGait(
        speed,
        gait.tick,
        resample(gait.q),
        resample(gait.qd) / ratio,
        resample(gait.ff),
        resample(gait.guide),
        prov,
        None if gait.start is None else np.concatenate([gait.start[:8], gait.start[8:] / ratio]),
    )


def _curve(p_grid: Array, p_data: Array, deg: Array) -> tuple[Array, Array]:
    ok = np.isfinite(deg)
    c = fourier_fit(p_data[ok], np.radians(deg[ok]), HARMONICS)
    v, d1, _ = fourier_eval(c, p_grid)
    return v, d1


def _smoothstep(x: Array, a: float, b: float) -> Array:
    u = np.clip((x - a) / (b - a), 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


# Foot-flat window of the stance ankle (fraction of the leg's own cycle): the ankle reference
# is the angle that keeps the sole level under S1's hip and knee (ankle = thigh - knee with the
# trunk upright), blended in after heel strike and out towards heel off. S1's foot-angle
# plateau (normative_gait.md) spans about 10 % .. 35-40 %; the ramps are our choice.
FLAT_IN = (0.02, 0.10)
FLAT_OUT = (0.30, 0.40)
# Swing clearance: with S1's hip/knee and Winter's ankle the swing toe passes 0.4 mm above the
# ground at 82 % of the cycle; the swing ankle is dorsiflexed by SWING_DF_DEG more in this
# window (ramps of 5 %), lifting the toe ~2 cm. Our choice.
SWING_DF_DEG = 6.0
SWING_WINDOW = (0.68, 0.73, 0.93, 0.98)
# Double support: the leading heel must reach the ground while the trailing foot still touches
# it (with the raw curves it hangs 27 mm above it from 90 % to 6 %); the leading hip is
# extended by what closes that gap, solved per sample in this window of its cycle.
LANDING_WINDOW = (0.0, 0.13)
LANDING_RAMP = (0.90, 1.0)
PUSH_OFF_WINDOW = (0.50, 0.62)
GAP_MAX_DEG = 12.0


def normative_start(
    p: BodyParams,
    speed: float,
    stride_time: float,
    *,
    toe_flat: bool = False,
    toe_flat_window: tuple[float, float] = (0.25, 0.66),
    toe_flat_max_pf_deg: float = 90.0,
    cop_bound: bool = False,
) -> ReferenceGait:
    """Start of the search: S1 hip (minus the pelvis-tilt offset) and knee, the OFM toe curve,
    and an ankle that is Winter's curve outside stance and the sole-level angle in foot flat
    (so that the stance foot lies flat under S1's hip and knee: the references agree with the
    ground); left leg half a stride later; feedforward zero; guide height from the pose's
    lowest sole point, upright, on x = v t. Ankle references are kept 1 deg inside the joint's
    range. `toe_flat`: the trailing foot's terminal stance solved as a closed chain with its
    toe segment flat on the ground (body/chain.py). `cop_bound`: the feedforward's ankle
    torques clipped to a centre of pressure on the loaded sole (`inverse_dynamics`).
    """
    n = round(stride_time / p["tick"])
    grid = np.arange(n) / n
    limb = read_csv("normative_gait_lower_limb_bovi2011_adult_natural_1pct.csv")
    winter = read_csv("normative_gait_winter_natural_2pct.csv")
    main = read_csv("normative_gait.csv")
    p_s1 = limb["gait_cycle_pct"] / 100.0
    curves = {
        "hip": (p_s1, limb["hip_flexion_deg"] - p["pelvis_tilt_offset_deg"]),
        "knee": (p_s1, limb["knee_flexion_deg"]),
        "ankle": (
            warp_cycle(winter["gait_cycle_pct"] / 100.0, WINTER_TOE_OFF, TOE_OFF),
            winter["ankle_angle_deg"],
        ),
        "toe": (
            warp_cycle(main["gait_cycle_pct"] / 100.0, OFM_TOE_OFF, TOE_OFF),
            np.maximum(main["mtp_angle_deg"], 0.5),
        ),
    }
    q = np.zeros((n, 8))
    for li, leg in enumerate(LEGS):
        shifted = (grid + 0.5 * li) % 1.0
        for joint in JOINTS:
            q[:, WEARER_JOINTS.index(f"{joint}_{leg}")] = _curve(shifted, *curves[joint])[0]
        hip, knee = (WEARER_JOINTS.index(f"{j}_{leg}") for j in ("hip", "knee"))
        ankle = WEARER_JOINTS.index(f"ankle_{leg}")
        w = _smoothstep(shifted, *FLAT_IN) * (1.0 - _smoothstep(shifted, *FLAT_OUT))
        q[:, ankle] = (1.0 - w) * q[:, ankle] + w * (q[:, hip] - q[:, knee])
        _clip_ankle(p, q, leg)
        sw = _smoothstep(shifted, *SWING_WINDOW[:2]) * (
            1.0 - _smoothstep(shifted, *SWING_WINDOW[2:])
        )
        q[:, ankle] -= math.radians(SWING_DF_DEG) * sw
        _clip_ankle(p, q, leg)
    close_landing_gap(p, q, grid)
    # The push-off correction plantarflexes the trailing ankle; without this clip it took the
    # exo ankle to 32 deg at 10.8 rad/s, past Table I's 27 deg, and every dynamic-wearer run
    # faulted on the device's velocity limit at the first push-off (docs/wearer.md).
    for leg in LEGS:
        _clip_ankle(p, q, leg)
    if toe_flat:
        from exo_pantoe_sim.body.chain import toe_flat_stance

        toe_flat_stance(p, q, grid, toe_flat_window, toe_flat_max_pf_deg)
    # smooth (periodic) again after the blend and clip, and differentiate
    q = np.stack([_periodic_smooth(q[:, c], 20) for c in range(8)], axis=1)
    qd = (np.roll(q, -1, axis=0) - np.roll(q, 1, axis=0)) / (2.0 * p["tick"])
    guide = np.zeros((n, 3))
    # the lowest point switches between sole points (kinks): smoothed, or its second
    # derivative would dominate the inverse dynamics
    guide[:, 1] = _periodic_smooth(lowest_sole_height(p, q), 12)
    share = stance_share(grid)
    # x: the constant-speed path (a no-slip pelvis path from the rolling feet, `pelvis_path`,
    # jumps where the rolling point changes; left for the search's guide yield to learn)
    limit = np.array([p[f"{j.rsplit('_', 1)[0]}_max_torque"] for j in WEARER_JOINTS])
    ff = np.clip(
        inverse_dynamics(p, q, guide, speed, share, cop_bound=cop_bound), -0.8 * limit, 0.8 * limit
    )
    prov = {
        "source": "normative_start: S1 hip - pelvis offset, S1 knee, S2 ankle with a sole-level "
        "foot-flat window, S3 toe (Fourier fits)",
    }
    g = ReferenceGait(speed, p["tick"], q, qd, ff, guide, prov)
    g.check()
    return g


# Stance share of the right leg (left = 1 - share) over the stride: 1 in its single support,
# ramped across the double-support windows that close_landing_gap makes (0-9 %, 50-59 %).
DOUBLE_SUPPORT = ((0.0, 0.09), (0.50, 0.59))


def stance_share(grid: Array) -> Array:
    (a0, a1), (b0, b1) = DOUBLE_SUPPORT
    return _smoothstep(grid, a0, a1) * (1.0 - _smoothstep(grid, b0, b1))


def pelvis_path(p: BodyParams, q: Array, z: Array, share: Array) -> Array:
    """Pelvis x [m] per tick such that the stance foot does not slide: the pelvis moves
    opposite to the foot's rolling point (heel end while the toes are up, the toe joint once
    the heel is up), blended by the stance share in double support."""
    fk = _FootKinematics(p)
    n = q.shape[0]
    ends = np.empty((n, 2, 3))  # per foot: heel x, toe-joint x, heel lower (1/0)
    for k in range(n):
        ends[k] = fk.sole_ends(q[k])
    vel = -(np.roll(ends[:, :, :2], -1, axis=0) - np.roll(ends[:, :, :2], 1, axis=0)) / 2.0
    foot_v = np.where(ends[:, :, 2] > 0.5, vel[:, :, 0], vel[:, :, 1])  # per tick, per foot
    v = share * foot_v[:, 0] + (1.0 - share) * foot_v[:, 1]
    return np.concatenate([[0.0], np.cumsum(v[:-1])])


COP_CONTACT_BAND = 0.005  # [m] sole points this close to the foot's lowest one bear load


def inverse_dynamics(
    p: BodyParams,
    q: Array,
    guide: Array,
    speed: float,
    share: Array,
    *,
    cop_bound: bool = False,
    cop: Array | None = None,
) -> Array:
    """Feedforward joint torques [N m] that make the body follow (q, guide path) with the feet
    as the only support: mj_inverse without constraints gives the generalized forces; the root
    part is moved onto the legs by stance share through each foot's planar Jacobian
    (tau = B^T W, B = -J_root^-1 J_leg, as BodySim.guide_transfer).

    The ankle torque so found implies a centre of pressure (ankle torque / the leg's vertical
    load ahead of the ankle); `cop` (n, 2, 3), if given, receives per tick and leg that
    offset and the sole's back and front ends on the ground [m, from the ankle]. With
    `cop_bound` the ankle torque is clipped to what a centre of pressure on that part of the
    sole can give (the rest of the root wrench is left to the guide and the search)."""
    from exo_pantoe_sim.body.sim import _mujoco, compile_model

    mj = _mujoco()
    m = compile_model(p)
    d = mj.MjData(m)
    m.opt.disableflags |= int(mj.mjtDisableBit.mjDSBL_CONSTRAINT)
    dt = p["tick"]
    n = q.shape[0]
    jid = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, j) for j in WEARER_JOINTS]
    qadr = np.array([m.jnt_qposadr[i] for i in jid])
    dadr = np.array([m.jnt_dofadr[i] for i in jid])
    rid = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, j) for j in ("root_x", "root_z", "root_pitch")]
    rq = np.array([m.jnt_qposadr[i] for i in rid])
    rd = np.array([m.jnt_dofadr[i] for i in rid])
    feet = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, f"rearfoot_{leg}") for leg in LEGS]
    toes = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, f"toe_{leg}") for leg in LEGS]
    sole = [
        [i for i in range(m.ngeom) if m.geom_contype[i] == 1 and m.geom_bodyid[i] in (f, t)]
        for f, t in zip(feet, toes, strict=True)
    ]
    root = np.stack([guide[:, 0] + speed * dt * np.arange(n), guide[:, 1], guide[:, 2]], axis=1)

    def deriv(a: Array, span: float) -> Array:
        return (np.roll(a, -1, axis=0) - np.roll(a, 1, axis=0)) / (2.0 * span)

    root_v = deriv(guide, dt)
    root_v[:, 0] += speed
    root_a = deriv(root_v, dt)
    qv = deriv(q, dt)
    qa = deriv(qv, dt)
    ff = np.zeros((n, 8))
    jp = np.zeros((3, m.nv))
    jr = np.zeros((3, m.nv))
    for k in range(n):
        d.qpos[:] = m.qpos0
        d.qpos[qadr] = q[k]
        d.qpos[rq] = root[k]
        d.qvel[:] = 0.0
        d.qvel[dadr] = qv[k]
        d.qvel[rd] = root_v[k]
        d.qacc[:] = 0.0
        d.qacc[dadr] = qa[k]
        d.qacc[rd] = root_a[k]
        mj.mj_inverse(m, d)
        f = d.qfrc_inverse
        tau = f[dadr].copy()
        w_root = f[rd]
        for li, w in enumerate((share[k], 1.0 - share[k])):
            if w <= 0.0:
                continue
            mj.mj_jacBody(m, d, jp, jr, feet[li])
            rows = np.stack([jp[0], jp[2], jr[1]])
            cols = dadr[4 * li : 4 * li + 3]
            b = -np.linalg.solve(rows[:, rd], rows[:, cols])
            tau[4 * li : 4 * li + 3] += w * (b.T @ w_root)
            if cop_bound or cop is not None:
                load = w * w_root[1]  # the leg's share of the vertical support [N]
                bottom = d.geom_xpos[sole[li], 2] - m.geom_size[sole[li], 0]
                down = d.geom_xpos[sole[li], 0][bottom < bottom.min() + COP_CONTACT_BAND]
                back, front = down.min() - d.xpos[feet[li], 0], down.max() - d.xpos[feet[li], 0]
                ai = 4 * li + 2
                if cop is not None:
                    cop[k, li] = (tau[ai] / load if load > 1.0 else np.nan, back, front)
                if cop_bound and load > 0.0:
                    tau[ai] = min(max(tau[ai], load * back), load * front)
        ff[k] = tau
    return np.stack([_periodic_smooth(ff[:, c], 20) for c in range(8)], axis=1)


def _periodic_smooth(y: Array, harmonics: int) -> Array:
    grid = np.arange(y.shape[0]) / y.shape[0]
    return fourier_eval(fourier_fit(grid, y, harmonics), grid)[0]


def _clip_ankle(p: BodyParams, q: Array, leg: str) -> None:
    """Keep leg's ankle reference 1 deg inside its joint range (the exo ankle: Table I's)."""
    lo, hi = (
        ("exo_ankle_min_deg", "exo_ankle_max_deg")
        if leg == "r"
        else ("ankle_min_deg", "ankle_max_deg")
    )
    col = WEARER_JOINTS.index(f"ankle_{leg}")
    q[:, col] = np.clip(q[:, col], math.radians(p[lo] + 1.0), math.radians(p[hi] - 1.0))


def close_landing_gap(p: BodyParams, q: Array, grid: Array) -> None:
    """Both feet on the ground through double support (edits q in place): from heel strike to
    the end of LANDING_WINDOW the leading hip is extended, and through PUSH_OFF_WINDOW the
    trailing ankle is plantarflexed, until that foot's lowest sole point is as low as the other
    foot's (secant iterations on the forward kinematics); each correction is ramped in/out."""
    fk = _FootKinematics(p)
    for li in range(2):
        cycle = (grid + 0.5 * li) % 1.0
        # leading leg: hip extension (-), ramped in before heel strike
        delta = _solve_gap(
            fk, q, leg=li, col=4 * li, sign=-1.0, rows=np.flatnonzero(cycle <= LANDING_WINDOW[1])
        )
        at_hs = delta[int(np.argmin(cycle))]
        delta = np.where(cycle >= LANDING_RAMP[0], at_hs * _smoothstep(cycle, *LANDING_RAMP), delta)
        q[:, 4 * li] += delta
    for li in range(2):
        cycle = (grid + 0.5 * li) % 1.0
        lo, hi = PUSH_OFF_WINDOW
        rows = np.flatnonzero((cycle >= lo) & (cycle <= hi))
        delta = _solve_gap(fk, q, leg=li, col=4 * li + 2, sign=1.0, rows=rows)
        end = delta[rows[int(np.argmax(cycle[rows]))]]
        fade = 1.0 - _smoothstep(cycle, hi, hi + 0.04)
        delta = np.where(cycle > hi, end * fade, delta)
        q[:, 4 * li + 2] += delta


def _solve_gap(
    fk: _FootKinematics,
    q: Array,
    *,
    leg: int,
    col: int,
    sign: float,
    rows: npt.NDArray[np.int64],
) -> Array:
    """Per row, the change of q[:, col] (in the direction `sign`, at most GAP_MAX_DEG) that
    brings foot `leg` down to the other foot's height: 0.25 deg steps, then linear
    interpolation across the step where the gap closes; 0 where it is already as low."""
    delta = np.zeros(q.shape[0])
    step = math.radians(0.25)
    for k in rows:
        qk = q[k].copy()
        h = fk.heights(qk)
        d = h[leg] - h[1 - leg]
        moved = 0.0
        while d > 0.0 and moved < math.radians(GAP_MAX_DEG):
            qk[col] += sign * step
            h = fk.heights(qk)
            d_new = h[leg] - h[1 - leg]
            moved += step
            if d_new <= 0.0:
                moved -= step * (-d_new) / (d - d_new) if d != d_new else 0.0
            d = d_new
        delta[k] = sign * moved
    return delta


class _FootKinematics:
    """Lowest sole point of each foot relative to the pelvis, for joint angles q."""

    def __init__(self, p: BodyParams) -> None:
        from exo_pantoe_sim.body.sim import _mujoco, compile_model

        self.mj = _mujoco()
        mj = self.mj
        self.m = compile_model(p)
        self.d = mj.MjData(self.m)
        m = self.m
        self.adr = [
            m.jnt_qposadr[mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, j)] for j in WEARER_JOINTS
        ]
        self.root_adr = [
            m.jnt_qposadr[mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, j)] for j in ROOT_JOINTS
        ]
        bodies = {
            leg: {mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, f"{b}_{leg}") for b in ("rearfoot", "toe")}
            for leg in LEGS
        }
        contact = [i for i in range(m.ngeom) if m.geom_contype[i] == 1]
        self.geoms = [[i for i in contact if m.geom_bodyid[i] in bodies[leg]] for leg in LEGS]
        rear = {leg: mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, f"rearfoot_{leg}") for leg in LEGS}
        self.ends = []
        for leg in LEGS:
            on_rear = [i for i in contact if m.geom_bodyid[i] == rear[leg]]
            self.ends.append((on_rear[0], on_rear[-1]))  # heel end, toe joint (sole order)

    def sole_ends(self, q: Array) -> Array:
        """Per foot (rows r, l): x of the heel end and of the toe joint relative to the pelvis,
        and 1 if the heel end is the lower of the two."""
        self.pose(q)
        d = self.d
        out = np.empty((2, 3))
        for leg in range(2):
            heel, mtp = self.ends[leg]
            out[leg, 0] = d.geom_xpos[heel, 0] - d.qpos[0]
            out[leg, 1] = d.geom_xpos[mtp, 0] - d.qpos[0]
            out[leg, 2] = 1.0 if d.geom_xpos[heel, 2] < d.geom_xpos[mtp, 2] else 0.0
        return out

    def pose(self, q: Array, root: Array | None = None) -> None:
        """Forward kinematics of joint angles q, the root (x, z, pitch) at `root` (default:
        at qpos0)."""
        m, d = self.m, self.d
        d.qpos[:] = m.qpos0
        d.qpos[self.adr] = q
        if root is not None:
            d.qpos[self.root_adr] = root
        self.mj.mj_kinematics(m, d)

    def heights(self, q: Array) -> tuple[float, float]:
        self.pose(q)
        m, d = self.m, self.d
        r = min(d.geom_xpos[i, 2] - m.geom_size[i, 0] for i in self.geoms[0])
        l = min(d.geom_xpos[i, 2] - m.geom_size[i, 0] for i in self.geoms[1])
        return r, l


def lowest_sole_height(p: BodyParams, q: Array) -> Array:
    """Pelvis height [m] per row of joint angles q that puts the lowest sole point on the
    ground, trunk upright (forward kinematics of the compiled body)."""
    from exo_pantoe_sim.body.sim import _mujoco, compile_model

    mj = _mujoco()
    m = compile_model(p)
    d = mj.MjData(m)
    names = [mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, j) for j in WEARER_JOINTS]
    adr = [m.jnt_qposadr[i] for i in names]
    zadr = m.jnt_qposadr[mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, "root_z")]
    contact = [i for i in range(m.ngeom) if m.geom_contype[i] == 1]
    out = np.empty(q.shape[0])
    for k in range(q.shape[0]):
        d.qpos[:] = m.qpos0
        d.qpos[adr] = q[k]
        mj.mj_kinematics(m, d)
        low = min(d.geom_xpos[i, 2] - m.geom_size[i, 0] for i in contact)
        out[k] = d.qpos[zadr] - low
    return out
