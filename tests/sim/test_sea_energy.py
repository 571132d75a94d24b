"""Energy is tested, not assumed: battery = driver + copper + friction + screw + joint work +
change of stored energy (spring, rotor, inductance), every tick and over a stride, within 0.5 %
of the sum of the terms' magnitudes.

The plant books battery = driver + copper + electromechanical work + d_inductance, so that
balance alone only closes the mechanical side: a wrong driver, copper or inductance term would
cancel. The electrical terms are therefore also checked against the physics recomputed from the
device constants and the plant's state (current, motor angle), never from its books:
copper R i^2 dt, driver 2 R_on i^2 + f_pwm t_sw V_bus |i| + P_q (docs/device.md), air-gap power
k_M i w (integrated: k_M i x the change of motor angle), inductance L i^2 / 2."""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from typing import Any, NamedTuple

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_pantoe_control.device import DEVICE, JointDescription
from exo_pantoe_control.hardware.backend import JointCommand
from exo_pantoe_sim.backend import SimBackend
from exo_pantoe_sim.sea import (
    FREE_LIMB,
    ZERO_ENERGY,
    EnergyTerms,
    JointLoad,
    PlantOptions,
    SeaPlant,
)

TOL = 0.005
DT = 1e-3


def _check(e: EnergyTerms) -> None:
    assert abs(e.residual) <= TOL * e.magnitude + 1e-12, e


def _driver_loss(joint: JointDescription, i: float) -> float:
    """Bridge loss [W] at winding current i, enabled (docs/device.md, "Driver")."""
    d = joint.driver
    return (
        2.0 * d.on_resistance * i * i
        + d.pwm_frequency * d.switching_time * d.bus_voltage * abs(i)
        + d.quiescent_power
    )


class Before(NamedTuple):
    """The plant's state before a write (what the electrical checks start from)."""

    current: float  # winding current [A]
    motor_angle: float  # [rad]
    motor_velocity: float  # [rad/s]


def _before(plant: SeaPlant) -> Before:
    return Before(plant.current, plant.motor_angle, plant.motor_velocity)


def _check_books(plant: SeaPlant, before: Before, current: float | None, dt: float) -> str | None:
    """Close the balance of the write just made and, when the winding current follows from
    physics and the state alone, check the electrical terms against it. Returns which case was
    checked, or None: "set-point" (enabled, inside the voltage limit), "voltage-limit" (one
    substep: i = (+-V_max - k_M w) / R from the starting speed), "off" (open circuit, no
    current), "diodes" (one substep: back-EMF above V_bus + 2 V_d, i = -(k_M w -+ that) / R)."""
    joint = plant.joint
    m = joint.motor
    d = joint.driver
    kt, R = m.torque_constant, m.resistance
    e = plant.last_energy
    _check(e)
    emf = kt * before.motor_velocity
    one = plant.substeps == 1
    if current is not None:
        hi = (d.max_voltage - emf) / R
        lo = (-d.max_voltage - emf) / R
        if abs(plant.last_mean_current - current) <= 1e-9 * (1.0 + abs(current)):
            kind, i = "set-point", current
        elif one and not lo <= current <= hi:
            kind, i = "voltage-limit", (hi if current > hi else lo)
        else:
            return None
        driver = _driver_loss(joint, i) * dt
    else:
        threshold = d.bus_voltage + 2.0 * d.diode_drop
        if plant.last_mean_current == 0.0:
            kind, i = "off", 0.0
        elif one and abs(emf) > threshold:
            kind, i = "diodes", -(emf - math.copysign(threshold, emf)) / R
        else:
            return None
        driver = 2.0 * d.diode_drop * abs(i) * dt
    assert plant.last_mean_current == pytest.approx(i, rel=1e-9, abs=1e-12), kind
    copper = R * i * i * dt
    airgap = kt * i * (plant.motor_angle - before.motor_angle)  # integral of k_M i w
    d_ind = 0.5 * m.inductance * (i * i - before.current**2)
    battery = copper + driver + airgap + d_ind
    scale = abs(copper) + abs(driver) + abs(airgap) + abs(d_ind)
    assert e.copper_loss == pytest.approx(copper, rel=1e-9, abs=1e-15), kind
    assert e.driver_loss == pytest.approx(driver, rel=1e-9, abs=1e-15), kind
    assert e.d_inductance == pytest.approx(d_ind, rel=1e-9, abs=1e-15), kind
    assert abs(e.battery - battery) <= 1e-9 * scale + 1e-15, (kind, e, battery)
    # what the bus readings carry: V_bus I_bus dt is the battery energy
    assert plant.last_bus_current * d.bus_voltage * dt == pytest.approx(
        battery, rel=1e-9, abs=1e-15
    ), kind
    return kind


def _step_checked(
    plant: SeaPlant, current: float | None, dt: float, load: JointLoad = FREE_LIMB
) -> str | None:
    """`plant.step` + `_check_books`."""
    before = _before(plant)
    plant.step(current, dt, load)
    return _check_books(plant, before, current, dt)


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
    checked: Counter[str | None] = Counter()
    for n in range(1500):
        current = peak * math.sin(2 * math.pi * 3.0 * n * DT)
        checked[_step_checked(plant, current, DT, load)] += 1
        total = total + plant.last_energy
    _check(total)
    # the electrical terms were checked against physics: at the set-point and at the limit
    # (every tick with one substep; the toe's two substeps hide the mid-write speed)
    assert checked["set-point"] >= 700, checked
    if plant.substeps == 1:  # the ankle: every tick checked, half of them at the limit
        assert checked[None] == 0 and checked["voltage-limit"] > 100, checked
    # Something actually happened: the books are not trivially zero.
    assert total.copper_loss > 0.1
    assert total.friction_loss > 0.0
    assert total.screw_loss > 0.0


def test_balance_over_a_stride_with_the_wearer() -> None:
    backend = SimBackend()
    backend.configure({"seed": 7})
    totals = {"ankle": ZERO_ENERGY, "toe": ZERO_ENERGY}
    checked: dict[str, Counter[str | None]] = {"ankle": Counter(), "toe": Counter()}
    stride_ticks = int(backend.wearer.stride_duration(0) / DT)
    for n in range(stride_ticks):
        # a plantarflexion-assist-like current and a toe push at the end of stance
        ankle_current = -3.0 * math.sin(math.pi * n / stride_ticks) ** 2
        toe_current = -1.0 if 0.5 < n / stride_ticks < 0.62 else 0.2
        commands = {"ankle": ankle_current, "toe": toe_current}
        before = {name: _before(p) for name, p in backend.plants.items()}
        backend.write({name: JointCommand(c) for name, c in commands.items()}, DT)
        for name, plant in backend.plants.items():
            checked[name][_check_books(plant, before[name], commands[name], DT)] += 1
            totals[name] = totals[name] + plant.last_energy
    for name, total in totals.items():
        _check(total)
        assert abs(total.joint_work) > 1e-3, name  # the device did work on the joint
        assert checked[name][None] == 0, (name, checked)  # one substep: every tick checked
        assert checked[name]["set-point"] > stride_ticks // 2, (name, checked)


def test_open_circuit_balance_with_back_driving() -> None:
    backend = SimBackend()
    backend.configure({"seed": 2})
    total = ZERO_ENERGY
    plant = backend.plants["ankle"]
    for _ in range(1200):
        before = _before(plant)
        backend.write({"ankle": JointCommand(None), "toe": JointCommand(None)}, DT)
        assert _check_books(plant, before, None, DT) == "off"
        total = total + plant.last_energy
    _check(total)
    assert total.battery == 0.0  # bridge off, back-EMF below the bus: no current
    assert total.friction_loss + total.screw_loss > 0.0  # the wearer back-drove the screw
    assert total.joint_work < 0.0  # ... so the joint did work on the device


def _test_plant(name: str, locked: bool = False, **motor: Any) -> SeaPlant:
    """A plant of this joint with some motor constants changed (a test rig, not the device)."""
    joint = DEVICE.joint(name)
    joint = joint.replace(motor=dataclasses.replace(joint.motor, **motor))
    inertia = 0.015 if name == "ankle" else 2.8e-4
    plant = SeaPlant(joint, PlantOptions(limb_inertia=inertia, locked=locked))
    plant.reset(0.0 if locked else 0.5 * (joint.angle_min + joint.angle_max))
    plant.choose_substeps(DT, 200.0)
    return plant


@pytest.mark.parametrize("name", ["ankle", "toe"])
def test_locked_rotor_draws_copper_and_driver_loss_from_the_constants(name: str) -> None:
    """Rotor held by a 1 N m friction (> k_M x peak current), joint locked: nothing moves, so
    the battery pays exactly R i^2 + the driver's loss each tick (+ L i^2 / 2 when the current
    changes), the winding voltage is R i (+ L di/dt), and no electrical energy becomes motion."""
    plant = _test_plant(name, locked=True, friction_torque=1.0)
    joint = plant.joint
    m, d = joint.motor, joint.driver
    R, L = m.resistance, m.inductance
    assert m.torque_constant * m.peak_current < 1.0  # the friction holds it
    qm0 = plant.motor_angle
    i_prev = 0.0
    for i in (0.5 * m.peak_current, 0.5 * m.peak_current, -m.peak_current, 0.0, m.peak_current):
        for tick in range(3):
            plant.step(i, DT)
            e = plant.last_energy
            _check(e)
            d_ind = 0.5 * L * (i * i - i_prev * i_prev) if tick == 0 else 0.0
            loss = (
                2.0 * d.on_resistance * i * i
                + d.pwm_frequency * d.switching_time * d.bus_voltage * abs(i)
                + d.quiescent_power
            )
            assert plant.motor_velocity == 0.0 and plant.motor_angle == qm0
            assert plant.last_mean_current == pytest.approx(i, rel=1e-12, abs=1e-15)
            assert e.copper_loss == pytest.approx(R * i * i * DT, rel=1e-12, abs=1e-18)
            assert e.driver_loss == pytest.approx(loss * DT, rel=1e-12)
            assert e.d_inductance == pytest.approx(d_ind, rel=1e-12, abs=1e-18)
            battery = (R * i * i + loss) * DT + d_ind  # electromechanical work: none
            assert e.battery == pytest.approx(battery, rel=1e-12)
            assert plant.last_bus_current == pytest.approx(battery / (d.bus_voltage * DT))
            vw = R * i + (L * (i - i_prev) / DT if tick == 0 else 0.0)
            assert plant.last_motor_voltage == pytest.approx(vw, rel=1e-12, abs=1e-12)
            i_prev = i
    # a number worked by hand: the ankle at 4 A, held
    if name == "ankle":
        plant.step(4.0, DT)
        plant.step(4.0, DT)
        # 1.63 x 16 + 2 x 0.05 x 16 + 20e3 x 50e-9 x 24 x 4 + 0.1 = 27.876 W
        assert plant.last_energy.battery == pytest.approx(27.876e-3, rel=1e-12)


@pytest.mark.parametrize("name", ["ankle", "toe"])
@pytest.mark.parametrize(("current_frac", "velocity"), [(0.4, 300.0), (0.4, -300.0), (-0.3, 200.0)])
def test_spinning_rotor_converts_k_i_w(name: str, current_frac: float, velocity: float) -> None:
    """A rotor of 0.01 kg m^2 keeps its speed w through a write, so the battery pays
    (R i^2 + driver loss + k_M i w) dt: motoring (i w > 0) or braking/generating (i w < 0)."""
    plant = _test_plant(name, rotor_inertia=1e-2)
    m = plant.joint.motor
    i = current_frac * m.peak_current
    plant.motor_velocity = velocity
    plant.step(i, DT)  # the current rises (L i^2 / 2) in this one
    for _ in range(3):
        w0 = plant.motor_velocity
        plant.step(i, DT)
        e = plant.last_energy
        _check(e)
        assert plant.motor_velocity == pytest.approx(w0, rel=1e-3)  # the rig keeps its speed
        assert e.d_inductance == 0.0
        # the speed's small change is linear over the write: its mean is the ends' mean
        mech = m.torque_constant * i * 0.5 * (w0 + plant.motor_velocity) * DT
        battery = (m.resistance * i * i + _driver_loss(plant.joint, i)) * DT + mech
        assert abs(mech) > 0.1 * abs(battery)  # the air-gap power is not negligible here
        assert e.battery == pytest.approx(battery, rel=1e-6 * (1.0 + abs(mech / battery)))


def test_freewheel_diodes_regenerate_above_the_bus() -> None:
    """Bridge off, back-EMF k_M w above V_bus + 2 V_d: i = -(k_M w - V_bus - 2 V_d) / R flows
    into the battery, which receives V_bus |i| dt; the diodes take 2 V_d |i| dt. A heavy rotor
    keeps w through the write (the current follows its speed at the start of each write)."""
    plant = _test_plant("ankle", rotor_inertia=1e-2)
    joint = plant.joint
    m, d = joint.motor, joint.driver
    plant.motor_velocity = 1.3 * (d.bus_voltage / m.torque_constant)
    assert plant.substeps == 1
    for _ in range(3):
        i0, w = plant.current, plant.motor_velocity
        i = -(m.torque_constant * w - d.bus_voltage - 2.0 * d.diode_drop) / m.resistance
        assert i < -1.0
        plant.step(None, DT)
        e = plant.last_energy
        _check(e)
        assert plant.last_mean_current == pytest.approx(i, rel=1e-9)
        d_ind = 0.5 * m.inductance * (i * i - i0 * i0)
        assert e.d_inductance == pytest.approx(d_ind, rel=1e-9, abs=1e-15)
        assert e.driver_loss == pytest.approx(2.0 * d.diode_drop * abs(i) * DT, rel=1e-9)
        assert e.copper_loss == pytest.approx(m.resistance * i * i * DT, rel=1e-9)
        # the current is set by the speed at the start of the write and the rotor slows by
        # ~1e-5 over it (the books use the mean speed): 1e-4; the diode term is 6 %
        assert e.battery == pytest.approx(-d.bus_voltage * abs(i) * DT + d_ind, rel=1e-4)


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
        _step_checked(
            plant, None if c is None else max(-peak, min(peak, c)), DT, JointLoad(50.0, 0.5)
        )
        total = total + plant.last_energy
    _check(total)
