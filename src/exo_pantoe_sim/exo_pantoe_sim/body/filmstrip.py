"""Pictures of one stride of the body: a filmstrip PNG and an animated GIF (issue 14).

A pose is the model's generalized position (pelvis x, z, pitch and the joint angles); its
stick figure comes from MuJoCo's own forward kinematics (`mj_kinematics` on the body file's
model), so the picture is the model's geometry, not a second copy of it. Per leg: hip, knee,
ankle, the toe joint, and the sole from the heel end to the toe tip (the first and last
contact points); the trunk from the pelvis to the head. The ground reaction force of each
foot is an arrow at its centre of pressure (1 BW drawn as 0.5 m). Beneath the sticks, the
device's and the wearer's exo-ankle torques over the stride, with the drawn instants marked.
Several strips (e.g. the three foot cases) are drawn as rows of one figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.foot_forces import FootForceSensors
from exo_pantoe_sim.body.mjcf import LEGS, ROOT_JOINTS, WEARER_JOINTS
from exo_pantoe_sim.body.params import BodyParams

Array = npt.NDArray[np.float64]
GRF_SCALE = 0.5  # m drawn per body weight
LEG_COLOURS = {"r": "tab:blue", "l": "tab:gray"}  # r = exo leg


@dataclass(frozen=True)
class StridePictures:
    """One stride to draw: per drawn instant a pose, per tick the torques (SI)."""

    label: str
    times: Array  # (k,) [s] of the drawn instants
    root: Array  # (k, 3) pelvis x [m], z [m], pitch [rad]
    joints: Array  # (k, 8) WEARER_JOINTS angles [rad] (NaN: the joint is not in the model)
    grf: Array  # (k, 2, 3) per leg (r, l): CoP x [m], force x, z [N]; NaN when unloaded
    torque_time: Array  # (n,) [s]
    device_ankle_torque: Array  # (n,) [N m]
    wearer_ankle_torque: Array  # (n,) [N m]


class StickFigure:
    """Forward kinematics of the body model for drawing (one MjData, reused)."""

    def __init__(self, params: BodyParams, model: Any | None = None) -> None:
        import mujoco

        from exo_pantoe_sim.body.sim import compile_model

        self._mj = mujoco
        self.model = model if model is not None else compile_model(params)
        self.data = mujoco.MjData(self.model)
        m = self.model

        def joint_adr(name: str) -> int | None:
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
            return None if jid < 0 else int(m.jnt_qposadr[jid])

        self._root = [joint_adr(j) for j in ROOT_JOINTS]
        self._joints = [joint_adr(j) for j in WEARER_JOINTS]
        if any(a is None for a in self._root):
            raise BodyError("stick figure: the model has no pelvis root joints")
        self._hat_length = params.segment_length("hat")

        def body(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name))

        def geom(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name))

        self._hat = body("hat")
        self._legs = {}
        for leg in LEGS:
            n_rear = len(params.contact_points("rearfoot"))
            n_toe = len(params.contact_points("toe"))
            self._legs[leg] = (
                [body(f"thigh_{leg}"), body(f"shank_{leg}"), body(f"rearfoot_{leg}")],
                [geom(f"c_rear_{leg}0"), geom(f"c_toe_{leg}0"), geom(f"c_toe_{leg}{n_toe - 1}")],
            )
            if min(self._legs[leg][0] + self._legs[leg][1]) < 0 or n_rear == 0:
                raise BodyError(f"stick figure: leg {leg!r} lacks a body or contact point")

    def points(self, root: Array, joints: Array) -> dict[str, Array]:
        """Planar (x, z) points [m]: "trunk" (pelvis, head) and per leg (hip, knee, ankle,
        heel, toe joint, toe tip), for the pose (pelvis x, z, pitch; WEARER_JOINTS angles)."""
        d = self.data
        d.qpos[:] = 0.0
        for adr, value in zip(self._root, root, strict=True):
            d.qpos[adr] = value
        for adr, value in zip(self._joints, joints, strict=True):
            if adr is not None and np.isfinite(value):
                d.qpos[adr] = value
        self._mj.mj_kinematics(self.model, d)
        pelvis = d.xpos[self._hat]
        head = pelvis + d.xmat[self._hat].reshape(3, 3) @ np.array([0, 0, self._hat_length])
        out = {"trunk": np.array([pelvis[[0, 2]], head[[0, 2]]])}
        for leg, (bodies, geoms) in self._legs.items():
            pts = [d.xpos[b][[0, 2]] for b in bodies] + [d.geom_xpos[g][[0, 2]] for g in geoms]
            out[leg] = np.array(pts)
        return out


def _stick(ax: Any, pts: dict[str, Array], dx: float) -> list[Any]:
    lines = [ax.plot(pts["trunk"][:, 0] + dx, pts["trunk"][:, 1], color="k", lw=3)[0]]
    for leg in LEGS[::-1]:  # the exo leg in front
        hip, knee, ankle, heel, toe_joint, tip = pts[leg]
        # the leg, the rearfoot as a triangle (ankle, heel, toe joint), then the toe
        chain = np.array([hip, knee, ankle, heel, toe_joint, ankle, toe_joint, tip])
        lines.append(ax.plot(chain[:, 0] + dx, chain[:, 1], color=LEG_COLOURS[leg], lw=2)[0])
    return lines


def _arrows(ax: Any, grf: Array, weight: float, dx: float) -> None:
    for li, leg in enumerate(LEGS):
        cop, fx, fz = grf[li]
        if np.isfinite(cop) and fz > 0.0:
            s = GRF_SCALE / weight
            ax.annotate(
                "",
                xy=(cop + dx + fx * s, fz * s),
                xytext=(cop + dx, 0.0),
                arrowprops={"arrowstyle": "->", "color": "tab:red" if leg == "r" else "salmon"},
            )


def draw_filmstrip(
    figure: StickFigure, strips: Sequence[StridePictures], weight: float, out: Path
) -> dict[str, list[dict[str, Array]]]:
    """Draw `strips` as rows of sticks above their ankle torques; write a PNG to `out`.
    Returns the points drawn, per strip label, per instant (the picture's own data)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not strips:
        raise BodyError("filmstrip: no stride to draw")
    k_max = max(s.times.size for s in strips)
    spacing = 0.9  # m between the drawn instants
    fig, axes = plt.subplots(
        2 * len(strips), 1, figsize=(max(8.0, 1.2 * k_max), 4.5 * len(strips)), squeeze=False
    )
    drawn: dict[str, list[dict[str, Array]]] = {}
    for row, strip in enumerate(strips):
        ax, tax = axes[2 * row, 0], axes[2 * row + 1, 0]
        drawn[strip.label] = []
        for i in range(strip.times.size):
            pts = figure.points(strip.root[i], strip.joints[i])
            dx = i * spacing - strip.root[i, 0]  # each stick centred in its slot
            _stick(ax, pts, dx)
            _arrows(ax, strip.grf[i], weight, dx)
            drawn[strip.label].append(pts)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_aspect("equal")
        ax.set_xlim(-0.8, (k_max - 1) * spacing + 0.8)
        ax.set_ylim(-0.05, 1.9)
        ax.set_title(f"{strip.label}: one stride, {strip.times.size} instants")
        ax.set_xticks([i * spacing for i in range(strip.times.size)])
        ax.set_xticklabels([f"{t - strip.times[0]:.2f} s" for t in strip.times])
        tax.plot(strip.torque_time, strip.device_ankle_torque, label="device ankle torque")
        tax.plot(strip.torque_time, strip.wearer_ankle_torque, label="wearer ankle torque")
        for t in strip.times:
            tax.axvline(t, color="0.8", lw=0.8)
        tax.set_xlabel("time [s]")
        tax.set_ylabel("torque [N m] (+ as the model's ankle)")
        tax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return drawn


def draw_gif(figure: StickFigure, strip: StridePictures, weight: float, out: Path) -> int:
    """Animate `strip` (one frame per instant, 25 frames/s) into a GIF; return the frame count."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig, ax = plt.subplots(figsize=(5, 5))

    def frame(i: int) -> list[Any]:
        ax.clear()
        ax.axhline(0.0, color="k", lw=0.8)
        pts = figure.points(strip.root[i], strip.joints[i])
        dx = -strip.root[i, 0]
        lines = _stick(ax, pts, dx)
        _arrows(ax, strip.grf[i], weight, dx)
        ax.set_xlim(-1.0, 1.0)
        ax.set_ylim(-0.05, 1.9)
        ax.set_aspect("equal")
        ax.set_title(f"{strip.label}  t = {strip.times[i] - strip.times[0]:.3f} s")
        return lines

    anim = FuncAnimation(fig, frame, frames=strip.times.size, blit=False)
    anim.save(out, writer=PillowWriter(fps=25))
    plt.close(fig)
    return int(strip.times.size)


def foot_readers(sim: Any) -> list[FootForceSensors]:
    """Both legs' contact-sensor readers of `sim`'s model (LEGS order)."""
    return [FootForceSensors(sim.model, sim.params, leg) for leg in LEGS]


def foot_wrenches(sim: Any, readers: Sequence[FootForceSensors] | None = None) -> Array:
    """Per leg (r, l): centre-of-pressure x [m, world] and ground force x, z [N] of the current
    contacts (NaN CoP when a foot carries nothing), from the contact sensors
    (body/foot_forces.py; pass `foot_readers(sim)` when reading every tick)."""
    if readers is None:
        readers = foot_readers(sim)
    out = np.zeros((2, 3))
    for leg, reader in enumerate(readers):
        f = reader.read(sim.data)
        out[leg] = (f.cop_x, f.horizontal, f.vertical)
    return out


def record_stride(
    params: BodyParams, gait: Any, stride: int, instants: int, label: str = "body"
) -> StridePictures:
    """Walk the body on `gait` (no device) to the end of exo stride `stride` (counted from 0 at
    the first exo heel strike) and return that stride's pictures at `instants` evenly spaced
    ticks (heel strike included, the next one excluded)."""
    from exo_pantoe_sim.body.sim import BodySim, walk
    from exo_pantoe_sim.body.validation import heel_strikes

    if stride < 0 or instants < 2:
        raise BodyError(
            f"filmstrip: stride must be >= 0 and instants >= 2, got {stride}, {instants}"
        )
    sim = BodySim(params, gait)
    ticks = int((stride + 2.5) * gait.n)
    wrenches = np.full((ticks, 2, 3), np.nan)
    device = np.zeros(ticks)
    ankle_dof = int(sim.dadr[WEARER_JOINTS.index("ankle_r")])

    readers = foot_readers(sim)

    def after(i: int) -> None:
        wrenches[i] = foot_wrenches(sim, readers)
        device[i] = sim.data.qfrc_applied[ankle_dof]

    trace = walk(sim, ticks, after_tick=after)
    hs = heel_strikes(trace.grf[:, 0], float(params["tick"]))
    if hs.size < stride + 2:
        raise BodyError(
            f"filmstrip: the walk has {max(hs.size - 1, 0)} whole strides, asked {stride}"
        )
    a, b = int(hs[stride]), int(hs[stride + 1])
    pick = np.linspace(a, b, instants, endpoint=False).round().astype(int)
    return StridePictures(
        label=label,
        times=trace.t[pick],
        root=trace.root_q[pick],
        joints=trace.q[pick],
        grf=wrenches[pick],
        torque_time=trace.t[a:b],
        device_ankle_torque=device[a:b],
        wearer_ankle_torque=trace.tau[a:b, WEARER_JOINTS.index("ankle_r")],
    )
