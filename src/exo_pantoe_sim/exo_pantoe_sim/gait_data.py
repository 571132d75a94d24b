"""The normative gait template: one periodic gait cycle built from the packaged data (data/).

Everything here is done once, at load time, in numpy; the result is a `GaitTemplate` of plain
Python lists on a uniform grid of the *template phase* p (0 = heel strike, 1 = next heel strike),
so the per-tick lookups in `wearer.py` need only `int()` and two multiplications per channel.

Sources (data/PROVENANCE.md has the full provenance and trust notes):
- ankle angle: Winter (S2) natural cadence, `normative_gait_winter_natural_2pct.csv`;
- ankle moment, vertical GRF, foot angle: Bovi et al. 2011 (S1) adult natural,
  `normative_gait_bovi2011_adult_natural_1pct.csv`;
- MTP (toe) angle: Oxford Foot Model band (S3), column `mtp_angle_deg` of `normative_gait.csv`.

The template's events are S1's: toe-off at 63.2 % (S1 "Cycle Events"). The angle curves of the
other cohorts are time-warped (piecewise-linear in the cycle, fixed at 0 and 100 %) so that their
own toe-off lands there: Winter's from 65 % (its vertical GRF is 0.006 BW at 64 % and 0 at 66 %),
the OFM band's from 58.5 % (its digitising script). Then each is fitted by a Fourier series
(smooth and periodic, so velocity and acceleration are smooth).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import numpy.typing as npt

from exo_pantoe_sim.wearer_errors import GaitDataError

DATA_DIR = Path(__file__).resolve().parent / "data"

# --- Reference values of the template (S1 unless stated) --------------------------------------
TOE_OFF = 0.632  # S1 Cycle Events, adult natural: ipsilateral foot-off 63.2 %
WINTER_TOE_OFF = 0.65  # S2: vertical GRF 0.006 BW at 64 %, 0 at 66 % (read from the curve)
OFM_TOE_OFF = 0.585  # S3: foot-off 58.5 % in the band's digitising script
REFERENCE_SPEED = 1.22  # m/s, S1 adult natural (71.4 % body height/s at 1.71 m)
REFERENCE_STRIDE_TIME = 2.0 * 60.0 / 110.0  # s, S1 cadence 110 steps/min -> 1.091 s
# Foot-flat / heel-off rule on S1's absolute foot angle (see `_foot_flat_and_heel_off`).
FOOT_FLAT_RATE_DEG_PER_PCT = 0.5

TABLE_SIZE = 2000  # grid points per cycle (0.05 % of the cycle; < 0.6 ms at 1.1 s stride)
ANKLE_HARMONICS = 12
TOE_HARMONICS = 12
TOE_SOFT_FLOOR_DEG = 0.3  # softness of the smooth clip of the toe curve at 0 deg

Array = npt.NDArray[np.float64]


def read_csv(name: str) -> dict[str, Array]:
    """Columns of a packaged CSV as float arrays (empty cells -> NaN)."""
    path = DATA_DIR / name
    try:
        with path.open(newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as exc:
        raise GaitDataError(f"cannot read packaged gait data {path}: {exc}") from exc
    if not rows:
        raise GaitDataError(f"packaged gait data {path} has no rows")
    columns: dict[str, Array] = {}
    for key in rows[0]:
        try:
            columns[key] = np.array(
                [float(r[key]) if r[key] not in ("", None) else math.nan for r in rows]
            )
        except ValueError as exc:
            raise GaitDataError(f"{path}: column {key!r} is not numeric: {exc}") from exc
    return columns


def warp_cycle(p: Array, source_event: float, target_event: float) -> Array:
    """Piecewise-linear warp of cycle fractions: 0 -> 0, source -> target event, 1 -> 1."""
    return np.interp(p, [0.0, source_event, 1.0], [0.0, target_event, 1.0])


def fourier_fit(p: Array, y: Array, harmonics: int) -> Array:
    """Least-squares coefficients [a0, a1, b1, a2, b2, ...] of a period-1 Fourier series."""
    columns = [np.ones_like(p)]
    for n in range(1, harmonics + 1):
        columns += [np.cos(2 * math.pi * n * p), np.sin(2 * math.pi * n * p)]
    coeffs, *_ = np.linalg.lstsq(np.stack(columns, axis=1), y, rcond=None)
    return np.asarray(coeffs, dtype=np.float64)


def fourier_eval(coeffs: Array, p: Array) -> tuple[Array, Array, Array]:
    """Value and first two derivatives (per cycle, per cycle^2) of a fitted series at p."""
    value = np.full_like(p, coeffs[0])
    d1 = np.zeros_like(p)
    d2 = np.zeros_like(p)
    for n in range(1, (len(coeffs) - 1) // 2 + 1):
        a, b = coeffs[2 * n - 1], coeffs[2 * n]
        w = 2 * math.pi * n
        c, s = np.cos(w * p), np.sin(w * p)
        value += a * c + b * s
        d1 += w * (-a * s + b * c)
        d2 += -(w**2) * (a * c + b * s)
    return value, d1, d2


def soft_floor(y: Array, d1: Array, d2: Array, eps: float) -> tuple[Array, Array, Array]:
    """Smooth max(y, 0) (softplus of softness eps) with its derivatives by the chain rule."""
    z = y / eps
    value = eps * np.logaddexp(0.0, z)
    sig = 0.5 * (1.0 + np.tanh(0.5 * z))  # logistic, overflow-free
    return value, sig * d1, sig * d2 + sig * (1.0 - sig) * d1**2 / eps


def _foot_flat_and_heel_off(p: Array, foot_angle_deg: Array) -> tuple[float, float]:
    """FF and HO of the contact model, from S1's absolute foot angle (not published events).

    Rule: the foot is flat while it rotates slower than FOOT_FLAT_RATE_DEG_PER_PCT (0.5 deg per
    % of the cycle, about 45 deg/s at a 1.1 s stride). FF is where the rotation rate first falls
    below it after heel strike, HO where it rises above it again (linear interpolation between
    the 1 % samples). With S1's curve this gives FF 8.3 % and HO 38.8 %: inside the textbook
    windows FF 8-10 % and HO 30-40 % of normative_gait.md (low trust there).
    """
    rate = np.abs(np.diff(foot_angle_deg)) / (np.diff(p) * 100.0)  # deg per %
    mid = 0.5 * (p[1:] + p[:-1])
    slow = rate < FOOT_FLAT_RATE_DEG_PER_PCT
    first = int(np.argmax(slow))
    last = first + int(np.argmax(~slow[first:]))
    if not slow[first] or last == first:
        raise GaitDataError("S1 foot angle has no foot-flat plateau at the stated rate")

    def cross(i: int) -> float:  # threshold crossing between mid[i-1] and mid[i]
        r0, r1 = rate[i - 1], rate[i]
        frac = (FOOT_FLAT_RATE_DEG_PER_PCT - r0) / (r1 - r0)
        return float(mid[i - 1] + frac * (mid[i] - mid[i - 1]))

    return cross(first), cross(last)


@dataclass(frozen=True)
class GaitTemplate:
    """One normative gait cycle on a uniform grid of the template phase p in [0, 1].

    Each list has TABLE_SIZE + 1 entries (the last repeats the first, for interpolation).
    Angle derivatives are per cycle (d/dp), not per second. Event phases are fractions of p.
    """

    size: int
    ankle: tuple[list[float], list[float], list[float]]  # rad, rad/cycle, rad/cycle^2
    toe: tuple[list[float], list[float], list[float]]
    ankle_moment: list[float]  # N m/kg, + plantarflexor (S1)
    vertical_grf: list[float]  # body weights (S1, tail corrected to end at TOE_OFF)
    foot_flat: float
    mid_stance: float
    heel_off: float
    toe_off: float
    ankle_fit_rms_deg: float  # residual of the Fourier fit at the data points
    toe_fit_rms_deg: float


def _angle_table(
    p_data: Array, deg: Array, harmonics: int, soft_floor_deg: float | None
) -> tuple[tuple[list[float], list[float], list[float]], float]:
    coeffs = fourier_fit(p_data, deg, harmonics)
    fitted, _, _ = fourier_eval(coeffs, p_data)
    rms = float(np.sqrt(np.mean((fitted - deg) ** 2)))
    grid = np.arange(TABLE_SIZE + 1) / TABLE_SIZE
    v, d1, d2 = fourier_eval(coeffs, grid)
    if soft_floor_deg is not None:
        v, d1, d2 = soft_floor(v, d1, d2, soft_floor_deg)
    k = math.pi / 180.0
    return ((v * k).tolist(), (d1 * k).tolist(), (d2 * k).tolist()), rms


def _grf_table(p: Array, grf: Array) -> list[float]:
    """S1's mean vertical GRF, its tail brought to 0 exactly at TOE_OFF.

    The mean curve is still 0.027 BW at S1's published toe-off (63.2 %; it is smeared by the
    2 % SD of toe-off across strides). We subtract a ramp growing linearly from 0 at heel strike
    to that value at TOE_OFF (it lowers the second peak by 0.021 BW) and set the swing to 0, so
    that the contact model unloads exactly at the published event.
    """
    grid = np.arange(TABLE_SIZE + 1) / TABLE_SIZE
    g = np.interp(grid, p, grf)
    g_to = float(np.interp(TOE_OFF, p, grf))
    g = np.where(grid < TOE_OFF, g - g_to * grid / TOE_OFF, 0.0)
    return np.clip(g, 0.0, None).tolist()


def _mid_stance(grf_table: list[float]) -> float:
    """The valley of the model's vertical GRF between its two peaks (a grid node)."""
    g = np.asarray(grf_table)
    n = len(g) - 1
    grid = np.arange(n + 1) / n
    stance = grid < TOE_OFF
    first_peak = int(np.argmax(np.where(grid < 0.25, g, -1.0)))
    second_peak = int(np.argmax(np.where((grid > 0.35) & stance, g, -1.0)))
    valley = first_peak + int(np.argmin(g[first_peak : second_peak + 1]))
    return float(grid[valley])


@lru_cache(maxsize=1)
def load_template() -> GaitTemplate:
    """Build the template from the packaged data (cached: done once per process)."""
    winter = read_csv("normative_gait_winter_natural_2pct.csv")
    bovi = read_csv("normative_gait_bovi2011_adult_natural_1pct.csv")
    main = read_csv("normative_gait.csv")

    p_w = winter["gait_cycle_pct"] / 100.0
    ankle, ankle_rms = _angle_table(
        warp_cycle(p_w, WINTER_TOE_OFF, TOE_OFF), winter["ankle_angle_deg"], ANKLE_HARMONICS, None
    )

    p_m = main["gait_cycle_pct"] / 100.0
    ok = (p_m < 1.0) & np.isfinite(main["mtp_angle_deg"])  # 100 % duplicates the cycle start
    toe, toe_rms = _angle_table(
        warp_cycle(p_m[ok], OFM_TOE_OFF, TOE_OFF),
        main["mtp_angle_deg"][ok],
        TOE_HARMONICS,
        TOE_SOFT_FLOOR_DEG,
    )

    p_b = bovi["gait_cycle_pct"] / 100.0
    grid = np.arange(TABLE_SIZE + 1) / TABLE_SIZE
    # Row 100 % is not equal to row 0 % in S1's moment; use 0..99 % and close the cycle.
    p_cyc = np.append(p_b[:-1], 1.0)
    moment_cyc = np.append(bovi["ankle_moment_nm_per_kg"][:-1], bovi["ankle_moment_nm_per_kg"][0])
    moment = np.interp(grid, p_cyc, moment_cyc).tolist()
    grf = _grf_table(p_b, bovi["vertical_grf_bw"])

    foot_flat, heel_off = _foot_flat_and_heel_off(p_b, bovi["foot_sagittal_angle_deg"])
    mid_stance = _mid_stance(grf)
    if not 0.0 < foot_flat < mid_stance < heel_off < TOE_OFF:
        raise GaitDataError(
            f"template events out of order: FF {foot_flat:.3f}, MS {mid_stance:.3f}, "
            f"HO {heel_off:.3f}, TO {TOE_OFF:.3f}"
        )
    return GaitTemplate(
        size=TABLE_SIZE,
        ankle=ankle,
        toe=toe,
        ankle_moment=moment,
        vertical_grf=grf,
        foot_flat=foot_flat,
        mid_stance=mid_stance,
        heel_off=heel_off,
        toe_off=TOE_OFF,
        ankle_fit_rms_deg=ankle_rms,
        toe_fit_rms_deg=toe_rms,
    )
