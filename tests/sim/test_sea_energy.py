"""Energy is tested, not assumed: battery = driver + copper + friction + screw + joint work +
change of stored energy (spring, rotor, inductance), every tick and over a stride, within 0.5 %
of the sum of the terms' magnitudes."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.hardware.backend import JointCommand
from exo_pantoe_sim.backend import SimBackend
from exo_pantoe_sim.sea import ZERO_ENERGY, EnergyTerms, JointLoad, PlantOptions, SeaPlant

TOL = 0.005
DT = 1e-3


def _check(e: EnergyTerms) -> None:
    assert abs(e.residual) <= TOL * e.magnitude + 1e-12, e


def _plant(name: str, **options: object) -> SeaPlant:
    joint = DEVICE.joint(name)
    inertia = 0.015 if name == "ankle" else 2.8e-4
    plant = SeaPlant(joint, PlantOptions(limb_inertia=inertia, **options))  # type: ignore[arg-type]
    plant.reset(0.5 * (joint.angle_min + joint.angle_max))
    plant.choose_substeps(DT, 200.0)
    return plant


@pytest.mark.parametrize("name", ["ankle", "toe"])
@pytest.mark.parametrize("self_locking", [False, True])
def test_every_tick_and_total_balance_under_sinusoidal_current(
    name: str, self_locking: bool
) -> None:
    plant = _plant(name)
    if self_locking:
        plant = SeaPlant(plant.joint.replace(self_locking=True), plant.options)
        plant.reset(0.3)
        plant.choose_substeps(DT, 200.0)
    total = ZERO_ENERGY
    peak = plant.joint.motor.peak_current
    load = JointLoad(stiffness=200.0, damping=1.0, angle_ref=0.3)
    for n in range(1500):
        current = peak * math.sin(2 * math.pi * 3.0 * n * DT)
        plant.step(current, DT, load)
        _check(plant.last_energy)
        total = total + plant.last_energy
    _check(total)
    # Something actually happened: the books are not trivially zero.
    assert total.copper_loss > 0.1
    assert total.friction_loss > 0.0
    assert total.screw_loss > 0.0


def test_balance_over_a_stride_with_the_wearer() -> None:
    backend = SimBackend()
    backend.configure({"seed": 7})
    totals = {"ankle": ZERO_ENERGY, "toe": ZERO_ENERGY}
    stride_ticks = int(backend.wearer.stride_duration(0) / DT)
    for n in range(stride_ticks):
        # a plantarflexion-assist-like current and a toe push at the end of stance
        ankle_current = -3.0 * math.sin(math.pi * n / stride_ticks) ** 2
        toe_current = -1.0 if 0.5 < n / stride_ticks < 0.62 else 0.2
        backend.write({"ankle": JointCommand(ankle_current), "toe": JointCommand(toe_current)}, DT)
        for name, plant in backend.plants.items():
            _check(plant.last_energy)
            totals[name] = totals[name] + plant.last_energy
    for name, total in totals.items():
        _check(total)
        assert abs(total.joint_work) > 1e-3, name  # the device did work on the joint


def test_open_circuit_balance_with_back_driving() -> None:
    backend = SimBackend()
    backend.configure({"seed": 2})
    total = ZERO_ENERGY
    for _ in range(1200):
        backend.write({"ankle": JointCommand(None), "toe": JointCommand(None)}, DT)
        e = backend.plants["ankle"].last_energy
        _check(e)
        total = total + e
    _check(total)
    assert total.battery == 0.0  # bridge off, back-EMF below the bus: no current
    assert total.friction_loss + total.screw_loss > 0.0  # the wearer back-drove the screw
    assert total.joint_work < 0.0  # ... so the joint did work on the device


def test_freewheel_diodes_regenerate_above_the_bus() -> None:
    plant = _plant("ankle")
    joint = plant.joint
    plant.motor_velocity = 1.3 * (joint.driver.bus_voltage / joint.motor.torque_constant)
    plant.step(None, DT)
    e = plant.last_energy
    _check(e)
    assert plant.last_mean_current < 0.0
    assert e.battery < 0.0  # into the battery
    assert e.driver_loss > 0.0  # diode drops


def test_voltage_limit_caps_current_at_speed() -> None:
    plant = _plant("toe")
    joint = plant.joint
    vmax = joint.driver.max_voltage
    kt, R = joint.motor.torque_constant, joint.motor.resistance
    plant.motor_velocity = 0.8 * vmax / kt
    plant.step(joint.motor.peak_current, DT)
    _check(plant.last_energy)
    # at 80 % of the no-load speed only 20 % of the stall current is available
    assert plant.last_mean_current < 0.25 * vmax / R + 1e-9
    assert plant.last_motor_voltage == pytest.approx(vmax, rel=0.05)


@settings(max_examples=40, deadline=None)
@given(
    name=st.sampled_from(["ankle", "toe"]),
    currents=st.lists(st.one_of(st.none(), st.floats(-8.0, 8.0)), min_size=5, max_size=40),
    velocity=st.floats(-300.0, 300.0),
)
def test_balance_for_arbitrary_command_sequences(
    name: str, currents: list[float | None], velocity: float
) -> None:
    plant = _plant(name)
    plant.motor_velocity = velocity
    peak = plant.joint.motor.peak_current
    total = ZERO_ENERGY
    for c in currents:
        plant.step(None if c is None else max(-peak, min(peak, c)), DT, JointLoad(50.0, 0.5))
        _check(plant.last_energy)
        total = total + plant.last_energy
    _check(total)
