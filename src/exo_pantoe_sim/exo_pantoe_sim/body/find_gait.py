"""Finding a reference periodic gait this model can walk: iterative learning from normative curves.

Start: `reference.normative_start` (S1 hip/knee, Winter ankle, OFM toe; zero feedforward;
pelvis guide on a constant height and x = speed t). Each iteration walks `strides` strides
with the current reference and, per phase index (averaged over all strides but the first):
- feedforward += ff_gain x (the mean feedback torque of the wearer's PD part), so the learned
  feedforward takes over what the stiffness and damping had to supply;
- the guide's targets (x offset, height, pitch) += guide_gain x (mean actual - target), so the
  guide stops fighting the path the body takes;
each learned channel low-passed as a periodic Fourier series (`harmonics`). Meanwhile the
guide gains fall geometrically from `guide_start_scale` x the body file's to the body file's,
so the body carries itself and the guide only keeps it on the orbit. The joint reference
angles stay the normative ones. Nothing here is tuned to the validation table; the table is
computed afterwards by `validation.evaluate` on a fresh 21-stride walk.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body.params import BodyParams
from exo_pantoe_sim.body.reference import ReferenceGait, normative_start
from exo_pantoe_sim.body.sim import BodySim, Trace, walk
from exo_pantoe_sim.gait_data import fourier_eval, fourier_fit

Array = npt.NDArray[np.float64]
GUIDE_KEYS = tuple(f"guide_{a}_{k}" for a in ("x", "z", "pitch") for k in ("stiffness", "damping"))


@dataclass(frozen=True)
class Settings:
    """Defaults = the configuration of the shipped gait (docs/wearer.md): 14 strides of
    guide-to-legs transfer only, with the guide's x and z targets yielding, pitch held at 0."""

    strides: int = 14  # learning strides, walked as one continuous walk
    ff_gain: float = 0.0  # feedforward += gain x the mean PD feedback torque
    guide_gain: float = 0.5
    ankle_yield: float = 0.0  # fraction of the ankle/toe tracking error moved into q_ref
    limb_yield: float = 0.0  # the same for hips and knees (kinematic consistency)
    pitch_target: float | None = 0.0  # fixed guide pitch target [rad]; None = yield like x, z
    harmonics: int = 8
    transfer_gain: float = 0.5  # feedforward += gain x the guide's force moved onto the legs
    lead: float = 0.0  # [s] the torque learned at phase k is the feedback seen `lead` later
    speed_gain: float = 0.0  # > 0: the guide path's speed follows the body's (then say so)
    warmup: int = 1  # strides walked before learning starts (the start transient is not learned)
    guide_start_scale: float = 1.0
    scale_down_until: float = 0.7  # fraction of the strides over which the guide softens
    # strides walked on each new gait before the one learned from: the walk about a gait is
    # attracting, and the stride right after a change is a transient (the shipped search's
    # best stride read a guide |power| of 9.9 J; that gait on its own orbit: 16.4 J)
    settle: int = 0
    # the start's trailing foot in terminal stance solved with its toe segment flat on the
    # ground (reference.normative_start(toe_flat=True), body/chain.py)
    toe_flat: bool = field(default=False, repr=False)
    toe_flat_window: tuple[float, float] = field(default=(0.25, 0.66), repr=False)
    toe_flat_max_pf_deg: float = field(default=90.0, repr=False)  # [deg] ankle change bound
    # the start's feedforward ankle torques bounded by a centre of pressure on the sole
    cop_bound: bool = field(default=False, repr=False)

    def start_note(self) -> dict[str, str]:
        """Provenance of the start's options (kept out of repr: the shipped file's header)."""
        notes = []
        if self.toe_flat:
            a, b = self.toe_flat_window
            notes.append(
                f"toe_flat window {a}..{b}, ankle change <= {self.toe_flat_max_pf_deg} deg"
            )
        if self.cop_bound:
            notes.append("feedforward ankle torques bounded by a centre of pressure on the sole")
        return {"start": "; ".join(notes)} if notes else {}


def _lowpass(y: Array, harmonics: int) -> Array:
    n = y.shape[0]
    grid = np.arange(n) / n
    out = np.empty_like(y)
    for c in range(y.shape[1]):
        out[:, c] = fourier_eval(fourier_fit(grid, y[:, c], harmonics), grid)[0]
    return out


def _phase_mean(values: Array, phase: Array, n: int) -> Array:
    idx = phase.astype(np.int64)
    counts = np.bincount(idx, minlength=n).astype(np.float64)
    if np.any(counts == 0):
        raise RuntimeError("a phase index was never visited: walk at least one full stride")
    return np.stack(
        [
            np.bincount(idx, weights=values[:, c], minlength=n) / counts
            for c in range(values.shape[1])
        ],
        1,
    )


def _start(p: BodyParams, speed: float, stride_time: float, settings: Settings) -> ReferenceGait:
    """The search's start: the normative start with the options `settings` names."""
    return normative_start(
        p,
        speed,
        stride_time,
        toe_flat=settings.toe_flat,
        toe_flat_window=settings.toe_flat_window,
        toe_flat_max_pf_deg=settings.toe_flat_max_pf_deg,
        cop_bound=settings.cop_bound,
    )


def find(
    p: BodyParams,
    speed: float,
    stride_time: float,
    *,
    settings: Settings = Settings(),
    log: Callable[[str], None] = print,
    start: ReferenceGait | None = None,
) -> ReferenceGait:
    """Learn stride by stride as the module docstring says; returns the learned gait."""
    g = start if start is not None else _start(p, speed, stride_time, settings)
    n = g.n
    sim = BodySim(p, g, guide_limit=False)
    sim.retarget(g, settings.guide_start_scale)
    yield_cols = [2, 3, 6, 7]  # ankle_r, toe_r, ankle_l, toe_l
    for it in range(settings.strides):
        frac = min(it / max(settings.scale_down_until * settings.strides, 1.0), 1.0)
        scale = settings.guide_start_scale ** (1.0 - frac)
        transfer = np.zeros((n, 8))

        def collect(i: int, buf: Array = transfer) -> None:
            if settings.transfer_gain > 0.0:
                buf[i] = sim.guide_transfer()

        if it > 0 and settings.settle > 0:
            settled = walk(sim, settings.settle * n, raise_on_end=False)
            if settled.ended is not None:
                log(f"stride {it}: walk ended ({settled.ended}); keeping the last gait")
                break
        k0 = sim.tick_count
        tr = walk(sim, n, raise_on_end=False, after_tick=collect)
        if tr.ended is not None:
            log(f"stride {it}: walk ended ({tr.ended}); keeping the last gait")
            break
        if it < settings.warmup:
            continue
        ph = tr.phase.astype(np.int64)
        order = np.argsort(ph)
        fb = (tr.tau - g.ff[ph])[order]
        transfer = transfer[order]
        tt = (k0 + np.arange(n) + 1) * g.tick
        x_off = tr.root_q[:, 0] - (sim.path_x0 + g.speed * (tt - sim.path_t0))
        speed = g.speed
        if settings.speed_gain > 0.0:
            slope = float(np.polyfit(tt - tt.mean(), x_off, 1)[0])
            x_off = x_off - slope * (tt - tt.mean())
            speed = g.speed + settings.speed_gain * slope
        actual = np.stack([x_off, tr.root_q[:, 1], tr.root_q[:, 2]], 1)[order]
        g = ReferenceGait(speed, g.tick, g.q.copy(), g.qd.copy(), g.ff, g.guide, g.provenance)
        shift = round(settings.lead / g.tick)
        g.ff = _lowpass(
            g.ff
            + (settings.ff_gain * np.roll(fb, -shift, axis=0) + settings.transfer_gain * transfer),
            settings.harmonics,
        )
        g.guide = _lowpass(g.guide + settings.guide_gain * (actual - g.guide), settings.harmonics)
        if settings.pitch_target is not None:
            g.guide[:, 2] = settings.pitch_target
        if settings.ankle_yield > 0.0:
            err = (tr.q - g.q[ph])[order][:, yield_cols]
            g.q[:, yield_cols] = _lowpass(
                g.q[:, yield_cols] + settings.ankle_yield * err, settings.harmonics
            )
            g.qd[:, yield_cols] = (
                np.roll(g.q[:, yield_cols], -1, 0) - np.roll(g.q[:, yield_cols], 1, 0)
            ) / (2 * g.tick)
        sim.retarget(g, scale)
        gp = np.sum(tr.guide * tr.root_qd, axis=1)
        jp = np.sum(np.maximum(tr.tau * tr.qd, 0.0))
        log(
            f"stride {it}: guide x{scale:.2f}, fb rms {np.sqrt(np.mean(fb**2)):.1f} N m, "
            f"guide rms {np.sqrt(np.mean(tr.guide**2, axis=0)).round(1)}, "
            f"guide net/|P| {np.sum(gp) * g.tick:.1f}/{np.sum(np.abs(gp)) * g.tick:.1f} J, "
            f"joint +W {jp * g.tick:.1f} J, GRF max {tr.grf.max() / sim.weight:.2f} BW, "
            f"pitch {np.degrees(tr.root_q[:, 2].min()):.0f}.."
            f"{np.degrees(tr.root_q[:, 2].max()):.0f} deg, speed {g.speed:.3f} m/s"
        )
    if settings.strides > 0 and sim.phase_index() == 0:
        # the state at phase 0 after the last stride: where a fresh walk should start
        st = np.concatenate([sim.joint_angles(), sim.joint_velocities(), sim.data.qvel[sim.root_d]])
        g = ReferenceGait(g.speed, g.tick, g.q, g.qd, g.ff, g.guide, g.provenance, st.copy())
    g.provenance = {
        "source": (
            "find_gait.find: stride-by-stride iterative learning from reference.normative_start"
            if settings.strides > 0
            else "reference.normative_start (kinematically consistent normative curves + "
            "inverse-dynamics feedforward), no learning strides"
        ),
        "settings": repr(settings),
        "stride_time_s": f"{stride_time:.4f}",
        "body": "the packaged body.yaml of this commit unless overridden",
        **settings.start_note(),
    }
    return g


@dataclass(frozen=True)
class StepSettings:
    """The stepped search (`find_stepped`): each iteration's step is chosen on the objective
    measured on the new gait's own orbit (after `settle` strides), and the search stops on
    that objective."""

    iterations: int = 30  # at most this many accepted or rejected steps
    settle: int = 2  # strides walked on a candidate gait before its objective stride
    step_min: float = 1.0 / 16.0  # stop when a step this small no longer lowers the objective
    tolerance: float = 0.01  # stop when an accepted step lowers the objective by less
    objective: str = "power"  # see OBJECTIVES
    # the validation walk's guide-force check on in the search: a candidate that trips it
    # is rejected like one that falls
    guide_limit: bool = False


PITCH_ARM = 0.5  # [m] a pitch torque counted as this lever times a force (objective "force")
OBJECTIVES = ("power", "axis_power", "force")


def _objective(tr: Trace, kind: str = "power") -> float:
    """The search's objective, 0 for a gait the body walks on its own: "power" the guide's
    integral |power| over one stride [J]; "axis_power" the same per axis (no cancellation
    between axes) [J]; "force" the guide's rms force on x and z plus its rms pitch torque
    over PITCH_ARM [N] (counts a force that does no work, as a pitch torque at zero rate)."""
    dt = tr.t[1] - tr.t[0]
    if kind == "power":
        return float(np.sum(np.abs(np.sum(tr.guide * tr.root_qd, axis=1))) * dt)
    if kind == "axis_power":
        return float(np.sum(np.abs(tr.guide * tr.root_qd)) * dt)
    if kind == "force":
        rms = np.sqrt(np.mean(tr.guide**2, axis=0))
        return float(rms[0] + rms[1] + rms[2] / PITCH_ARM)
    raise ValueError(f"objective must be one of {OBJECTIVES}, got {kind!r}")


def _measure(sim: BodySim, n: int, settle: int) -> tuple[Trace | None, Array, int]:
    """Walk `settle` strides, then one stride recording the guide force moved onto the legs;
    None if the walk ended."""
    if settle > 0 and walk(sim, settle * n, raise_on_end=False).ended is not None:
        return None, np.zeros((n, 8)), 0
    transfer = np.zeros((n, 8))

    def collect(i: int) -> None:
        transfer[i] = sim.guide_transfer()

    k0 = sim.tick_count
    tr = walk(sim, n, raise_on_end=False, after_tick=collect)
    return (None if tr.ended is not None else tr), transfer, k0


def _step(
    g: ReferenceGait,
    tr: Trace,
    transfer: Array,
    *,
    k0: int,
    sim: BodySim,
    s: Settings,
    gain: float,
) -> ReferenceGait:
    """The learning update of `find` from one measured stride, its gains x `gain`: the mean
    PD feedback (ff_gain) and the guide force moved onto the legs (transfer_gain) into the
    feedforward, the guide targets (guide_gain) and optionally the joint references
    (ankle_yield, limb_yield) yielding to the walked path; no lead, speed following or guide
    schedule."""
    ph = tr.phase.astype(np.int64)
    order = np.argsort(ph)
    fb = (tr.tau - g.ff[ph])[order]
    tt = (k0 + np.arange(g.n) + 1) * g.tick
    x_off = tr.root_q[:, 0] - (sim.path_x0 + g.speed * (tt - sim.path_t0))
    actual = np.stack([x_off, tr.root_q[:, 1], tr.root_q[:, 2]], 1)[order]
    ff = g.ff + gain * (s.ff_gain * fb + s.transfer_gain * transfer[order])
    guide = _lowpass(g.guide + gain * s.guide_gain * (actual - g.guide), s.harmonics)
    if s.pitch_target is not None:
        guide[:, 2] = s.pitch_target
    q, qd = g.q.copy(), g.qd.copy()
    for cols, rate in (([2, 3, 6, 7], s.ankle_yield), ([0, 1, 4, 5], s.limb_yield)):
        if rate > 0.0:  # the references yield to the walked angles (kinematic consistency)
            err = (tr.q - g.q[ph])[order][:, cols]
            q[:, cols] = _lowpass(g.q[:, cols] + gain * rate * err, s.harmonics)
            qd[:, cols] = (np.roll(q[:, cols], -1, 0) - np.roll(q[:, cols], 1, 0)) / (2 * g.tick)
    return ReferenceGait(g.speed, g.tick, q, qd, _lowpass(ff, s.harmonics), guide, g.provenance)


def find_stepped(
    p: BodyParams,
    speed: float,
    stride_time: float,
    *,
    settings: Settings = Settings(),
    steps: StepSettings = StepSettings(),
    log: Callable[[str], None] = print,
) -> ReferenceGait:
    """The search of `find` with its step chosen per iteration on the objective measured on
    the candidate's orbit: a candidate that lowers the objective is kept and the next step
    doubled (at most 1 = `settings`' gains); one that does not (or whose walk ends) is undone
    (mj_setState) and the step halved; the search stops when the step falls below
    `steps.step_min` or an accepted step gains less than `steps.tolerance`. The guide keeps
    the body file's gains throughout (no schedule)."""
    g = _start(p, speed, stride_time, settings)
    n = g.n
    sim = BodySim(p, g, guide_limit=steps.guide_limit)
    tr, transfer, k0 = _measure(sim, n, settings.warmup + steps.settle)
    if tr is None:
        raise RuntimeError("the start's own walk ended before the search began")
    best = _objective(tr, steps.objective)
    log(f"start: guide |P| {best:.1f} J per stride")
    gain = 1.0
    for it in range(steps.iterations):
        saved = (sim.get_state(), sim.path_x0, sim.path_t0, sim.gait)
        cand = _step(g, tr, transfer, k0=k0, sim=sim, s=settings, gain=gain)
        sim.retarget(cand)
        tr2, transfer2, k2 = _measure(sim, n, steps.settle)
        value = math.inf if tr2 is None else _objective(tr2, steps.objective)
        if tr2 is not None and value < best:
            gained = (best - value) / best
            log(f"step {it}: gain {gain:.3g} accepted, guide |P| {best:.1f} -> {value:.1f} J")
            g, tr, transfer, k0, best = cand, tr2, transfer2, k2, value
            if gained < steps.tolerance:
                break
            gain = min(1.0, 2.0 * gain)
            continue
        log(f"step {it}: gain {gain:.3g} rejected (guide |P| {value:.1f} J)")
        state, sim.path_x0, sim.path_t0, sim.gait = saved
        sim.set_state(state)
        sim.retarget(sim.gait)  # rebuild the control table of the kept gait
        gain *= 0.5
        if gain < steps.step_min:
            break
    # the kept gait's state at phase 0, where its own measured stride ended
    if sim.phase_index() != 0:
        raise RuntimeError("the stepped search ended off phase 0")
    st = np.concatenate([sim.joint_angles(), sim.joint_velocities(), sim.data.qvel[sim.root_d]])
    out = ReferenceGait(g.speed, g.tick, g.q, g.qd, g.ff, g.guide, {}, st.copy())
    out.provenance = {
        "source": "find_gait.find_stepped: iterative learning from reference.normative_start, "
        "step per iteration on the guide's |power| measured on the candidate's orbit",
        "settings": repr(settings),
        "steps": repr(steps),
        "stride_time_s": f"{stride_time:.4f}",
        "body": "the packaged body.yaml of this commit unless overridden",
        **settings.start_note(),
    }
    return out
