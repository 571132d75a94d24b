"""The SEA's sensors as a real driver would report them: raw, with zero offsets, noise and
quantisation (seeded). The HAL's calibration removes the offsets; nothing here knows about it.

* Encoder: integer counts of `counts_per_rev` per revolution plus a power-up offset; the
  velocity is the count difference over the last write interval (what a driver computes).
* Spring-deflection sensor: deflection + zero offset + Gaussian noise, quantised to the
  device's `deflection_resolution`.
* Current sensor: winding current (mean over the last interval) + offset + Gaussian noise.
* Bus voltage: the battery is ideal at its nominal voltage (docs/device.md); bus current as the
  plant computed it (driver loss included), with the current sensor's relative noise.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from exo_pantoe_control.device import JointDescription
from exo_pantoe_control.hardware.backend import RawJointReading
from exo_pantoe_sim.sea import SeaPlant

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class SensorParams:
    """Sensor imperfections of one joint (SI). `noise_scale` multiplies every noise level."""

    encoder_offset_counts: int = 0
    deflection_offset: float = 0.0  # [m]
    deflection_noise: float = 2.0e-6  # standard deviation [m]
    current_offset: float = 0.0  # [A]
    current_noise: float = 0.01  # standard deviation [A]
    noise_scale: float = 1.0


# Offsets differ per joint so that a calibration bug that swaps joints shows.
DEFAULT_SENSORS = {
    "ankle": SensorParams(
        encoder_offset_counts=12_345, deflection_offset=3.0e-4, current_offset=0.020
    ),
    "toe": SensorParams(
        encoder_offset_counts=-4_321, deflection_offset=-2.0e-4, current_offset=-0.015
    ),
}


class JointSensors:
    """Samples one plant into a RawJointReading."""

    def __init__(self, joint: JointDescription, params: SensorParams, seed: int) -> None:
        self.joint = joint
        self.params = params
        self._rng = random.Random(seed)
        self._cpr_per_rad = joint.counts_per_rev / TWO_PI
        self._rad_per_count = TWO_PI / joint.counts_per_rev
        self._res = joint.deflection_resolution
        self._sd_x = params.deflection_noise * params.noise_scale
        self._sd_i = params.current_noise * params.noise_scale
        self._last_counts: int | None = None
        self._offsets = (params.deflection_offset, params.current_offset)

    def counts(self, plant: SeaPlant) -> int:
        """Raw encoder counts for the plant's true motor angle."""
        return math.floor(plant.motor_angle * self._cpr_per_rad) + self.params.encoder_offset_counts

    def sample(self, plant: SeaPlant, dt: float | None) -> RawJointReading:
        """Readings now; `dt` is the interval since the previous sample (None: first one)."""
        x_offset, i_offset = self._offsets
        gauss = self._rng.gauss
        counts = self.counts(plant)
        last = self._last_counts
        velocity = 0.0 if dt is None or last is None else (counts - last) * self._rad_per_count / dt
        self._last_counts = counts
        x = plant.spring_deflection() + x_offset + gauss(0.0, self._sd_x)
        if self._res > 0.0:
            x = round(x / self._res) * self._res
        current = plant.last_mean_current + i_offset + gauss(0.0, self._sd_i)
        return RawJointReading(
            encoder_counts=counts,
            motor_velocity=velocity,
            spring_deflection=x,
            motor_current=current,
            motor_voltage=plant.last_motor_voltage,
            bus_voltage=plant.joint.bus_voltage,
            bus_current=plant.last_bus_current,
            winding_temperature=plant.winding_temperature,
        )
