"""Compare detected events with ground truth: timing errors, missed and false detections.

Pure and used by the benchmark and tests; a user with a ground-truth recording (the simulator's
/exo/sim/ground_truth) gets the same figures for a bag.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .detector import DetectedEvent
from .events import Event


@dataclass
class EventScore:
    stamp_errors: list[float] = field(default_factory=list)  # attributed - true [s]
    detect_errors: list[float] = field(default_factory=list)  # recognised - true [s]
    truth: int = 0
    missed: int = 0
    false: int = 0

    def summary(self) -> dict[str, float]:
        def q(xs: list[float], p: float) -> float:
            return float(np.percentile(np.abs(xs), p)) if xs else float("nan")

        return {
            "n": float(self.truth),
            "stamp_median": q(self.stamp_errors, 50),
            "stamp_p95": q(self.stamp_errors, 95),
            "detect_median": q(self.detect_errors, 50),
            "detect_p95": q(self.detect_errors, 95),
            "stamp_bias": float(np.median(self.stamp_errors))
            if self.stamp_errors
            else float("nan"),
            "missed": float(self.missed),
            "false": float(self.false),
        }


def score(
    detected: Sequence[DetectedEvent],
    truth: Sequence[tuple[Event, float]],
    window: float = 0.15,
) -> dict[Event, EventScore]:
    """Greedy one-to-one matching per event type within +-window of the true time."""
    out: dict[Event, EventScore] = {}
    for ev in (Event.HS, Event.FF, Event.MS, Event.HO, Event.TO):
        sc = EventScore()
        true_t = sorted(t for e, t in truth if e == ev)
        dets = sorted((d for d in detected if d.event == ev), key=lambda d: d.time)
        used = [False] * len(dets)
        sc.truth = len(true_t)
        for tt in true_t:
            best, best_err = -1, window
            for i, d in enumerate(dets):
                if not used[i] and abs(d.time - tt) <= best_err:
                    best, best_err = i, abs(d.time - tt)
            if best < 0:
                sc.missed += 1
                continue
            used[best] = True
            sc.stamp_errors.append(dets[best].time - tt)
            sc.detect_errors.append(dets[best].detected_time - tt)
        sc.false = used.count(False)
        out[ev] = sc
    return out
