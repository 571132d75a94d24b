"""The ankle defaults follow from the normative curves shipped with the simulator: the
quasi-stiffness per kg of impedance_references.md and a least-squares equilibrium angle."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

import exo_pantoe_sim
from exo_pantoe_control.impedance.params import ANKLE_TABLE

DATA = Path(exo_pantoe_sim.__file__).resolve().parent / "data" / "normative_gait.csv"
# Phase windows in % of the cycle (FF 10, MS 30, HO 42, TO 62: see docs/controllers.md).
WINDOWS = {"mid_stance": (10, 30), "terminal_stance": (30, 42), "push_off": (42, 62)}


def _curves() -> list[tuple[float, float, float]]:
    rows = []
    with DATA.open() as f:
        for r in csv.DictReader(f):
            if r["ankle_angle_deg"] and r["ankle_moment_nm_per_kg"]:
                rows.append(
                    (
                        float(r["gait_cycle_pct"]),
                        math.radians(float(r["ankle_angle_deg"])),
                        float(r["ankle_moment_nm_per_kg"]),
                    )
                )
    return rows


@pytest.mark.parametrize("phase", sorted(WINDOWS))
def test_equilibrium_angle_is_the_fit(phase: str) -> None:
    k, _, theta_eq, _ = ANKLE_TABLE[phase]
    lo, hi = WINDOWS[phase]
    pts = [(a, m) for p, a, m in _curves() if lo <= p <= hi]
    fit = sum(m / k + a for a, m in pts) / len(pts)  # argmin sum (k (eq - a) - m)^2
    assert theta_eq == pytest.approx(fit, abs=0.003)


def test_quasi_stiffness_per_kg() -> None:
    assert ANKLE_TABLE["mid_stance"][0] == 5.1  # impedance_references.md, mid-stance
    assert ANKLE_TABLE["push_off"][0] == 2.2  # push-off
    # Sanity: the push-off fit plantarflexes (16-20 deg in the prosthesis tables), inside ROM.
    assert math.radians(16.0) < ANKLE_TABLE["push_off"][2] < math.radians(27.0)


def test_default_law_reproduces_the_normative_moment_shape() -> None:
    """At the normative angles the default table (assistance 1) gives the normative moment
    within 0.25 N m/kg over FF..TO (it is an impedance fit, not a replay)."""
    for phase, (lo, hi) in WINDOWS.items():
        k, _, eq, _ = ANKLE_TABLE[phase]
        for p, a, m in _curves():
            if lo <= p <= hi:
                assert abs(k * (eq - a) - m) < 0.25, (phase, p)
