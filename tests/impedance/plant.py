"""A tiny blocked-output SEA (rotor inertia through the screw into a grounded spring), for the
force-loop unit tests only: the closed-loop tests use exo_pantoe_sim's plant."""

from __future__ import annotations

import math

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.impedance.controller import transmission_for
from exo_pantoe_control.impedance.force_loop import Transmission


class BlockedSea:
    def __init__(self, joint: str, substeps: int = 10) -> None:
        self.jd = DEVICE.joint(joint)
        self.transmission: Transmission = transmission_for(self.jd)
        self.angle = 0.0  # rotor [rad]
        self.velocity = 0.0  # [rad/s]
        self.current = 0.0  # applied [A]
        self.substeps = substeps

    @property
    def force(self) -> float:
        return self.jd.spring_force(self.jd.screw_ratio * self.angle)

    def step(self, current: float, dt: float) -> None:
        m = self.jd.motor
        r = self.jd.screw_ratio
        h = dt / self.substeps
        for _ in range(self.substeps):
            f = self.force
            driving = f * self.velocity >= 0.0
            load = f * r / self.jd.screw_efficiency_forward if driving else f * r * 0.8
            friction = m.friction_torque * math.tanh(self.velocity / 0.5)
            acc = (m.torque_constant * self.current - load - friction) / m.rotor_inertia
            self.velocity += acc * h
            self.angle += self.velocity * h
        self.current = current  # a command answers this tick and is applied at the next
