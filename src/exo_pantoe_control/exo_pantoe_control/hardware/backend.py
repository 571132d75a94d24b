"""The hardware backend contract: what a real driver or a simulator implements for the HAL.

The HAL node (and the DDS-free fast mode) drive a backend in the ros2_control order
`read -> (controllers update) -> write`, once per tick:

    backend.configure(params)         # once, before the first read; may raise BackendError
    loop:
        fb = backend.read()           # feedback *now*: raw sensor readings, SI units
        ...                           # HAL derives joint quantities, controllers answer
        backend.write(commands, dt)   # set-points to hold until the next write

`write` takes one `JointCommand` per joint; `current=None` means open circuit (the driver's
bridge is off: DISABLED). A simulated backend advances its physics by `dt` seconds inside
`write`; a real driver sends the set-points and returns (its time advances with the wall clock).
The HAL applies its safety layer *before* calling `write`: a backend never has to judge a
command, only to execute it. Everything crossing this boundary is SI (rad, rad/s, m, N, A, V, K,
s) in the conventions of docs/conventions.md. Readings are *raw*: they include the sensors' zero
offsets, which the HAL's calibration removes.

Backends are found by name through the entry-point group `exo_pantoe.backends`
(`load_backend("sim")`), so a real driver is one more plugin and the HAL needs no change.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Any, NamedTuple, Protocol, runtime_checkable

JOINTS: tuple[str, ...] = ("ankle", "toe")
ENTRY_POINT_GROUP = "exo_pantoe.backends"


class BackendError(RuntimeError):
    """A backend could not be configured, found, or talked to."""


MAX_DT = 0.1  # [s] the longest step a backend's write() takes
_NUMBER = (int, float)  # a tuple: `int | float` would be rebuilt per call (write is per tick)


def check_dt(dt: float) -> None:
    """write()'s dt: a finite number in (0, MAX_DT] s, else BackendError naming it."""
    if not (isinstance(dt, _NUMBER) and math.isfinite(dt) and 0.0 < dt <= MAX_DT):
        raise BackendError(f"write: dt must be in (0, {MAX_DT:g}] s, got {dt!r}")


@dataclass(frozen=True, slots=True)
class RawJointReading:
    """One joint's raw sensor readings at the instant of `read()`."""

    encoder_counts: int  # motor encoder, raw (includes its zero offset) [counts]
    motor_velocity: float  # rotor angular velocity [rad/s]
    spring_deflection: float  # spring-deflection sensor, raw (includes its zero offset) [m]
    motor_current: float  # measured winding current [A]
    motor_voltage: float  # mean winding voltage over the last write interval [V]
    bus_voltage: float  # driver supply voltage [V]
    bus_current: float  # mean battery current of this driver over the last interval [A]
    winding_temperature: float  # estimated winding temperature [K]


@dataclass(frozen=True, slots=True)
class FootReading:
    """Foot-sole sensors; NaN where the device lacks that sensor."""

    heel_force: float  # [N]
    forefoot_force: float  # [N]
    toe_force: float  # [N]
    vertical_load: float  # [N]


class GroundTruth(NamedTuple):
    """What only a simulator knows (field meanings: exo_pantoe_msgs/SimGroundTruth).

    A NamedTuple, not a frozen dataclass: one is built per tick with 63 fields, and a frozen
    dataclass's __init__ costs 9 us of that (a tuple 0.6 us; bench/dynamic_wearer.py)."""

    phase: int
    event: int
    stride: int
    cycle_percent: float
    speed: float
    stride_time: float
    ankle_angle_intended: float
    toe_angle_intended: float
    ankle_angle: float
    toe_angle: float
    ankle_device_torque: float
    toe_device_torque: float
    ankle_wearer_torque: float
    toe_wearer_torque: float
    ankle_moment_demand: float
    vertical_grf: float
    center_of_pressure: float
    # the dynamic wearer's body (NaN where the prescribed wearer has no such quantity)
    pelvis_x: float = math.nan
    pelvis_z: float = math.nan
    pelvis_pitch: float = math.nan
    exo_hip_angle: float = math.nan
    exo_knee_angle: float = math.nan
    other_hip_angle: float = math.nan
    other_knee_angle: float = math.nan
    other_ankle_angle: float = math.nan
    other_toe_angle: float = math.nan
    exo_hip_wearer_torque: float = math.nan
    exo_knee_wearer_torque: float = math.nan
    other_hip_wearer_torque: float = math.nan
    other_knee_wearer_torque: float = math.nan
    other_ankle_wearer_torque: float = math.nan
    other_toe_wearer_torque: float = math.nan
    exo_hip_wearer_power: float = math.nan
    exo_knee_wearer_power: float = math.nan
    exo_ankle_wearer_power: float = math.nan
    exo_toe_wearer_power: float = math.nan
    other_hip_wearer_power: float = math.nan
    other_knee_wearer_power: float = math.nan
    other_ankle_wearer_power: float = math.nan
    other_toe_wearer_power: float = math.nan
    heel_normal_force: float = math.nan
    heel_tangential_force: float = math.nan
    forefoot_normal_force: float = math.nan
    forefoot_tangential_force: float = math.nan
    toe_normal_force: float = math.nan
    toe_tangential_force: float = math.nan
    work_device_ankle: float = math.nan
    work_device_toe: float = math.nan
    work_exo_hip: float = math.nan
    work_exo_knee: float = math.nan
    work_exo_ankle: float = math.nan
    work_exo_toe: float = math.nan
    work_other_hip: float = math.nan
    work_other_knee: float = math.nan
    work_other_ankle: float = math.nan
    work_other_toe: float = math.nan
    work_guide_x: float = math.nan
    work_guide_z: float = math.nan
    work_guide_pitch: float = math.nan
    work_limits: float = math.nan
    work_damping: float = math.nan
    work_contact: float = math.nan
    energy_change: float = math.nan
    # the true time of `event` [s]; NaN when no event (a late-confirmed MS keeps its own time)
    event_time: float = math.nan


@dataclass(frozen=True, slots=True)
class Feedback:
    """Everything `read()` returns."""

    time: float  # the backend's own clock [s] (sim time for a simulator)
    joints: Mapping[str, RawJointReading]
    foot: FootReading
    ground_truth: GroundTruth | None = None
    feedback_frozen: bool = False  # the backend knows its feedback stopped updating
    extra: Mapping[str, float] = field(default_factory=dict)
    # Faults a driver latched (joint or node -> reason, e.g. a drive's EMCY code or a lost
    # heartbeat), reported until the backend's own reset clears them.
    faults: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class JointCommand:
    """Set-point for one joint; `current=None` is open circuit (DISABLED)."""

    current: float | None  # winding current [A]

    def __post_init__(self) -> None:
        if self.current is not None and not math.isfinite(self.current):
            raise ValueError(f"JointCommand.current must be finite or None, got {self.current!r}")


@runtime_checkable
class Backend(Protocol):
    """The contract (see the module docstring). `tests/hardware/test_backend_conformance.py`
    runs every registered backend through it."""

    name: str

    def configure(self, params: Mapping[str, Any]) -> None:
        """Apply parameters; raise BackendError naming a bad one and its allowed range."""

    def read(self) -> Feedback:
        """Feedback now. Must not advance time."""

    def write(self, commands: Mapping[str, JointCommand], dt: float) -> None:
        """Hold these set-points; a simulator advances by dt [s] (> 0)."""

    def close(self) -> None:
        """Release the hardware (open circuit). Idempotent. After it, read() and write()
        raise BackendError until configure() is called again (no stale feedback)."""


def available_backends() -> list[str]:
    """Names registered in the entry-point group."""
    return sorted(ep.name for ep in entry_points(group=ENTRY_POINT_GROUP))


def load_backend(name: str, **kwargs: Any) -> Backend:
    """Instantiate the backend registered under `name`."""
    matches = [ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name == name]
    if not matches:
        raise BackendError(
            f"backend {name!r} not found; registered backends: {available_backends() or 'none'}"
        )
    cls = matches[0].load()
    backend = cls(**kwargs)
    if not isinstance(backend, Backend):
        raise BackendError(f"backend {name!r} ({cls!r}) does not implement the Backend protocol")
    return backend
