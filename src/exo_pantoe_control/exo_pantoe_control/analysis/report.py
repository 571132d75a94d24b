"""One bag -> per stride, per joint and per phase energy figures (mean +- SD over strides).

Reads the bag with the bulk decoder (no object per message): SeaState per joint, GaitPhase (or
SimGroundTruth with truth=True) for heel strikes and phase labels. Motor constants (R, k_t)
come from the device description, overridden by the bag's stored hardware_node parameters
when they carry `<joint>.motor.resistance` / `<joint>.motor.torque_constant`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from exo_pantoe_control.gait_phase.events import Phase
from exo_pantoe_control.recording import Bag, layout_of
from exo_pantoe_control.recording.cdr import decode_topics

from . import strides as st
from . import wearer_work as ww
from .energy import METRICS, PEAKS, JointSeries, interval_metrics, sample_peaks
from .errors import AnalysisError, ForeignBagError, NoStrideError
from .gaps import Gap, describe, find_gaps, strides_touched

SEA_STATE = "exo_pantoe_msgs/msg/SeaState"
GAIT_PHASE = "exo_pantoe_msgs/msg/GaitPhase"
GROUND_TRUTH = "exo_pantoe_msgs/msg/SimGroundTruth"
PHASES: tuple[Phase, ...] = tuple(Phase)  # UNKNOWN included: time with no phase is not lost
N_PHASES = max(int(p) for p in PHASES) + 1


@dataclass
class JointEnergy:
    joint: str
    resistance: float
    torque_constant: float
    constants_source: str
    stride_start: np.ndarray  # [s], of each stride reported
    stride_end: np.ndarray
    per_stride: dict[str, np.ndarray] = field(default_factory=dict)  # metric -> (n_strides,)
    per_phase: dict[str, np.ndarray] = field(default_factory=dict)  # metric -> (n_strides, 6)

    @property
    def n_strides(self) -> int:
        return int(self.stride_start.size)

    def mean_sd(self, metric: str, phase: int | None = None) -> tuple[float, float]:
        v = self.per_stride[metric] if phase is None else self.per_phase[metric][:, phase]
        # A peak is NaN in a stride that never entered the phase: average the strides that did
        # (energies are 0 there, which is their true value, so they are never NaN).
        v = v[np.isfinite(v)]
        if v.size == 0:
            return float("nan"), float("nan")
        return float(np.mean(v)), float(np.std(v, ddof=1)) if v.size > 1 else 0.0


@dataclass(frozen=True)
class StrideGaps:
    """A complete stride with a gap in some joint's SeaState: left out, or with
    include_gaps reported and marked."""

    number: int  # 1-based, among the bag's complete strides
    start: float  # heel strike [s from the bag's first SeaState sample]
    end: float
    gaps: tuple[Gap, ...]

    def __str__(self) -> str:
        return (
            f"stride {self.number} ({self.start:.3f}-{self.end:.3f} s): {describe(list(self.gaps))}"
        )


@dataclass
class BagEnergy:
    path: Path
    name: str
    source: str  # "gait_phase" | "ground_truth"
    joints: dict[str, JointEnergy]
    messages: int  # messages decoded
    strides_complete: int = 0  # heel strike to heel strike within every joint's samples
    gappy: tuple[StrideGaps, ...] = ()  # complete strides with a gap, in stride order
    include_gaps: bool = False  # the gappy strides are in the figures (else left out)
    stride_numbers: tuple[int, ...] = ()  # 1-based numbers of the strides in the figures
    # with --truth on a dynamic-wearer bag: the ankle's mechanical work per reported stride
    ankle_work: tuple[ww.AnkleWork, ...] = ()

    @property
    def n_used(self) -> int:
        return len(self.stride_numbers)


def _find(bag: Bag, type_name: str) -> list[str]:
    return sorted(t for t, ty in bag.topics.items() if ty == type_name)


def _joint_of(topic: str) -> str:
    parts = topic.strip("/").split("/")
    return parts[1] if len(parts) == 3 and parts[0] == "exo" else topic


def _constants(joint: str, provenance: Mapping[str, Any]) -> tuple[float, float, str]:
    from exo_pantoe_control.device import DEVICE

    names = {j.name: j for j in DEVICE.joints}
    if joint not in names:
        raise AnalysisError(f"joint {joint!r}: not in the device description ({', '.join(names)})")
    r, kt, src = names[joint].motor.resistance, names[joint].motor.torque_constant, "device"
    params = provenance.get("parameters", {})
    hal = params.get("hardware_node", {}) if isinstance(params, dict) else {}
    if isinstance(hal, dict):
        for key, value in hal.items():
            if key.endswith(f"{joint}.motor.resistance"):
                r, src = float(value), "bag parameters"
            elif key.endswith(f"{joint}.motor.torque_constant"):
                kt, src = float(value), "bag parameters"
    return r, kt, src


def _series(arr: np.ndarray) -> tuple[JointSeries, np.ndarray, np.ndarray]:
    """Contiguous columns (read once from the wide records), in stamp order; and the samples'
    seq and tick counters in the same order."""
    stamp = arr["stamp_ns"]
    order = None if np.all(stamp[1:] >= stamp[:-1]) else np.argsort(stamp, kind="stable")

    def col(name: str, dtype: Any = np.float64) -> np.ndarray:
        c: np.ndarray = np.ascontiguousarray(arr[name], dtype=dtype)
        return c if order is None else c[order]

    series = JointSeries(
        t=col("stamp_ns") * 1e-9,
        bus_voltage=col("bus_voltage"),
        bus_current=col("bus_current"),
        motor_voltage=col("motor_voltage"),
        motor_current=col("motor_current"),
        motor_velocity=col("motor_velocity"),
        joint_velocity=col("joint_velocity"),
        joint_torque=col("joint_torque"),
    )
    return series, col("seq", np.int64), col("tick", np.int64)


def per_stride(
    series: JointSeries,
    lo: np.ndarray,
    hi: np.ndarray,
    *,
    phase_stamp: np.ndarray,
    phase: np.ndarray,
    resistance: float,
    torque_constant: float,
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """(per-stride metrics, per-stride-per-phase metrics) of the strides from heel strike lo[k]
    to hi[k] (sorted, not overlapping, each covered by the samples: within_samples).

    Stride k runs from the first sample at or after lo[k] to the first at or after hi[k]; its
    intervals are those ending at its later samples. Each stride is summed from its own
    intervals only (not as a difference of running sums), so its figures do not depend on
    what the rest of the recording holds: a stride reads the same in a bag with a gap elsewhere.
    """
    t = series.t
    n = int(lo.size)
    start = np.searchsorted(t, lo, side="left")
    end = np.searchsorted(t, hi, side="left")
    m = interval_metrics(series, resistance, torque_constant)
    # interval i runs from sample i to i+1 and belongs to stride k when start[k] <= i < end[k]
    i = np.arange(t.size - 1)
    k = np.searchsorted(start, i, side="right") - 1
    inside = (k >= 0) & (i < end[np.clip(k, 0, None)]) if n else np.zeros(i.size, dtype=bool)
    labels = st.phase_labels(t, phase_stamp, phase)[1:]
    key = k[inside] * N_PHASES + labels[inside]
    # reduceat over (start, end) pairs: the even segments are the strides; the padding makes
    # end = t.size - 1 (a stride ending at the last sample) a valid index
    edges = np.column_stack((start, end)).ravel()
    out: dict[str, np.ndarray] = {}
    phases: dict[str, np.ndarray] = {}
    for name in METRICS:
        padded = np.append(m[name], 0.0)
        out[name] = np.add.reduceat(padded, edges)[::2] if n else np.empty(0)
        phases[name] = np.bincount(key, weights=m[name][inside], minlength=n * N_PHASES).reshape(
            n, N_PHASES
        )
    peaks = sample_peaks(series)
    # runs of equal (stride, phase) in time order: max per run, then per key (few runs)
    run = np.flatnonzero(np.diff(key)) + 1
    run_start = np.concatenate(([0], run))
    for name in PEAKS:
        # a stride's peak is over the end samples of its intervals: start+1 .. end
        padded = np.append(peaks[name], np.nan)
        out[name] = np.maximum.reduceat(padded, edges + 1)[::2] if n else np.empty(0)
        ph = np.full(n * N_PHASES, np.nan)
        vals = peaks[name][1:][inside]
        if vals.size:
            np.fmax.at(ph, key[run_start], np.maximum.reduceat(vals, run_start))
        phases[name] = ph.reshape(n, N_PHASES)
    return out, phases


def within_samples(t: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Which strides [lo, hi] one joint's samples cover: both heel strikes inside the samples'
    span, and at least one interval between them."""
    if t.size < 2:
        return np.zeros(lo.size, dtype=bool)
    start = np.searchsorted(t, lo, side="left")
    end = np.searchsorted(t, hi, side="left")
    return np.asarray((lo >= t[0]) & (hi <= t[-1]) & (start < end), dtype=bool)


def analyse(
    path: str | Path, truth: bool = False, include_gaps: bool = False, settle: int = 0
) -> BagEnergy:
    """Energy per stride of one bag. A stride is left out (or, with include_gaps, reported and
    marked) when a joint's SeaState has a gap inside it (analysis.gaps); the first `settle`
    strides are left out too (a walk's start transient; they keep their numbers, so the first
    reported stride is settle + 1); NoStrideError when no stride is left to report."""
    if isinstance(settle, bool) or not isinstance(settle, int) or not 0 <= settle <= 1000:
        raise AnalysisError(f"settle: {settle!r} is not a whole number of strides in [0, 1000]")
    with Bag(path) as bag:
        seas = _find(bag, SEA_STATE)
        if not seas:
            found = ", ".join(f"{t} [{ty}]" for t, ty in sorted(bag.topics.items())) or "none"
            raise ForeignBagError(
                f"{bag.path}: no {SEA_STATE} topic, so not an exo_pantoe recording "
                f"(topics: {found})"
            )
        want = GROUND_TRUTH if truth else GAIT_PHASE
        src = _find(bag, want)
        if not src:
            hint = "record the simulator's /exo/sim/ground_truth" if truth else "try --truth"
            raise AnalysisError(f"{bag.path}: no {want} topic to find heel strikes ({hint})")
        layouts = {src[0]: layout_of(bag.definition(src[0]), want)}
        layouts.update({t: layout_of(bag.definition(t), SEA_STATE) for t in seas})
        decoded = decode_topics(bag, layouts)  # one pass, each chunk decompressed once
        provenance = bag.provenance
        bag_path, bag_name = bag.path, bag.name
    ev = decoded[src[0]]
    messages = int(ev.size)
    ev_t = ev["stamp_ns"] * 1e-9
    if truth:
        strikes = st.heel_strikes_from_truth(ev_t, ev["event"])
    else:
        strikes = st.heel_strikes_from_phase(ev_t, ev["last_event"], ev["last_event_time"])
    lo, hi = strikes[:-1][settle:], strikes[1:][settle:]
    if settle and lo.size == 0:
        raise NoStrideError(
            f"{bag_path}: {max(len(strikes) - 1, 0)} stride(s) on {src[0]}, all within the "
            f"{settle} settling stride(s) left out"
        )
    series: dict[str, tuple[JointSeries, np.ndarray, np.ndarray]] = {}
    complete = np.ones(lo.size, dtype=bool)
    for topic in seas:
        arr = decoded.pop(topic)
        messages += int(arr.size)
        series[topic] = _series(arr)
        covered = within_samples(series[topic][0].t, lo, hi)
        if not covered.any():
            raise NoStrideError(
                f"{bag_path}: {len(strikes)} heel strike(s) on {src[0]} within {topic}: "
                "no complete stride (a stride runs from one heel strike to the next)"
            )
        complete &= covered
    lo, hi = lo[complete], hi[complete]
    if lo.size == 0:
        raise NoStrideError(
            f"{bag_path}: no stride from one heel strike on {src[0]} to the next lies within "
            f"the samples of every joint ({', '.join(seas)})"
        )
    # Gaps, per joint; a stride with a gap in any joint it integrates is left out of all of them,
    # so every joint's figures cover the same strides.
    hits: dict[int, list[Gap]] = {}
    for topic, (s, seq, tick) in series.items():
        for gap in find_gaps(topic, s.t, seq, tick):
            for k in strides_touched(gap, lo, hi).tolist():
                hits.setdefault(k, []).append(gap)
    t0 = min(s.t[0] for s, _, _ in series.values())
    gappy = tuple(
        StrideGaps(
            k + 1 + settle,
            float(lo[k] - t0),
            float(hi[k] - t0),
            tuple(
                Gap(g.topic, g.t_before - t0, g.t_after - t0, g.missing, g.held_ticks)
                for g in hits[k]
            ),
        )
        for k in sorted(hits)
    )
    used = np.ones(lo.size, dtype=bool)
    if not include_gaps:
        used[list(hits)] = False
    if not used.any():
        every = list(dict.fromkeys(g for sg in gappy for g in sg.gaps))  # a gap may touch two
        raise NoStrideError(
            f"{bag_path}: all {lo.size} complete stride(s) have a gap in the recording, none is "
            f"reported ({describe(every)}); --include-gaps reports them marked"
        )
    joints: dict[str, JointEnergy] = {}
    for topic, (s, _, _) in series.items():
        joint = _joint_of(topic)
        r, kt, csrc = _constants(joint, provenance)
        out, phases = per_stride(
            s,
            lo[used],
            hi[used],
            phase_stamp=ev_t,
            phase=ev["phase"],
            resistance=r,
            torque_constant=kt,
        )
        start = np.searchsorted(s.t, lo[used], side="left")
        end = np.searchsorted(s.t, hi[used], side="left")
        joints[joint] = JointEnergy(joint, r, kt, csrc, s.t[start], s.t[end], out, phases)
    return BagEnergy(
        bag_path,
        bag_name,
        "ground_truth" if truth else "gait_phase",
        joints,
        messages,
        strides_complete=int(lo.size),
        gappy=gappy,
        include_gaps=include_gaps,
        stride_numbers=tuple((np.flatnonzero(used) + 1 + settle).tolist()),
        ankle_work=tuple(ww.per_stride(ev_t, ev, lo[used], hi[used]))
        if truth and ww.has_work(ev)
        else (),
    )
