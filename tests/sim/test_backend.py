"""The `sim` backend: configuration errors, raw readings with offsets, the wearer coupling,
rigid plate, free limb, determinism."""

from __future__ import annotations

import math

import pytest

from exo_pantoe_control.gait_phase.events import Event
from exo_pantoe_control.hardware.backend import BackendError, JointCommand, load_backend
from exo_pantoe_sim.backend import SimBackend
from exo_pantoe_sim.sensors import DEFAULT_SENSORS

DT = 1e-3
OPEN = {"ankle": JointCommand(None), "toe": JointCommand(None)}
J = ("ankle", "toe")


def _run(params: dict, ticks: int, commands=OPEN) -> SimBackend:
    b = SimBackend()
    b.configure(params)
    for _ in range(ticks):
        b.write(commands, DT)
    return b


def test_entry_point_loads_the_sim_backend() -> None:
    backend = load_backend("sim")
    assert isinstance(backend, SimBackend)
    assert backend.name == "sim"


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"speed": 5.0}, r"speed: 5\.0 is outside the allowed range \[0\.4, 2\]"),
        ({"seed": -1}, r"seed: -1 is outside the allowed range"),
        ({"noise_scale": "high"}, r"noise_scale: expected float"),
        ({"sensor_set": "camera"}, r"sensor_set: 'camera' is not one of"),
        ({"rigid_plate": 1}, r"rigid_plate: expected true or false"),
        ({"warp_drive": True}, r"unknown parameter\(s\) \['warp_drive'\]"),
        ({"device.ankle.spring_stiffness": 1.0}, r"ankle\.spring_stiffness must be in"),
        ({"speed_schedule": [0.0, 1.0, 5.0]}, r"speed_schedule"),
        ({"speed_schedule": [0.0, 1.0, 5.0, 9.0]}, r"speed_schedule\[1\] speed must be in"),
    ],
)
def test_bad_parameters_name_the_field(params: dict, match: str) -> None:
    with pytest.raises(BackendError, match=match):
        SimBackend().configure(params)


def test_read_is_idempotent_and_does_not_advance_time() -> None:
    b = _run({"seed": 1}, 10)
    first = b.read()
    assert first.time == pytest.approx(10 * DT)
    assert b.read() is first
    b.write(OPEN, DT)
    assert b.read().time == pytest.approx(11 * DT)


@pytest.mark.parametrize("wearer", ["prescribed", "dynamic"])
def test_read_samples_the_sensors_so_an_unread_write_draws_no_noise(wearer: str) -> None:
    drive = {"ankle": JointCommand(1.5), "toe": JointCommand(0.2)}
    every, skipping = SimBackend(), SimBackend()
    for b in (every, skipping):
        b.configure({"seed": 4, "wearer": wearer})
    start = skipping.read()  # configure's sample
    readings, noise = [], []  # `every`'s readings and each one's current-sensor noise
    for _ in range(2):
        every.write(drive, DT)
        readings.append(every.read())
        noise.append(
            {n: readings[-1].joints[n].motor_current - every.plant(n).last_mean_current for n in J}
        )
    skipping.write(drive, DT)
    skipping.write(drive, DT)  # no read between: no sample, no noise drawn
    late = skipping.read()
    assert late.time == readings[1].time == pytest.approx(2 * DT)
    # the same physics (sampling does not touch it) ...
    assert late.joints["ankle"].encoder_counts == readings[1].joints["ankle"].encoder_counts
    assert late.ground_truth == readings[1].ground_truth
    for name in J:
        # ... the noise of the first draw (what `every` drew at its first read), not the second
        late_noise = late.joints[name].motor_current - skipping.plant(name).last_mean_current
        assert late_noise == pytest.approx(noise[0][name], abs=1e-12), name
        assert abs(late_noise - noise[1][name]) > 1e-6, name
        # ... and the encoder's velocity over both writes since the last read
        counts = late.joints[name].encoder_counts - start.joints[name].encoder_counts
        rad = counts * 2.0 * math.pi / skipping.device.joint(name).counts_per_rev
        assert late.joints[name].motor_velocity == pytest.approx(rad / (2 * DT), rel=1e-12)
    assert late.joints["ankle"].encoder_counts != start.joints["ankle"].encoder_counts


def test_raw_readings_carry_the_sensor_offsets() -> None:
    b = _run({"seed": 1, "noise_scale": 0.0}, 50)
    fb = b.read()
    for name in ("ankle", "toe"):
        plant = b.plant(name)
        raw = fb.joints[name]
        offsets = DEFAULT_SENSORS[name]
        joint = plant.joint
        true_counts = math.floor(plant.motor_angle * joint.counts_per_rev / (2 * math.pi))
        assert raw.encoder_counts - offsets.encoder_offset_counts == true_counts
        assert raw.spring_deflection - offsets.deflection_offset == pytest.approx(
            plant.spring_deflection(), abs=joint.deflection_resolution
        )
        assert raw.motor_current == pytest.approx(offsets.current_offset, abs=1e-12)  # open
        assert raw.bus_voltage == 24.0


def test_noise_is_seeded_and_scaled() -> None:
    a = _run({"seed": 5}, 30).read()
    b = _run({"seed": 5}, 30).read()
    c = _run({"seed": 6}, 30).read()
    assert a == b
    assert a.joints["ankle"].motor_current != c.joints["ankle"].motor_current


def test_wearer_load_is_the_wearers_joint_torque() -> None:
    b = SimBackend()
    b.configure({"seed": 3})
    for _ in range(137):
        b.write(OPEN, DT)
    state = b.wearer.state(b.time)
    for name in ("ankle", "toe"):
        load = b._load(name, state)
        for angle, velocity in ((0.1, 0.0), (-0.2, 1.5), (0.4, -3.0)):
            from_load = (
                load.torque
                + load.stiffness * (load.angle_ref - angle)
                + load.damping * (load.velocity_ref - velocity)
            )
            expected = b.wearer.joint_torque(name, angle, velocity, state, inertia=b.inertia[name])
            assert from_load == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_transparent_device_lets_the_wearer_walk() -> None:
    """Open circuit: the ankle back-drives the screw, Spring 2 goes slack: the joints follow
    the intended trajectories closely over a stride."""
    b = SimBackend()
    b.configure({"seed": 4})
    worst = {"ankle": 0.0, "toe": 0.0}
    for _ in range(1100):
        b.write(OPEN, DT)
        gt = b.read().ground_truth
        assert gt is not None
        worst["ankle"] = max(worst["ankle"], abs(gt.ankle_angle - gt.ankle_angle_intended))
        worst["toe"] = max(worst["toe"], abs(gt.toe_angle - gt.toe_angle_intended))
    assert worst["ankle"] < math.radians(3.0)
    assert worst["toe"] < math.radians(3.0)
    assert worst["ankle"] > 0.0  # the device's friction and rotor inertia are felt


def test_rigid_plate_holds_the_toe_at_zero() -> None:
    b = _run(
        {"seed": 2, "rigid_plate": True},
        800,
        {"ankle": JointCommand(None), "toe": JointCommand(-1.0)},
    )
    gt = b.read().ground_truth
    assert gt is not None
    assert gt.toe_angle == 0.0
    assert abs(gt.toe_angle_intended) > 0.0


def test_free_limb_has_no_wearer() -> None:
    b = _run({"seed": 2, "free_limb": True}, 300)
    gt = b.read().ground_truth
    assert gt is not None
    assert gt.ankle_wearer_torque == 0.0
    assert b.plant("ankle").joint_angle == pytest.approx(0.0, abs=1e-9)


def test_self_locking_option_reaches_the_plants() -> None:
    b = SimBackend()
    b.configure({"self_locking": True})
    assert b.plant("ankle").joint.self_locking
    assert b.plant("toe").joint.backward_efficiency == 0.0
    b.configure({})
    assert not b.plant("ankle").joint.self_locking


def test_device_overrides_reach_the_plant() -> None:
    b = SimBackend()
    b.configure({"device.ankle.spring_stiffness": 2.0e4})
    assert b.plant("ankle").joint.spring_stiffness == 2.0e4


def test_write_refuses_bad_dt_and_use_before_configure() -> None:
    b = SimBackend()
    with pytest.raises(BackendError, match="configure"):
        b.read()
    b.configure({})
    with pytest.raises(BackendError, match=r"dt must be in \(0, 0\.1\]"):
        b.write(OPEN, 0.0)


def test_a_changed_dt_rechooses_substeps_and_stays_finite() -> None:
    b = SimBackend()
    b.configure({"seed": 1})
    for _ in range(50):
        b.write({"ankle": JointCommand(2.0), "toe": JointCommand(-0.5)}, 0.01)
    fb = b.read()
    assert all(math.isfinite(r.spring_deflection) for r in fb.joints.values())
    assert b.plant("toe").substeps > 5


@pytest.mark.parametrize("name", ["ankle", "toe"])
def test_sign_chain_from_current_to_joint_motion(name: str) -> None:
    """DESIGN.md's chain, end to end through the sim and the device description: + current ->
    + motor angle -> spring extends (tension) -> joint torque = moment_arm x force < 0 (both
    moment arms are negative here) -> the joint moves in the - sense of its angle."""
    b = SimBackend()
    b.configure({"seed": 1, "free_limb": True, "noise_scale": 0.0})
    plant = b.plant(name)
    joint = plant.joint
    start = math.radians(20.0)
    plant.reset(start)  # free limb: put the joint mid-range, spring relaxed
    before = plant.motor_angle
    commands = {j: JointCommand(None) for j in ("ankle", "toe")}
    commands[name] = JointCommand(0.5 * joint.motor.peak_current)
    for _ in range(30):
        b.write(commands, DT)
    assert plant.motor_angle > before
    x = plant.spring_deflection()
    assert x > 0.0
    d = joint.derive(plant.motor_angle, plant.motor_velocity, x, 0.0)
    assert d.spring_force > 0.0
    assert d.moment_arm < 0.0
    assert d.joint_torque < 0.0
    assert plant.joint_angle < start


def test_bus_readings_carry_the_battery_energy() -> None:
    """What the analysis integrates from a bag (bus voltage x bus current x dt) is the energy
    the battery delivers: per tick the winding's (R i^2 + k_M i w, + L i^2 / 2 as the current
    changes) plus the driver's loss (2 R_on i^2 + f_pwm t_sw V_bus |i| + P_q), recomputed here
    from the device constants, the commanded current and the rotor's motion (its true angle
    before and after each write), not from the plant's books. Winding voltage never exceeds
    what the bus allows."""
    b = SimBackend()
    b.configure({"seed": 9})
    from_readings = {"ankle": 0.0, "toe": 0.0}
    from_physics = {"ankle": 0.0, "toe": 0.0}
    parts = {"ankle": [0.0, 0.0, 0.0], "toe": [0.0, 0.0, 0.0]}  # copper, driver, air gap
    i_last = {"ankle": 0.0, "toe": 0.0}
    for n in range(600):
        currents = {"ankle": -4.0 * math.sin(0.01 * n), "toe": 0.8}
        angle0 = {name: b.plant(name).motor_angle for name in currents}
        b.write({name: JointCommand(i) for name, i in currents.items()}, DT)
        fb = b.read()
        for name, i in currents.items():
            r = fb.joints[name]
            from_readings[name] += r.bus_voltage * r.bus_current * DT
            assert abs(r.motor_voltage) <= r.bus_voltage
            plant = b.plant(name)
            # inside the voltage limit (else the winding current is not the command)
            assert plant.last_mean_current == pytest.approx(i, rel=1e-9, abs=1e-12)
            m, d = plant.joint.motor, plant.joint.driver
            copper = m.resistance * i * i * DT
            driver = (
                2.0 * d.on_resistance * i * i
                + d.pwm_frequency * d.switching_time * d.bus_voltage * abs(i)
                + d.quiescent_power
            ) * DT
            airgap = m.torque_constant * i * (plant.motor_angle - angle0[name])
            inductance = 0.5 * m.inductance * (i * i - i_last[name] ** 2)
            from_physics[name] += copper + driver + airgap + inductance
            for k, v in enumerate((copper, driver, airgap)):
                parts[name][k] += abs(v)
            i_last[name] = i
    for name, energy in from_readings.items():
        assert energy == pytest.approx(from_physics[name], rel=1e-9)
        assert energy > 0.0
        # every term matters at well above the tolerance (a missing one would show)
        assert min(parts[name]) > 1e-3 * energy, (name, parts[name])


def test_the_ground_truth_gives_each_event_its_exact_time() -> None:
    b = SimBackend()
    b.configure({"seed": 3, "stride_cv": 0.02})
    seen, t_prev = 0, 0.0
    for _ in range(2500):
        b.write(OPEN, 1e-3)
        gt = b.read().ground_truth
        assert gt is not None
        if gt.event:
            exact = b.wearer.event_times(gt.stride)[Event(gt.event)]
            assert gt.event_time == exact and t_prev < exact <= b.time + 1e-12
            seen += 1
        else:
            assert math.isnan(gt.event_time)
        t_prev = b.time
    assert seen >= 10  # two strides of HS, FF, MS, HO, TO
