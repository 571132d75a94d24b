"""Foot contact model (true heel / forefoot / toe loads) and the foot-sole sensor model.

Contact model (noise-free, used for the ground truth). The vertical GRF is split between three
regions by a centre-of-pressure (CoP) progression along the foot, with the regions in contact
switching at the template's events (gait_data.GaitTemplate):
- HS -> FF: heel only. All load on the heel; the CoP moves from the heel-strike point to the
  heel sensor.
- FF -> HO: heel and forefoot. The CoP moves linearly from the heel sensor to the forefoot
  sensor; the load splits by the lever rule, so the forefoot load rises from 0 at FF and the
  heel load falls to 0 at HO.
- HO -> TO: forefoot and toe. The CoP moves linearly from the forefoot sensor towards the toe
  sensor (TOE_OFF_COP_FRACTION of the way at TO); the toe load rises from 0 at HO; all loads
  reach 0 at TO with the GRF.
- swing: no load, CoP undefined (NaN).
FF and HO come from S1's foot-angle plateau (gait_data._foot_flat_and_heel_off), MS from the
GRF valley, TO from S1's published toe-off; they are not published contact events.

Geometry: Table I of the paper (foot 265 mm, forefoot (toe segment) 79 mm, ankle 68 mm from the
heel end, so the toe joint sits 186 mm from the heel end). The sensor positions are our
assumption (heel pad centre, metatarsal heads just behind the toe joint, hallux pad).
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

from exo_pantoe_control.hardware.backend import FootReading
from exo_pantoe_sim.wearer_errors import WearerParameterError

if TYPE_CHECKING:  # wearer.py imports this module: type-only import avoids the cycle
    from exo_pantoe_sim.wearer import WearerState

# Table I of the paper [m]
FOOT_LENGTH = 0.265
TOE_SEGMENT_LENGTH = 0.079  # "length of the forefoot L2": the part distal to the toe joint
ANKLE_FROM_HEEL = 0.068
ANKLE_HEIGHT = 0.083
TOE_JOINT_FROM_HEEL = FOOT_LENGTH - TOE_SEGMENT_LENGTH  # 0.186 m

# Contact model (our assumptions) [m from the heel end]
COP_AT_HEEL_STRIKE = 0.020
HEEL_SENSOR = 0.030
FOREFOOT_SENSOR = 0.170
TOE_SENSOR = 0.230
TOE_OFF_COP_FRACTION = 0.8  # CoP at TO: 80 % of the way from forefoot to toe sensor (0.218 m)

SENSOR_SETS = ("fsr3", "load_cell", "fsr3+load_cell")


def contact_split(
    p: float, foot_flat: float, heel_off: float, toe_off: float, region: int | None = None
) -> tuple[float, float, float, float]:
    """(CoP [m], heel, forefoot, toe share of the vertical load) at template phase p in [0, 1).

    `region` (0 heel only, 1 heel + forefoot, 2 forefoot + toe, 3 swing) overrides the region
    p falls in: the wearer passes the one its exact event times give, so that at an event's
    tick the loads agree with the reported phase despite rounding in p.
    """
    if region is None:
        region = 0 if p < foot_flat else 1 if p < heel_off else 2 if p < toe_off else 3
    if region == 0:
        s = min(max(p / foot_flat, 0.0), 1.0)
        return COP_AT_HEEL_STRIKE + s * (HEEL_SENSOR - COP_AT_HEEL_STRIKE), 1.0, 0.0, 0.0
    if region == 1:
        s = min(max((p - foot_flat) / (heel_off - foot_flat), 0.0), 1.0)
        return HEEL_SENSOR + s * (FOREFOOT_SENSOR - HEEL_SENSOR), 1.0 - s, s, 0.0
    if region == 2:
        s = TOE_OFF_COP_FRACTION * min(max((p - heel_off) / (toe_off - heel_off), 0.0), 1.0)
        return FOREFOOT_SENSOR + s * (TOE_SENSOR - FOREFOOT_SENSOR), 0.0, 1.0 - s, s
    return math.nan, 0.0, 0.0, 0.0


@dataclass(frozen=True)
class FootSensorParams:
    """Foot-sole sensors. Forces in N; noise is white Gaussian with the stated SD x noise_scale.

    sensor_set: "fsr3" (heel/forefoot/toe FSRs; vertical_load = their sum, as DESIGN.md allows),
    "load_cell" (only a total vertical load; the FSR fields are NaN), or "fsr3+load_cell".
    Readings are raw: each sensor adds its zero offset (the HAL calibrates it away) and clips at
    its saturation. The conditioning is modelled linear around zero, so an unloaded sensor can
    read slightly negative (offset + noise); only the upper saturation is modelled.
    Defaults are assumptions: an FSR conditioned to ~3 N RMS noise and 1000 N full scale (so a
    75 kg walker's ~0.85 kN heel peak does not saturate), a load cell of 2 N noise, 3 kN range.
    """

    sensor_set: str = "fsr3"
    noise_scale: float = 1.0
    fsr_noise_n: float = 3.0
    fsr_saturation_n: float = 1000.0
    load_cell_noise_n: float = 2.0
    load_cell_saturation_n: float = 3000.0
    heel_offset_n: float = 4.0
    forefoot_offset_n: float = -3.0
    toe_offset_n: float = 2.0
    load_cell_offset_n: float = 5.0

    def __post_init__(self) -> None:
        if self.sensor_set not in SENSOR_SETS:
            raise WearerParameterError(
                f"sensor_set must be one of {SENSOR_SETS}, got {self.sensor_set!r}"
            )
        _check(self, "noise_scale", 0.0, 20.0)
        _check(self, "fsr_noise_n", 0.0, 200.0)
        _check(self, "load_cell_noise_n", 0.0, 200.0)
        _check(self, "fsr_saturation_n", 1.0, 1.0e5)
        _check(self, "load_cell_saturation_n", 1.0, 1.0e5)
        for name in ("heel_offset_n", "forefoot_offset_n", "toe_offset_n", "load_cell_offset_n"):
            _check(self, name, -500.0, 500.0)

    @classmethod
    def from_mapping(cls, m: Mapping[str, Any]) -> FootSensorParams:
        """Build from a parameter mapping (unknown keys and bad values raise, naming the key)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(m) - known)
        if unknown:
            raise WearerParameterError(
                f"unknown foot sensor parameter(s) {unknown}; allowed: {sorted(known)}"
            )
        kwargs: dict[str, Any] = {}
        for key, value in m.items():
            if key == "sensor_set":
                kwargs[key] = str(value)
            else:
                kwargs[key] = _as_float(key, value)
        return cls(**kwargs)


def _as_float(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise WearerParameterError(f"{name} must be a number, got {value!r}")
    return float(value)


def _check(obj: object, name: str, lo: float, hi: float) -> None:
    value = getattr(obj, name)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise WearerParameterError(f"{name} must be a number in [{lo}, {hi}], got {value!r}")
    if not (math.isfinite(value) and lo <= value <= hi):
        raise WearerParameterError(f"{name} must be in [{lo}, {hi}], got {value!r}")


class FootSensorModel:
    """Turns the wearer's true loads into raw sensor readings (seeded, deterministic)."""

    def __init__(self, params: FootSensorParams, seed: int) -> None:
        self.params = params
        self._rng = random.Random(seed)
        self._fsr = params.sensor_set in ("fsr3", "fsr3+load_cell")
        self._cell = params.sensor_set in ("load_cell", "fsr3+load_cell")
        self._fsr_sd = params.fsr_noise_n * params.noise_scale
        self._cell_sd = params.load_cell_noise_n * params.noise_scale

    def measure(self, state: WearerState) -> FootReading:
        """Raw readings for the wearer's true loads now (one noise draw per sensor per call)."""
        return self.measure_loads(state.heel_load, state.forefoot_load, state.toe_load)

    def measure_loads(self, heel: float, forefoot: float, toe: float) -> FootReading:
        """Raw readings for these true region loads [N]."""
        p = self.params
        nan = math.nan
        h = f = t = nan
        total = nan
        if self._fsr:  # each FSR: load + offset + noise, saturated (draws: heel, forefoot, toe)
            gauss, sd, sat = self._rng.gauss, self._fsr_sd, p.fsr_saturation_n
            h = min(heel + p.heel_offset_n + gauss(0.0, sd), sat)
            f = min(forefoot + p.forefoot_offset_n + gauss(0.0, sd), sat)
            t = min(toe + p.toe_offset_n + gauss(0.0, sd), sat)
            total = h + f + t
        if self._cell:
            total = min(
                heel + forefoot + toe + p.load_cell_offset_n + self._rng.gauss(0.0, self._cell_sd),
                p.load_cell_saturation_n,
            )
        return FootReading(heel_force=h, forefoot_force=f, toe_force=t, vertical_load=total)
