"""Finding a gait far from a known one: natural-parameter continuation from the defaults."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from .errors import GaitNotFoundError
from .gait import Gait, default_guess, find_gait
from .kinematics import FloatArray
from .params import WalkerParams, simplest_walker


def _anchor(foot: str) -> tuple[WalkerParams, FloatArray]:
    if foot == "point":
        p = simplest_walker()
        return p, default_guess(p)
    p = WalkerParams(foot=foot)  # type: ignore[arg-type]
    return p, default_guess(p)


def _numeric(p: WalkerParams) -> dict[str, float]:
    values = {f.name: getattr(p, f.name) for f in fields(p)}
    return {
        k: float(v)
        for k, v in values.items()
        if isinstance(v, int | float) and not isinstance(v, bool)
    }


def continue_gait(
    target: WalkerParams,
    start: WalkerParams,
    z0: FloatArray,
    *,
    steps: int = 8,
    rtol: float = 1e-10,
    tol: float = 1e-10,
) -> Gait:
    """Move every numeric parameter linearly from start to target, Newton at each stage."""
    a, b = _numeric(start), _numeric(target)
    z = np.array(z0, dtype=float)
    gait: Gait | None = None
    for s in np.linspace(0.0, 1.0, steps + 1)[1:] if steps > 0 else [1.0]:
        values = {k: a[k] + float(s) * (b[k] - a[k]) for k in a}
        p = target.with_(**values) if s < 1.0 else target
        gait = find_gait(p, guess=z, rtol=rtol, tol=tol, central=False)
        z = gait.z
    if gait is None:  # pragma: no cover - steps >= 0 always runs the loop once
        raise GaitNotFoundError("no continuation stage ran")
    return gait


def find_gait_anywhere(
    params: WalkerParams, guess: FloatArray | None = None, rtol: float = 1e-10, steps: int = 8
) -> Gait:
    """Newton from the guess; if that fails, continuation from the default walker of that foot."""
    try:
        return find_gait(params, guess=guess, rtol=rtol)
    except GaitNotFoundError as first:
        start, z0 = _anchor(params.foot)
        try:
            return continue_gait(params, start, z0, steps=steps, rtol=rtol)
        except GaitNotFoundError as second:
            raise GaitNotFoundError(
                f"{first}; continuation from the defaults: {second}"
            ) from second
