"""Detector inputs and ground truth from the simulated wearer (exo_pantoe_sim) at a fixed rate.

The true loads and the intended ankle angle are computed once per (speed, schedule, seed) and
reused for every noise level and sensor set; sensor noise comes from the simulator's own
FootSensorModel with zero offsets (the HAL calibrates the offsets away before the detector
sees them).
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from exo_pantoe_control.gait_phase.detector import DetectorInput
from exo_pantoe_control.gait_phase.events import Event
from exo_pantoe_sim.foot import FootSensorModel, FootSensorParams
from exo_pantoe_sim.wearer import Wearer, WearerParams

ANGLE_NOISE = math.radians(0.05)  # encoder + linkage: small next to the 0.5 deg FF margin


@dataclass
class TrueWalk:
    times: list[float]
    heel: list[float]
    forefoot: list[float]
    toe: list[float]
    ankle: list[float]
    truth: list[tuple[Event, float]]  # strides 1.. (stride 0 starts in stance at t = 0)
    body_mass: float
    strides: int


def true_walk(
    strides: int,
    *,
    speed: float = 1.1,
    schedule: tuple[tuple[float, float], ...] = (),
    seed: int = 1,
    rate_hz: float = 1000.0,
    body_mass: float = 75.0,
) -> TrueWalk:
    w = Wearer(WearerParams(body_mass=body_mass, speed=speed, speed_schedule=schedule), seed)
    end = w.stride_start(strides + 1) + 0.05
    n = int(end * rate_hz)
    out = TrueWalk([], [], [], [], [], [], body_mass, strides)
    for i in range(n):
        t = i / rate_hz
        s = w.state(t)
        out.times.append(t)
        out.heel.append(s.heel_load)
        out.forefoot.append(s.forefoot_load)
        out.toe.append(s.toe_load)
        out.ankle.append(s.ankle_angle)
    for k in range(1, strides + 1):
        for ev, te in w.event_times(k).items():
            out.truth.append((ev, te))
    out.truth.append((Event.HS, w.stride_start(strides + 1)))
    return out


def inputs(
    walk: TrueWalk, sensor_set: str, noise_scale: float = 1.0, seed: int = 7
) -> list[DetectorInput]:
    model = FootSensorModel(
        FootSensorParams(
            sensor_set=sensor_set,
            noise_scale=noise_scale,
            heel_offset_n=0.0,
            forefoot_offset_n=0.0,
            toe_offset_n=0.0,
            load_cell_offset_n=0.0,
        ),
        seed,
    )
    rng = random.Random(seed + 1)
    out = []
    for i, t in enumerate(walk.times):
        r = model.measure_loads(walk.heel[i], walk.forefoot[i], walk.toe[i])
        out.append(
            DetectorInput(
                time=t,
                tick=i,
                heel=r.heel_force,
                forefoot=r.forefoot_force,
                toe=r.toe_force,
                vertical_load=r.vertical_load,
                ankle_angle=walk.ankle[i] + rng.gauss(0.0, ANGLE_NOISE),
            )
        )
    return out
