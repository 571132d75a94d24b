"""The wearer's and the device's mechanical work at the ankle per stride, from the ground truth.

A dynamic-wearer bag's `/exo/sim/ground_truth` carries running work integrals (booked with
the mid-step velocity by the body's energy books; SimGroundTruth). Per stride (heel strike to
heel strike) the tick-to-tick increments give the positive work (sum of the positive
increments), the negative work and the net; the device's share is its positive ankle work over
the device's and the wearer's together. The guide's work (its three axes) is reported beside
them: it is what the body was given from outside. These are mechanical works [J]; the battery
energy of the device is a different quantity (analysis/energy.py) and is never added to them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

DEVICE = "work_device_ankle"
WEARER = "work_exo_ankle"
GUIDE = ("work_guide_x", "work_guide_z", "work_guide_pitch")
FIELDS = (DEVICE, WEARER, *GUIDE)


@dataclass(frozen=True)
class AnkleWork:
    """One stride's ankle work [J]."""

    device_positive: float
    device_negative: float
    wearer_positive: float
    wearer_negative: float
    guide_net: float
    guide_absolute: float  # sum of |increments| over the axes

    @property
    def device_net(self) -> float:
        return self.device_positive + self.device_negative

    @property
    def wearer_net(self) -> float:
        return self.wearer_positive + self.wearer_negative

    @property
    def device_share(self) -> float:
        """Device positive / (device + wearer positive) [-] (NaN when neither does work)."""
        total = self.device_positive + self.wearer_positive
        return self.device_positive / total if total > 0.0 else float("nan")


def has_work(truth: np.ndarray) -> bool:
    """Whether this ground truth carries the body's work integrals (a dynamic-wearer bag)."""
    names = truth.dtype.names or ()
    return all(f in names for f in FIELDS) and bool(np.isfinite(truth[DEVICE]).any())


def per_stride(t: np.ndarray, truth: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[AnkleWork]:
    """AnkleWork per stride [lo_k, hi_k) [s] of the ground truth sampled at times `t` [s]."""
    start = np.searchsorted(t, lo, side="left")
    end = np.searchsorted(t, hi, side="left")
    out = []
    for a, b in zip(start.tolist(), end.tolist(), strict=True):

        def parts(field: str, a: int = a, b: int = b) -> tuple[float, float]:
            d = np.diff(truth[field][a : b + 1])
            return float(d[d > 0].sum()), float(d[d < 0].sum())

        dp, dn = parts(DEVICE)
        wp, wn = parts(WEARER)
        guide = [np.diff(truth[f][a : b + 1]) for f in GUIDE]
        out.append(
            AnkleWork(
                dp,
                dn,
                wp,
                wn,
                float(sum(g.sum() for g in guide)),
                float(sum(np.abs(g).sum() for g in guide)),
            )
        )
    return out


def format_rows(name: str, strides: list[AnkleWork], numbers: Sequence[int] = ()) -> str:
    """The wearer's figures of one bag, one line per stride (numbered by `numbers`, default
    1, 2, ...) and their mean."""
    head = (
        f"{name}: ankle mechanical work per stride [J] (ground truth; battery energy is above)\n"
        "stride | device + | device - | device net | wearer + | wearer - | wearer net | "
        "device share | guide net | guide |work|"
    )
    lines = [head]
    labels = [str(k) for k in (numbers or range(1, len(strides) + 1))]
    if strides:
        mean = AnkleWork(
            *(
                float(np.mean([getattr(w, f) for w in strides]))
                for f in AnkleWork.__dataclass_fields__
            )
        )
        strides, labels = [*strides, mean], [*labels, "mean"]
    for label, w in zip(labels, strides, strict=True):
        lines.append(
            f"{label:>6} | {w.device_positive:8.3f} | {w.device_negative:8.3f} | "
            f"{w.device_net:10.3f} | {w.wearer_positive:8.3f} | {w.wearer_negative:8.3f} | "
            f"{w.wearer_net:10.3f} | {w.device_share:12.3f} | {w.guide_net:9.3f} | "
            f"{w.guide_absolute:11.3f}"
        )
    return "\n".join(lines)
