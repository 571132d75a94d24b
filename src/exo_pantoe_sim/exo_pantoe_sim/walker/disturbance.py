"""Maximal allowable ground disturbance: a single step-down of height h ahead of the walker.

The walker starts on its limit cycle; its next foot lands h lower (the ground stays at that level
afterwards); it survives if it then takes `steps` further steps without falling or running.
h is swept upward in increments dh until the first failure, then the interval between the last
survivor and that failure is bisected. Survival need not be monotone in h, so the report gives
the first failure of the sweep, not a claim that every larger h fails.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import WalkerParameterError
from .gait import Gait
from .simulate import Simulator, walk


@dataclass(frozen=True)
class DisturbanceResult:
    max_height: float  # largest surviving step-down found (bisection lower bound), per l
    first_failure: float  # the upward sweep's first failing h (per l); inf if none up to h_max
    failure_reason: str | None  # how the walker failed at first_failure
    steps: int
    trials: list[tuple[float, bool, str | None]] = field(default_factory=list)

    def as_dict(self) -> dict[str, object]:
        return {
            "max_height": self.max_height,
            "first_failure": self.first_failure,
            "failure_reason": self.failure_reason,
            "steps": self.steps,
            "trials": [[h, ok, why] for h, ok, why in self.trials],
        }


def survives(sim: Simulator, gait: Gait, height: float, steps: int) -> tuple[bool, str | None]:
    """One trial: step-down `height` at the next heel strike, then `steps` more steps."""
    results = walk(sim, gait.q, gait.v, steps + 1, grounds=[-height])
    last = results[-1]
    if last.failure is not None:
        return False, f"{last.failure} at step {len(results)}"
    return True, None


def max_disturbance(
    gait: Gait,
    *,
    dh: float = 5e-4,
    h_max: float = 0.05,
    tol: float = 2e-5,
    steps: int = 30,
    sim: Simulator | None = None,
) -> DisturbanceResult:
    """Sweep h = dh, 2 dh, ... up to h_max, then bisect to tol below the first failure."""
    if not 0.0 < dh <= h_max:
        raise WalkerParameterError(f"dh must be in (0, h_max = {h_max}], got {dh}")
    if not 0.0 < tol <= dh:
        raise WalkerParameterError(f"tol must be in (0, dh = {dh}], got {tol}")
    if steps < 1:
        raise WalkerParameterError(f"steps must be >= 1, got {steps}")
    if not gait.stable:
        lam = float(np.max(np.abs(gait.eigenvalues)))
        raise WalkerParameterError(
            f"gait must be stable (max |eigenvalue| < 1, got {lam:.3f}): no cycle to return to"
        )
    sim = sim or Simulator(gait.params)
    trials: list[tuple[float, bool, str | None]] = []
    lo, hi, reason = 0.0, float("inf"), None
    n = 1
    while n * dh <= h_max + 1e-12:
        h = n * dh
        ok, why = survives(sim, gait, h, steps)
        trials.append((h, ok, why))
        if not ok:
            hi, reason = h, why
            break
        lo = h
        n += 1
    first_failure = hi
    if hi != float("inf"):
        b_lo, b_hi = lo, hi
        while b_hi - b_lo > tol:
            mid = 0.5 * (b_lo + b_hi)
            ok, why = survives(sim, gait, mid, steps)
            trials.append((mid, ok, why))
            if ok:
                b_lo = mid
            else:
                b_hi = mid
        lo = b_lo
    return DisturbanceResult(lo, first_failure, reason, steps, trials)
