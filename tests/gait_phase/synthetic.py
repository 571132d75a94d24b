"""Synthetic foot signals with known event times, independent of the simulator's wearer model.

The vertical load follows a double-hump curve of control points (fractions of body weight over
the stride fraction u); the centre of pressure moves from the heel (0) to the toe (1) and the
load is split between heel (at 0), forefoot (at 0.7) and toe (at 1.0) sensors by linear
interpolation. Variants give shapes the simulator does not produce: slow loading, double bumps,
a heel sensor that drops out, shuffling steps. Truth uses DESIGN.md's definitions on the
noise-free signals with a 1 % BW contact level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.interpolate import PchipInterpolator

from exo_pantoe_control.gait_phase.detector import DetectorInput
from exo_pantoe_control.gait_phase.events import Event

G = 9.80665
TRUTH_LEVEL_BW = 0.01


@dataclass(frozen=True)
class Shape:
    stance: float = 0.60  # stance fraction of the stride
    load_u: tuple[float, ...] = (0.0, 0.02, 0.07, 0.14, 0.22, 0.30, 0.40, 0.48, 0.54, 0.58, 1.0)
    load_bw: tuple[float, ...] = (0.0, 0.40, 0.85, 1.05, 0.90, 0.80, 0.92, 1.12, 0.80, 0.25, 0.0)
    cop_u: tuple[float, ...] = (0.0, 0.08, 0.30, 0.45, 0.55, 1.0)
    cop: tuple[float, ...] = (0.0, 0.25, 0.55, 0.78, 0.92, 1.0)
    heel_dropout: bool = False
    double_bump: bool = False


NORMAL = Shape()
SLOW_LOADING = replace(
    NORMAL,
    load_u=(0.0, 0.05, 0.10, 0.16, 0.22, 0.30, 0.40, 0.48, 0.54, 0.58, 1.0),
    load_bw=(0.0, 0.12, 0.50, 0.95, 0.90, 0.80, 0.92, 1.10, 0.80, 0.25, 0.0),
)
DOUBLE_BUMP = replace(NORMAL, double_bump=True)
HEEL_DROPOUT = replace(NORMAL, heel_dropout=True)
SHUFFLE = replace(
    NORMAL,
    stance=0.70,
    load_bw=(0.0, 0.30, 0.70, 0.90, 0.86, 0.82, 0.86, 0.95, 0.70, 0.25, 0.0),
)


def _curves(shape: Shape) -> tuple[PchipInterpolator, PchipInterpolator]:
    k = shape.stance / 0.60  # control points are given for a 60 % stance
    lu = np.array(shape.load_u) * k
    lu[-1] = shape.stance
    cu = np.array(shape.cop_u) * k
    cu[-1] = shape.stance
    return PchipInterpolator(lu, shape.load_bw), PchipInterpolator(cu, shape.cop)


@dataclass
class Walk:
    samples: list[DetectorInput]
    truth: list[tuple[Event, float]]  # (event, time), in order


def walk(
    strides: int = 20,
    *,
    stride_time: float | list[float] = 1.1,
    body_mass: float = 70.0,
    shape: Shape = NORMAL,
    noise_bw: float = 0.005,
    rate_hz: float = 1000.0,
    seed: int = 0,
    lead_in: float = 0.3,
) -> Walk:
    """Samples of `strides` strides starting in swing; stride_time may vary per stride."""
    rng = np.random.default_rng(seed)
    bw = body_mass * G
    times = stride_time if isinstance(stride_time, list) else [stride_time] * strides
    load_c, cop_c = _curves(shape)
    dt = 1.0 / rate_hz
    n_total = int((lead_in + sum(times) + 0.3) / dt)
    t = np.arange(n_total) * dt
    heel = np.zeros(n_total)
    fore = np.zeros(n_total)
    toe = np.zeros(n_total)
    ankle = np.zeros(n_total)
    start = lead_in
    for T in times:
        m = (t >= start) & (t < start + T)
        u = (t[m] - start) / T
        st = u < shape.stance
        us = np.where(st, u, 0.0)
        load = np.where(st, np.clip(load_c(us), 0.0, None), 0.0) * bw
        if shape.double_bump:
            # the heel bounces at contact (load back to ~0 for a few ms), then an impact
            # transient: a second, sharp peak on the loading ramp
            bounce = (us > 0.004) & (us < 0.012)
            load = np.where(bounce, 0.0, load)
            load = load * (1.0 + 0.5 * np.exp(-(((us - 0.03) / 0.006) ** 2)) * st)
        cop = np.clip(cop_c(us), 0.0, 1.0)
        w_heel = np.clip(1.0 - cop / 0.7, 0.0, 1.0)
        w_toe = np.clip((cop - 0.7) / 0.3, 0.0, 1.0)
        heel[m] = load * w_heel
        toe[m] = load * w_toe
        fore[m] = load * (1.0 - w_heel - w_toe)
        # ankle: loading-response plantarflexion, dorsiflexion through stance, push-off
        ang_u = [0.0, 0.06, 0.15, 0.44, 0.60, 0.66, 0.85, 1.0]
        ang_d = [0.0, 4.6, 1.0, -9.6, 8.0, 15.0, 0.0, 0.0]
        ankle[m] = np.radians(np.interp(u, np.array(ang_u) * shape.stance / 0.6, ang_d))
        start += T
    truth = _truth(t, heel, fore, toe, bw)
    if shape.heel_dropout:
        heel[:] = 0.0
    noisy = [
        np.clip(x + rng.normal(0.0, noise_bw * bw, n_total), 0.0, None) for x in (heel, fore, toe)
    ]
    angle = ankle + rng.normal(0.0, math.radians(0.1), n_total)
    samples = [
        DetectorInput(
            time=float(t[i]),
            tick=i,
            heel=float(noisy[0][i]),
            forefoot=float(noisy[1][i]),
            toe=float(noisy[2][i]),
            vertical_load=float(noisy[0][i] + noisy[1][i] + noisy[2][i]),
            ankle_angle=float(angle[i]),
        )
        for i in range(n_total)
    ]
    return Walk(samples, truth)


def _truth(
    t: np.ndarray, heel: np.ndarray, fore: np.ndarray, toe: np.ndarray, bw: float
) -> list[tuple[Event, float]]:
    lvl = TRUTH_LEVEL_BW * bw
    total = heel + fore + toe
    on = total > lvl
    out: list[tuple[Event, float]] = []
    starts = list(np.flatnonzero(on[1:] & ~on[:-1]) + 1)
    ends = list(np.flatnonzero(~on[1:] & on[:-1]) + 1)
    # a heel bounce (unloaded for a few ms) is part of the same contact
    for i in range(len(ends) - 1, -1, -1):
        if i + 1 < len(starts) and t[starts[i + 1]] - t[ends[i]] < 0.05:
            del ends[i], starts[i + 1]
    for a, b in zip(starts, ends, strict=False):
        out.append((Event.HS, float(t[a])))
        seg = slice(a, b)
        ff = a + int(np.argmax(fore[seg] > lvl * 5))
        out.append((Event.FF, float(t[ff])))
        h_off = a + int(np.flatnonzero(heel[seg] > lvl)[-1]) + 1
        # MS: the valley between the two peaks of the total load
        tot = total[seg]
        mid = len(tot) // 2
        p1 = int(np.argmax(tot[:mid]))
        p2 = mid + int(np.argmax(tot[mid:]))
        ms = a + p1 + int(np.argmin(tot[p1:p2]))
        out.append((Event.MS, float(t[ms])))
        out.append((Event.HO, float(t[h_off])))
        out.append((Event.TO, float(t[b])))
    return out
