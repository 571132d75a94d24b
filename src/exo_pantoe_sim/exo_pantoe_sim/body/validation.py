"""The validation check of issue 13: the body's walk against normative gait (S1, Bovi 2011).

Strides are cut at the exo (right) foot's heel strikes, detected from its vertical GRF rising
through CONTACT_THRESHOLD; strides 4-20 are checked (1-3 settle). Each row of the table is a
measured value, its allowed band and pass/fail; the bands are the issue's and are not tuned.
S1's ankle work is integrated here from S1's power curve with S1's stride time (120/110 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.body.mjcf import WEARER_JOINTS
from exo_pantoe_sim.body.params import BodyParams
from exo_pantoe_sim.body.sim import Trace
from exo_pantoe_sim.gait_data import REFERENCE_STRIDE_TIME, read_csv

Array = npt.NDArray[np.float64]
CONTACT_THRESHOLD = 20.0  # N: vertical GRF above which the foot is in stance
FIRST_STRIDE, LAST_STRIDE = 4, 20
SAMPLES = 101  # 0..100 % of the stride
HIP, KNEE, ANKLE = (WEARER_JOINTS.index(f"{j}_r") for j in ("hip", "knee", "ankle"))


@dataclass(frozen=True)
class Row:
    name: str
    value: float
    low: float
    high: float
    unit: str

    @property
    def ok(self) -> bool:
        return self.low <= self.value <= self.high

    def line(self) -> str:
        band = f"{self.low:.3g} .. {self.high:.3g}"
        verdict = "pass" if self.ok else "FAIL"
        return f"| {self.name} | {self.value:.3f} | {band} | {self.unit} | {verdict} |"


@dataclass(frozen=True)
class Normative:
    grf: Array  # BW, S1
    ankle_moment: Array  # N m/kg, S1
    ankle_work_pos: float  # J/kg per stride
    ankle_work_neg: float
    hip_mean: Array  # deg, S1
    hip_sd: Array
    knee_mean: Array
    knee_sd: Array


def normative() -> Normative:
    s1 = read_csv("normative_gait_bovi2011_adult_natural_1pct.csv")
    limb = read_csv("normative_gait_lower_limb_bovi2011_adult_natural_1pct.csv")
    power = s1["ankle_power_w_per_kg"]
    dt = REFERENCE_STRIDE_TIME / 100.0
    pw = power[:100]  # 0..99 %: the 100 % row closes the cycle
    return Normative(
        s1["vertical_grf_bw"],
        s1["ankle_moment_nm_per_kg"],
        float(np.sum(np.maximum(pw, 0.0)) * dt),
        float(np.sum(np.minimum(pw, 0.0)) * dt),
        limb["hip_flexion_deg"],
        limb["hip_flexion_sd_deg"],
        limb["knee_flexion_deg"],
        limb["knee_flexion_sd_deg"],
    )


MIN_SWING = 0.2  # s: a heel strike ends an unloaded spell at least this long (a swing)


def heel_strikes(grf: Array, tick: float = 0.001) -> npt.NDArray[np.int64]:
    """Tick indices where the vertical GRF rises through the contact threshold after at least
    MIN_SWING unloaded: a foot that chatters in stance does not start a new stride."""
    on = grf > CONTACT_THRESHOLD
    rises = np.flatnonzero(on[1:] & ~on[:-1]) + 1
    falls = np.flatnonzero(~on[1:] & on[:-1]) + 1
    need = round(MIN_SWING / tick)
    out = [
        r
        for r in rises
        if np.any((falls < r) & (falls >= r - 10 * need)) and _off_before(on, int(r), need)
    ]
    return np.asarray(out, dtype=np.int64)


def _off_before(on: npt.NDArray[np.bool_], r: int, need: int) -> bool:
    return r >= need and not np.any(on[r - need : r])


def toe_off(grf: Array, a: int, b: int) -> int:
    """Start of the last unloaded spell before the next heel strike b (ticks from a)."""
    on = grf[a:b] > CONTACT_THRESHOLD
    loaded = np.flatnonzero(on)
    return int(loaded[-1] + 1) if loaded.size else 0


def _resample(y: Array, a: int, b: int) -> Array:
    x = np.linspace(0.0, 1.0, b - a + 1)
    return np.interp(np.linspace(0.0, 1.0, SAMPLES), x, y[a : b + 1])


@dataclass(frozen=True)
class Result:
    rows: list[Row]
    strides: int
    mean_speed: float
    curves: dict[str, Array]

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.rows)

    def table(self) -> str:
        head = "| check | measured | allowed | unit | result |\n|---|---|---|---|---|"
        return "\n".join([head, *(r.line() for r in self.rows)])


def evaluate(
    trace: Trace,
    p: BodyParams,
    tick: float,
    *,
    first: int = FIRST_STRIDE,
    last: int = LAST_STRIDE,
) -> Result:
    """The table of the validation check for one walk (strides 4-20 of the exo foot; the
    trajectory optimisation, body/optimise_gait.py, measures a shorter walk's `first`..`last`
    with the same rows)."""
    nrm = normative()
    weight = p["body_mass"] * p["gravity"]  # BW of the wearer (normative data are per wearer)
    hs = heel_strikes(trace.grf[:, 0], tick)
    if not 1 <= first <= last:
        raise ValueError(f"strides {first}..{last}: need 1 <= first <= last")
    if len(hs) < last + 1:
        raise ValueError(f"walk has {max(len(hs) - 1, 0)} strides, need {last}")
    strides = [(hs[i - 1], hs[i]) for i in range(first, last + 1)]
    mass = p["body_mass"]
    offset = p["pelvis_tilt_offset_deg"]
    grf, mom, hip, knee, stance, wpos, wneg, jpos, gnet, gabs = ([] for _ in range(10))
    for a, b in strides:
        f = trace.grf[:, 0] / weight
        grf.append(_resample(f, a, b))
        mom.append(_resample(trace.tau[:, ANKLE] / mass, a, b))
        hip.append(_resample(np.degrees(trace.q[:, HIP]) + offset, a, b))
        knee.append(_resample(np.degrees(trace.q[:, KNEE]), a, b))
        stance.append(toe_off(trace.grf[:, 0], a, b) / (b - a))
        pw = trace.tau[a:b] * trace.qd[a:b]
        wpos.append(np.sum(np.maximum(pw[:, ANKLE], 0.0)) * tick / mass)
        wneg.append(np.sum(np.minimum(pw[:, ANKLE], 0.0)) * tick / mass)
        jpos.append(np.sum(np.maximum(pw, 0.0)) * tick)
        gp = np.sum(trace.guide[a:b] * trace.root_qd[a:b], axis=1)
        gnet.append(np.sum(gp) * tick)
        gabs.append(np.sum(np.abs(gp)) * tick)
    a0, b1 = strides[0][0], strides[-1][1]
    g = {
        k: np.mean(v, axis=0)
        for k, v in (("grf", grf), ("moment", mom), ("hip", hip), ("knee", knee))
    }
    peak1 = float(np.max(g["grf"][:35]))
    peak2 = float(np.max(g["grf"][35:70]))
    n1 = float(np.max(nrm.grf[:35]))
    n2 = float(np.max(nrm.grf[35:70]))
    rms = float(np.sqrt(np.mean((g["moment"] - nrm.ankle_moment) ** 2)))
    hip_excess = float(np.max(np.abs(g["hip"] - nrm.hip_mean) - 2 * nrm.hip_sd))
    knee_excess = float(np.max(np.abs(g["knee"] - nrm.knee_mean) - 2 * nrm.knee_sd))
    jp = float(np.mean(jpos))
    pitch_rms = float(np.sqrt(np.mean(trace.guide[a0:b1, 2] ** 2)))
    speed = float((trace.root_q[b1, 0] - trace.root_q[a0, 0]) / ((b1 - a0) * tick))
    rows = [
        Row("GRF 1st peak / S1's 1st peak (exo foot)", peak1 / n1, 0.85, 1.15, "-"),
        Row("GRF 2nd peak / S1's 2nd peak", peak2 / n2, 0.85, 1.15, "-"),
        Row("GRF maximum, any tick", float(np.max(trace.grf[a0:b1, 0]) / weight), 0.0, 1.5, "BW"),
        Row("stance fraction (mean)", float(np.mean(stance)), 0.60, 0.66, "-"),
        Row("ankle moment RMS error vs S1", rms, 0.0, 0.25, "N m/kg"),
        Row("ankle moment peak", float(np.max(g["moment"])), 1.1, 1.5, "N m/kg"),
        Row(
            f"ankle positive work / S1's {nrm.ankle_work_pos:.3f} J/kg",
            float(np.mean(wpos)) / nrm.ankle_work_pos,
            0.7,
            1.3,
            "-",
        ),
        Row(
            f"ankle negative work / S1's {nrm.ankle_work_neg:.3f} J/kg",
            float(np.mean(wneg)) / nrm.ankle_work_neg,
            0.7,
            1.3,
            "-",
        ),
        Row("hip angle: max excess over S1 mean +- 2 SD", hip_excess, -math.inf, 0.0, "deg"),
        Row("knee angle: max excess over S1 mean +- 2 SD", knee_excess, -math.inf, 0.0, "deg"),
        Row(
            "guide |net work| / joint positive work", abs(float(np.mean(gnet))) / jp, 0.0, 0.10, "-"
        ),
        Row(
            "guide integral |power| / joint positive work",
            float(np.mean(gabs)) / jp,
            0.0,
            0.20,
            "-",
        ),
        Row("guide pitch torque RMS", pitch_rms, 0.0, 10.0, "N m"),
    ]
    curves = dict(g)
    curves["joint_positive_work"] = np.array([jp])
    return Result(rows, len(strides), speed, curves)
