"""The `sim` backend (entry point `exo_pantoe.backends: sim`): SEA plants + wearer + foot sensors.

`configure(params)` takes a flat mapping (keys below, as the HAL passes them without its
`sim.` prefix) and validates everything before it builds anything: a bad value raises
BackendError naming the field and its allowed range. `write(commands, dt)` holds the
set-points for dt seconds of physics; `read()` samples the sensors and the ground truth at its
first call after a write, as a driver's read does (ros2_control's read -> update -> write):
reading twice gives the same readings and never advances time, and a write that nobody reads
draws no sensor noise (the encoder's velocity is then the count difference over all the
writes since the last read).

Per write: the wearer's state at the start of the interval gives each joint a linear impedance
(`JointLoad`: stiffness, damping, intended angle and velocity, inertia x intended acceleration,
which is exactly `Wearer.joint_torque` with the plant's total inertia), then both SEA plants
step. Joint inertia = the wearer's limb (0 in free-limb mode) + the device segment.

`wearer: dynamic` replaces the prescribed wearer by the MuJoCo body (dynamic_wearer.py): the
SEA plants push on the body's joints, the foot sensors read its contact, the ground truth is
marked on it. The prescribed wearer's impedance and variability parameters (`ankle_stiffness`
.. `toe_damping`, `stride_cv`) do not apply to it (the body file holds the wearer's gains);
`strength` applies only to it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from exo_pantoe_control.common.params import ParamSpec, validate
from exo_pantoe_control.device import DEVICE, DeviceDescription, DeviceError
from exo_pantoe_control.gait_phase.events import Event
from exo_pantoe_control.hardware.backend import (
    JOINTS,
    BackendError,
    Feedback,
    FootReading,
    GroundTruth,
    JointCommand,
    check_dt,
)
from exo_pantoe_sim.foot import SENSOR_SETS, FootSensorModel, FootSensorParams
from exo_pantoe_sim.sea import FREE_LIMB, JointLoad, PlantOptions, SeaPlant
from exo_pantoe_sim.sea_errors import PlantError
from exo_pantoe_sim.sensors import DEFAULT_SENSORS, JointSensors, SensorParams
from exo_pantoe_sim.wearer import Wearer, WearerParams, WearerState
from exo_pantoe_sim.wearer_errors import WearerError

WEARERS = ("prescribed", "dynamic")  # dynamic: dynamic_wearer.py, imported only when asked
_WEARER_KEYS = (
    "speed",
    "speed_schedule",
    "body_mass",
    "stride_cv",
    "ankle_stiffness",
    "ankle_damping",
    "toe_stiffness",
    "toe_damping",
)

SPECS: tuple[ParamSpec, ...] = (
    ParamSpec("seed", 0, "seed of every random draw (wearer, sensors)", min=0, max=2**31 - 1),
    ParamSpec("speed", 1.1, "walking speed [m/s]", min=0.4, max=2.0),
    ParamSpec("speed_schedule", [], "[t0, v0, t1, v1, ...] piecewise-linear speed [s, m/s]"),
    ParamSpec("body_mass", 75.0, "wearer body mass [kg]", min=30.0, max=200.0),
    ParamSpec("stride_cv", 0.02, "stride-time coefficient of variation [-]", min=0.0, max=0.1),
    ParamSpec("ankle_stiffness", 400.0, "wearer ankle impedance K [N m/rad]", min=0.0, max=5000.0),
    ParamSpec("ankle_damping", 3.0, "wearer ankle impedance B [N m s/rad]", min=0.0, max=100.0),
    ParamSpec("toe_stiffness", 20.0, "wearer toe impedance K [N m/rad]", min=0.0, max=1000.0),
    ParamSpec("toe_damping", 0.1, "wearer toe impedance B [N m s/rad]", min=0.0, max=20.0),
    ParamSpec("free_limb", False, "no wearer: the joints have only the device's inertia"),
    ParamSpec("wearer", "prescribed", "the wearer model (docs/wearer.md)", choices=WEARERS),
    ParamSpec(
        "strength",
        1.0,
        "dynamic wearer's exo-side ankle torque capacity x this (paper's injured ankle) [-]",
        min=0.0,
        max=1.5,
    ),
    ParamSpec("rigid_plate", False, "toe locked at 0 (the paper's first case)"),
    ParamSpec("self_locking", False, "ball screws self-locking (backward efficiency 0)"),
    ParamSpec("noise_scale", 1.0, "multiplies every sensor noise level [-]", min=0.0, max=10.0),
    ParamSpec("sensor_set", "fsr3", "foot sensors", choices=SENSOR_SETS),
    ParamSpec("substeps", 0, "physics substeps per write; 0 = automatic", min=0, max=64),
    ParamSpec(
        "ankle_device_inertia",
        0.004,
        "device foot plate about the ankle [kg m^2]",
        min=1e-5,
        max=0.1,
    ),
    ParamSpec(
        "toe_device_inertia",
        5e-5,
        "device toe plate about the toe joint [kg m^2]",
        min=1e-7,
        max=0.01,
    ),
    ParamSpec(
        "ambient_temperature",
        298.15,
        "ambient / initial winding temperature [K]",
        min=250.0,
        max=330.0,
    ),
)
_BY_NAME = {s.name: s for s in SPECS}
DEVICE_PREFIX = "device."


# Penalty stops a little past the range of motion (the wearer's anatomy / the frame).
_STOP_STIFFNESS = {"ankle": 200.0, "toe": 20.0}


def _merged(params: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(backend values with defaults filled in, device overrides); raises on any bad key."""
    device = {k[len(DEVICE_PREFIX) :]: v for k, v in params.items() if k.startswith(DEVICE_PREFIX)}
    own = {k: v for k, v in params.items() if not k.startswith(DEVICE_PREFIX)}
    unknown = sorted(set(own) - set(_BY_NAME))
    if unknown:
        raise BackendError(
            f"sim backend: unknown parameter(s) {unknown}; allowed: {sorted(_BY_NAME)}"
            f" and '{DEVICE_PREFIX}<joint>.<field>'"
        )
    errors = validate(SPECS, own)
    if errors:
        raise BackendError("sim backend: " + "; ".join(errors))
    values = {s.name: s.default for s in SPECS}
    values.update(own)
    return values, device


class SimBackend:
    """Simulated EXO-PANTOE 1 (see the module docstring)."""

    name = "sim"

    def __init__(self) -> None:
        self.dynamic: Any = None  # dynamic_wearer.DynamicWearer with `wearer: dynamic`
        self._configured = False
        self._closed = False
        self.time = 0.0
        self.device: DeviceDescription = DEVICE
        self._plants: dict[str, SeaPlant] = {}
        self.values: dict[str, Any] = {}

    # ---- Backend protocol -------------------------------------------------------------------
    def configure(self, params: Mapping[str, Any]) -> None:
        values, device_overrides = _merged(params)
        try:
            device = DEVICE
            if values["self_locking"]:
                device_overrides = {
                    "ankle.self_locking": True,
                    "toe.self_locking": True,
                    **device_overrides,
                }
            if device_overrides:
                device = DEVICE.with_overrides(device_overrides)
            wearer_params = WearerParams.from_mapping(
                {
                    **{k: values[k] for k in _WEARER_KEYS if k != "speed_schedule"},
                    "speed_schedule": values["speed_schedule"],
                    "free_limb": values["free_limb"],
                }
            )
            foot_params = FootSensorParams.from_mapping(
                {"sensor_set": values["sensor_set"], "noise_scale": values["noise_scale"]}
            )
        except (DeviceError, WearerError, PlantError) as exc:
            raise BackendError(f"sim backend: {exc}") from exc
        seed = int(values["seed"])
        self.values = values
        self.device = device
        self.wearer = Wearer(wearer_params, seed)
        self.foot_sensors = FootSensorModel(foot_params, seed + 1)
        self.rigid_plate = bool(values["rigid_plate"])
        self.free_limb = bool(values["free_limb"])
        self.dynamic = None
        if values["wearer"] == "dynamic":
            from exo_pantoe_sim.dynamic_wearer import DynamicWearer  # MuJoCo only when asked

            self.dynamic = DynamicWearer(values, device, seed)
        self.time = 0.0
        state = self.wearer.state(0.0)
        self._state = state
        self._plants = {}
        self.sensors: dict[str, JointSensors] = {}
        self.inertia: dict[str, float] = {}
        self._stiffness = {
            "ankle": wearer_params.ankle_stiffness,
            "toe": wearer_params.toe_stiffness,
        }
        self._damping = {"ankle": wearer_params.ankle_damping, "toe": wearer_params.toe_damping}
        for n, name in enumerate(JOINTS):
            joint = device.joint(name)
            if self.dynamic is not None:
                self._plants[name] = self.dynamic.plants[name]
                self.sensors[name] = self._joint_sensors(name, joint, values, seed + 101 + n)
                continue
            inertia = wearer_params.limb_inertia(name) + float(values[f"{name}_device_inertia"])
            self.inertia[name] = inertia
            locked = self.rigid_plate and name == "toe"
            plant = SeaPlant(
                joint,
                PlantOptions(
                    limb_inertia=inertia,
                    locked=locked,
                    stop_stiffness=_STOP_STIFFNESS[name],
                    ambient_temperature=float(values["ambient_temperature"]),
                ),
            )
            start = 0.0 if self.free_limb else self._intended(name, state)[0]
            start = min(max(start, joint.angle_min), joint.angle_max)
            plant.reset(start)
            if not self.free_limb and not locked:
                plant.joint_velocity = self._intended(name, state)[1]
            self._plants[name] = plant
            self.sensors[name] = self._joint_sensors(name, joint, values, seed + 101 + n)
        self._substep_dt = 0.0
        if self.dynamic is None:
            self._choose_substeps(1e-3)
        self._configured = True
        self._closed = False
        self._unsampled_dt: float | None = None  # s written since the last sample, None: read
        self._sample(None)

    @staticmethod
    def _joint_sensors(name: str, joint: Any, values: Mapping[str, Any], seed: int) -> JointSensors:
        base = DEFAULT_SENSORS[name]
        sensor_params = SensorParams(
            encoder_offset_counts=base.encoder_offset_counts,
            deflection_offset=base.deflection_offset,
            deflection_noise=base.deflection_noise,
            current_offset=base.current_offset,
            current_noise=base.current_noise,
            noise_scale=float(values["noise_scale"]),
        )
        return JointSensors(joint, sensor_params, seed)

    def _choose_substeps(self, dt: float) -> None:
        """Substeps for this write interval (fixed by `substeps`, else from the plant's
        frequency bound); redone only when dt changes."""
        for name, plant in self._plants.items():
            if self.values["substeps"]:
                plant.substeps = int(self.values["substeps"])
            else:
                plant.choose_substeps(dt, 0.0 if self.free_limb else self._stiffness[name])
        self._substep_dt = dt

    def read(self) -> Feedback:
        self._require()
        if self._unsampled_dt is not None:
            self._sample(self._unsampled_dt)
            self._unsampled_dt = None
        return self._feedback

    def write(self, commands: Mapping[str, JointCommand], dt: float) -> None:
        self._require()
        check_dt(dt)
        if self.dynamic is not None:
            self.dynamic.step(commands, dt)
            self.time += dt
        else:
            if dt != self._substep_dt:
                self._choose_substeps(dt)
            state = self._state
            for name in JOINTS:
                cmd = commands.get(name)
                current = None if cmd is None else cmd.current
                self._plants[name].step(current, dt, self._load(name, state))
            self.time += dt
            self._state = self.wearer.state(self.time)
        self._unsampled_dt = dt if self._unsampled_dt is None else self._unsampled_dt + dt

    def close(self) -> None:
        """Open circuit. Idempotent; a closed backend can be configured again."""
        self._closed = True

    # ---- helpers ----------------------------------------------------------------------------
    def plant(self, joint: str) -> SeaPlant:
        """The plant of one joint (tests, benchmarks)."""
        self._require()
        return self.plants[self.device.joint(joint).name]

    def _require(self) -> None:
        if not self._configured:
            raise BackendError("sim backend: configure() must be called first")
        if self._closed:
            raise BackendError("sim backend: closed; configure() again to reuse it")

    @staticmethod
    def _intended(name: str, s: WearerState) -> tuple[float, float, float]:
        if name == "ankle":
            return s.ankle_angle, s.ankle_velocity, s.ankle_acceleration
        return s.toe_angle, s.toe_velocity, s.toe_acceleration

    def _load(self, name: str, state: WearerState) -> JointLoad:
        if self.free_limb:
            return FREE_LIMB
        angle, velocity, acceleration = self._intended(name, state)
        return JointLoad(
            self._stiffness[name],
            self._damping[name],
            angle,
            velocity,
            self.inertia[name] * acceleration,
        )

    @property
    def plants(self) -> dict[str, SeaPlant]:
        """The SEA plant per joint, up to date (the dynamic wearer's take their state from
        its compiled tick when read)."""
        if self.dynamic is not None:
            self.dynamic.coupling.take_back()
        return self._plants

    def _sample(self, dt: float | None) -> None:
        plants = self.plants
        joints = {name: self.sensors[name].sample(plants[name], dt) for name in JOINTS}
        if self.dynamic is not None:
            foot_loads = self.dynamic.region_loads()
            ended = self.dynamic.ended
            self._feedback = Feedback(
                time=self.time,
                joints=joints,
                foot=self.foot_sensors.measure_loads(*foot_loads),
                ground_truth=self.dynamic.ground_truth(),
                faults={"wearer": ended} if ended else {},
            )
            return
        s = self._state
        foot: FootReading = self.foot_sensors.measure(s)
        ankle = plants["ankle"]
        toe = plants["toe"]
        ankle_wearer = toe_wearer = 0.0
        if not self.free_limb:
            torque = self.wearer.joint_torque
            inertia = self.inertia
            ankle_wearer = torque(
                "ankle", ankle.joint_angle, ankle.joint_velocity, s, inertia=inertia["ankle"]
            )
            toe_wearer = torque(
                "toe", toe.joint_angle, toe.joint_velocity, s, inertia=inertia["toe"]
            )
        truth = GroundTruth(
            phase=s.phase,
            event=s.event,
            stride=s.stride,
            cycle_percent=s.cycle_percent,
            speed=s.speed,
            stride_time=s.stride_time,
            ankle_angle_intended=s.ankle_angle,
            toe_angle_intended=s.toe_angle,
            ankle_angle=ankle.joint_angle,
            toe_angle=toe.joint_angle,
            ankle_device_torque=ankle.device_torque(),
            toe_device_torque=toe.device_torque(),
            ankle_wearer_torque=ankle_wearer,
            toe_wearer_torque=toe_wearer,
            ankle_moment_demand=s.ankle_moment_demand,
            vertical_grf=s.vertical_grf,
            center_of_pressure=s.center_of_pressure,
            exo_ankle_wearer_power=ankle_wearer * ankle.joint_velocity,
            exo_toe_wearer_power=toe_wearer * toe.joint_velocity,
            heel_normal_force=s.heel_load,
            forefoot_normal_force=s.forefoot_load,
            toe_normal_force=s.toe_load,
            event_time=self.wearer.event_times(s.stride)[Event(s.event)] if s.event else math.nan,
        )
        self._feedback = Feedback(time=self.time, joints=joints, foot=foot, ground_truth=truth)
