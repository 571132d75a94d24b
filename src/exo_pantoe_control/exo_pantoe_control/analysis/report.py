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
from .energy import METRICS, PEAKS, JointSeries, interval_metrics, sample_peaks
from .errors import AnalysisError, ForeignBagError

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
    stride_start: np.ndarray  # [s]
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


@dataclass
class BagEnergy:
    path: Path
    name: str
    source: str  # "gait_phase" | "ground_truth"
    joints: dict[str, JointEnergy]
    messages: int  # messages decoded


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


def _series(arr: np.ndarray) -> JointSeries:
    """Contiguous columns (read once from the wide records), in stamp order."""
    stamp = arr["stamp_ns"]
    order = None if np.all(stamp[1:] >= stamp[:-1]) else np.argsort(stamp, kind="stable")

    def col(name: str) -> np.ndarray:
        c = np.ascontiguousarray(arr[name], dtype=np.float64)
        return c if order is None else c[order]

    return JointSeries(
        t=col("stamp_ns") * 1e-9,
        bus_voltage=col("bus_voltage"),
        bus_current=col("bus_current"),
        motor_voltage=col("motor_voltage"),
        motor_current=col("motor_current"),
        motor_velocity=col("motor_velocity"),
        joint_velocity=col("joint_velocity"),
        joint_torque=col("joint_torque"),
    )


def per_stride(
    series: JointSeries,
    strikes: np.ndarray,
    *,
    phase_stamp: np.ndarray,
    phase: np.ndarray,
    resistance: float,
    torque_constant: float,
) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
    """(boundary sample indices, per-stride metrics, per-stride-per-phase metrics)."""
    t = series.t
    b = st.boundaries(t, strikes)
    n = b.size - 1
    if n < 1:
        return b, {}, {}
    m = interval_metrics(series, resistance, torque_constant)
    end = np.arange(1, t.size)  # interval k-1 ends at sample k
    stride = np.searchsorted(b, end, side="left") - 1
    inside = (stride >= 0) & (stride < n)
    labels = st.phase_labels(t, phase_stamp, phase)[1:]
    key = stride[inside] * N_PHASES + labels[inside]
    out: dict[str, np.ndarray] = {}
    phases: dict[str, np.ndarray] = {}
    for name in METRICS:
        c = np.concatenate(([0.0], np.cumsum(m[name])))
        out[name] = c[b[1:]] - c[b[:-1]]
        phases[name] = np.bincount(key, weights=m[name][inside], minlength=n * N_PHASES).reshape(
            n, N_PHASES
        )
    peaks = sample_peaks(series)
    # runs of equal (stride, phase) in time order: max per run, then per key (few runs)
    run = np.flatnonzero(np.diff(key)) + 1
    run_start = np.concatenate(([0], run))
    for name in PEAKS:
        v = peaks[name][: b[-1] + 1]
        out[name] = np.maximum.reduceat(v, b[:-1] + 1)
        ph = np.full(n * N_PHASES, np.nan)
        vals = peaks[name][1:][inside]
        if vals.size:
            np.fmax.at(ph, key[run_start], np.maximum.reduceat(vals, run_start))
        phases[name] = ph.reshape(n, N_PHASES)
    return b, out, phases


def analyse(path: str | Path, truth: bool = False) -> BagEnergy:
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
        ev = decoded[src[0]]
        messages = int(ev.size)
        ev_t = ev["stamp_ns"] * 1e-9
        if truth:
            strikes = st.heel_strikes_from_truth(ev_t, ev["event"])
        else:
            strikes = st.heel_strikes_from_phase(ev_t, ev["last_event"], ev["last_event_time"])
        joints: dict[str, JointEnergy] = {}
        for topic in seas:
            arr = decoded.pop(topic)
            messages += int(arr.size)
            joint = _joint_of(topic)
            r, kt, csrc = _constants(joint, bag.provenance)
            series = _series(arr)
            b, out, phases = per_stride(
                series,
                strikes,
                phase_stamp=ev_t,
                phase=ev["phase"],
                resistance=r,
                torque_constant=kt,
            )
            if b.size < 2:
                raise AnalysisError(
                    f"{bag.path}: {len(strikes)} heel strike(s) on {src[0]} within {topic}: "
                    "no complete stride (a stride runs from one heel strike to the next)"
                )
            joints[joint] = JointEnergy(
                joint, r, kt, csrc, series.t[b[:-1]], series.t[b[1:]], out, phases
            )
        return BagEnergy(
            bag.path, bag.name, "ground_truth" if truth else "gait_phase", joints, messages
        )
