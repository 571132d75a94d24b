"""Within-stride time base of the wearer: the phase clock and the toe-off warp (pure math).

- `hermite(s, m0, m1)`: stride phase u(s) for the time fraction s, a cubic with u(0) = 0,
  u(1) = 1 and end slopes m0, m1 (chosen by the wearer so the phase rate is continuous across
  heel strikes).
- `warp_g(u)`: g(u) = sin(2 pi u)/2 - sin(4 pi u)/4, zero and flat at u = 0 and 1; the template
  phase is p = u + c g(u), monotonic for |c| < 1/(2 pi) (WARP_LIMIT keeps a margin).
- `solve_monotone`: safeguarded Newton for inverting either (exact event times).
"""

from __future__ import annotations

import math
from collections.abc import Callable

WARP_LIMIT = 0.15  # |c| < 1 / max|g'| = 1 / (2 pi) keeps the phase warp monotonic
_TWO_PI = 2.0 * math.pi
_FOUR_PI = 4.0 * math.pi


def warp_g(u: float) -> tuple[float, float, float]:
    """g(u) = sin(2 pi u)/2 - sin(4 pi u)/4 and its derivatives: 0 and flat at u = 0 and 1."""
    s2, c2 = math.sin(_TWO_PI * u), math.cos(_TWO_PI * u)
    s4, c4 = math.sin(_FOUR_PI * u), math.cos(_FOUR_PI * u)
    return (
        0.5 * s2 - 0.25 * s4,
        math.pi * (c2 - c4),
        2.0 * math.pi**2 * (2.0 * s4 - s2),
    )


def hermite(s: float, m0: float, m1: float) -> tuple[float, float, float]:
    """u(s), du/ds, d2u/ds2 of the cubic with u(0)=0, u(1)=1, u'(0)=m0, u'(1)=m1."""
    s2 = s * s
    u = m0 * (s2 * s - 2.0 * s2 + s) + (3.0 * s2 - 2.0 * s2 * s) + m1 * (s2 * s - s2)
    du = m0 * (3.0 * s2 - 4.0 * s + 1.0) + 6.0 * (s - s2) + m1 * (3.0 * s2 - 2.0 * s)
    ddu = m0 * (6.0 * s - 4.0) + (6.0 - 12.0 * s) + m1 * (6.0 * s - 2.0)
    return u, du, ddu


def solve_monotone(f: Callable[[float], tuple[float, float]], target: float) -> float:
    """x in [0, 1] with f(x)[0] == target, for f monotone increasing returning (value, slope)."""
    lo, hi, x = 0.0, 1.0, target
    for _ in range(60):
        value, slope = f(x)
        err = value - target
        if abs(err) < 1e-14:
            return x
        if err > 0.0:
            hi = x
        else:
            lo = x
        x_new = x - err / slope if slope > 0.0 else 0.5 * (lo + hi)
        x = x_new if lo < x_new < hi else 0.5 * (lo + hi)
    return x
