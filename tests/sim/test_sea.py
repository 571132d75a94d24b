"""SEA plant physics: static equilibria, the tension-only toe spring, self-locking, the
voltage limit, thermal steady state, substep independence."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_pantoe_control.device import DEVICE, JointDescription
from exo_pantoe_sim import sea_kernel
from exo_pantoe_sim.sea import JointLoad, PlantOptions, SeaPlant
from exo_pantoe_sim.sea_errors import PlantError

DT = 1e-3


def _ideal(joint: JointDescription) -> JointDescription:
    """No friction, lossless screw: statics then follow from virtual work alone."""
    motor = dataclasses.replace(
        joint.motor, friction_torque=0.0, viscous_friction=2e-4
    )  # a little damping so the rotor settles
    return joint.replace(motor=motor, screw_efficiency_forward=1.0, screw_efficiency_backward=1.0)


def _settle(plant: SeaPlant, current: float | None, load: JointLoad, ticks: int = 4000) -> None:
    for _ in range(ticks):
        plant.step(current, DT, load)


@pytest.mark.parametrize("name", ["ankle", "toe"])
def test_locked_joint_static_equilibrium_is_virtual_work(name: str) -> None:
    """Joint held: k_M i = F dx/dmotor (the screw's ideal force ratio through the linkage)."""
    joint = _ideal(DEVICE.joint(name))
    theta = math.radians(10.0)
    plant = SeaPlant(joint, PlantOptions(limb_inertia=1e-3, locked=True, locked_angle=theta))
    plant.reset(theta)
    plant.choose_substeps(DT)
    current = 0.5
    _settle(plant, current, JointLoad())
    x, _, dx_dmotor = joint.spring_geometry(plant.joint_angle, plant.motor_angle)
    force = joint.spring_force(x)
    assert force > 0.0  # + current extends the spring at a held joint
    assert plant.motor_velocity == pytest.approx(0.0, abs=1e-3)
    assert force * dx_dmotor == pytest.approx(joint.motor.torque_constant * current, rel=1e-3)
    # ideal screw: F = 2 pi k_M i / lead / (dLc/dnut)
    assert plant.last_mean_current == pytest.approx(current)


def test_free_joint_equilibrium_device_torque_balances_load() -> None:
    joint = _ideal(DEVICE.ankle)
    plant = SeaPlant(joint, PlantOptions(limb_inertia=0.015))
    plant.reset(0.0)
    plant.choose_substeps(DT, 300.0)
    load = JointLoad(stiffness=300.0, damping=5.0, angle_ref=0.0)
    _settle(plant, 1.0, load, ticks=6000)
    tau_dev = plant.device_torque()
    # + current -> tension -> dorsiflexion torque (ankle moment arm < 0)
    assert tau_dev < -0.5
    assert plant.joint_angle < 0.0
    assert tau_dev + 300.0 * (0.0 - plant.joint_angle) == pytest.approx(0.0, abs=1e-3)


def test_coulomb_friction_holds_small_current() -> None:
    """Below the friction torque the rotor does not start."""
    joint = DEVICE.ankle
    plant = SeaPlant(joint, PlantOptions(limb_inertia=0.015, locked=True))
    plant.reset(0.0)
    small = 0.5 * joint.motor.friction_torque / joint.motor.torque_constant
    _settle(plant, small, JointLoad(), ticks=200)
    assert plant.motor_velocity == 0.0
    assert plant.spring_deflection() == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("self_locking", [False, True])
def test_self_locking_screw_holds_a_loaded_spring(self_locking: bool) -> None:
    joint = DEVICE.ankle.replace(self_locking=self_locking)
    plant = SeaPlant(joint, PlantOptions(limb_inertia=0.015, locked=True))
    plant.reset(0.0)
    plant.choose_substeps(DT)
    _settle(plant, 4.0, JointLoad(), ticks=1500)  # wind the spring up
    x_loaded = plant.spring_deflection()
    assert x_loaded > 1e-3
    _settle(plant, None, JointLoad(), ticks=500)  # let go (open circuit)
    if self_locking:
        assert plant.spring_deflection() == pytest.approx(x_loaded, rel=1e-9)
    else:
        assert plant.spring_deflection() < 0.2 * x_loaded  # the spring back-drove the screw


@settings(max_examples=30, deadline=None)
@given(
    theta=st.floats(0.0, math.radians(90)),
    motor=st.floats(-40.0, 40.0),
    current=st.one_of(st.none(), st.floats(-3.0, 3.0)),
)
def test_toe_spring_is_tension_only_and_toe_torque_never_positive(
    theta: float, motor: float, current: float | None
) -> None:
    plant = SeaPlant(DEVICE.toe, PlantOptions(limb_inertia=2.8e-4))
    plant.reset(theta, motor_angle=motor)
    plant.choose_substeps(DT, 20.0)
    for _ in range(30):
        plant.step(current, DT, JointLoad(20.0, 0.1, theta))
        assert plant.device_torque() <= 0.0
        assert plant.last_device_torque <= 1e-12
        if plant.spring_deflection() < 0.0:
            assert plant.device_torque() == 0.0


def test_slack_toe_spring_leaves_joint_to_the_load() -> None:
    """Nut run forward far enough: Spring 2 slack, the toe follows its load alone."""
    toe = DEVICE.toe
    plant = SeaPlant(toe, PlantOptions(limb_inertia=2.8e-4))
    plant.reset(0.5, motor_angle=toe.motor_angle_for_nut(toe.nut_min))
    plant.choose_substeps(DT, 20.0)
    _settle(plant, None, JointLoad(20.0, 0.3, 0.5), ticks=500)
    assert plant.spring_deflection() < 0.0
    assert plant.joint_angle == pytest.approx(0.5, abs=1e-6)


def test_no_load_speed_is_set_by_the_voltage_limit() -> None:
    joint = DEVICE.toe
    plant = SeaPlant(joint, PlantOptions(limb_inertia=2.8e-4))
    plant.reset(0.0, motor_angle=joint.motor_angle_for_nut(-0.002))  # Spring 2 slack
    plant.choose_substeps(DT)
    vmax = joint.driver.max_voltage
    kt, R = joint.motor.torque_constant, joint.motor.resistance
    peak = joint.motor.peak_current
    for _ in range(40):  # 40 ms = 7 tau_m, running away from Spring 2, before the end stop
        plant.step(-peak, DT)
        assert plant.spring_deflection() < 0.0
    w_nl = vmax / kt
    assert -plant.motor_velocity < w_nl
    # friction-limited: k_M i = friction at w = (V - R i) / k_M
    i_fric = (joint.motor.friction_torque + joint.motor.viscous_friction * w_nl) / kt
    assert -plant.motor_velocity == pytest.approx((vmax - R * i_fric) / kt, rel=0.02)
    assert -plant.last_mean_current < 0.1 * peak


def test_winding_temperature_steady_state() -> None:
    base = DEVICE.ankle
    # a short thermal time constant, so the test reaches steady state quickly
    motor = dataclasses.replace(base.motor, thermal_time_constant=0.4)
    joint = base.replace(motor=motor)
    plant = SeaPlant(joint, PlantOptions(limb_inertia=0.015, locked=True))
    plant.reset(0.0)
    plant.choose_substeps(DT)
    current = 1.0
    for _ in range(4000):  # 10 time constants
        plant.step(current, DT, JointLoad())
    m = joint.motor
    expected = plant.options.ambient_temperature + m.thermal_resistance * m.resistance * current**2
    assert plant.winding_temperature == pytest.approx(expected, rel=1e-4)


def test_substep_count_does_not_change_the_answer() -> None:
    results = []
    for n in (1, 2, 8):
        plant = SeaPlant(DEVICE.ankle, PlantOptions(limb_inertia=0.015))
        plant.reset(0.1)
        plant.substeps = n
        for k in range(400):
            plant.step(2.0 * math.sin(0.02 * k), DT, JointLoad(400.0, 3.0, 0.1))
        results.append((plant.joint_angle, plant.spring_deflection()))
    for angle, x in results[1:]:
        assert angle == pytest.approx(results[0][0], abs=2e-4)
        assert x == pytest.approx(results[0][1], abs=2e-5)


def test_locked_plate_never_moves() -> None:
    plant = SeaPlant(DEVICE.toe, PlantOptions(limb_inertia=2.8e-4, locked=True))
    plant.reset(0.7)  # ignored: a locked plate sits at its locked angle
    for _ in range(200):
        plant.step(-2.0, DT, JointLoad(20.0, 0.1, 0.5))
    assert plant.joint_angle == 0.0
    assert plant.last_energy.joint_work == 0.0


def test_bad_inertia_is_refused() -> None:
    with pytest.raises(PlantError, match=r"ankle\.limb_inertia must be > 0"):
        SeaPlant(DEVICE.ankle, PlantOptions(limb_inertia=0.0))


@pytest.mark.parametrize("name", ["ankle", "toe"])
def test_compiled_linkage_geometry_is_the_description_s_to_the_bit(name: str) -> None:
    """The compiled step's end-state partials (what the sensors and the device torque read)
    are the linkage's own `partials`, bit for bit, over the range of motion and nut travel
    (including slack and end-stop positions)."""
    joint = DEVICE.joint(name)
    plant = SeaPlant(joint, PlantOptions(limb_inertia=1e-3))
    ratio = joint.lead / (2.0 * math.pi)
    checked = 0
    for a in range(-6, 7):
        theta = joint.angle_min + (joint.angle_max - joint.angle_min) * (a + 6) / 12.0
        for b in range(-5, 6):
            nut = joint.nut_min + (joint.nut_max - joint.nut_min) * (b + 5) / 10.0 + 1e-3 * b
            qm = nut / ratio
            want = joint.linkage.partials(theta, ratio * qm)
            got = sea_kernel.partials(plant._params, theta, qm)
            assert got == want, (theta, qm)
            # the integrator's value-only copy of the geometry is the same float
            assert sea_kernel.deflection(plant._params, theta, ratio * qm) == want[0]
            checked += 1
    assert checked == 13 * 11


def test_kernel_parameters_are_named_and_complete() -> None:
    """pack() refuses a missing or unknown parameter (the array is positional)."""
    values = dict.fromkeys(sea_kernel.NAMES, 1.0)
    assert len(sea_kernel.pack(**values)) == len(sea_kernel.NAMES)
    del values["k"]
    with pytest.raises(ValueError, match=r"missing \['k'\]"):
        sea_kernel.pack(**values)
    with pytest.raises(ValueError, match=r"unknown \['q'\]"):
        sea_kernel.pack(**dict.fromkeys(sea_kernel.NAMES, 1.0), q=2.0)
