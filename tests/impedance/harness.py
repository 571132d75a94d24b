"""Closed loop without ROS: the SEA plants + the simulated wearer + the device derivation + the
impedance controllers, at 1 ms, fed the wearer's ground-truth phase (the detector is tested in
its own area). Used by the closed-loop tests and by bench/impedance.py.

Foot cases (the paper's experiment): rigid_plate = toe locked in the plant, no toe command;
passive_toe = toe motor open circuit; active_toe = toe controller on. The ankle assists in all.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.impedance.controller import (
    PhaseInfo,
    SeaImpedanceController,
    SeaSample,
    transmission_for,
)
from exo_pantoe_control.impedance.params import ControllerParams
from exo_pantoe_sim.sea import JointLoad, PlantOptions, SeaPlant
from exo_pantoe_sim.wearer import Wearer, WearerParams

CASES: tuple[str, ...] = ("rigid_plate", "passive_toe", "active_toe")
FIELDS = (
    "time",
    "phase",
    "cycle",
    "stride",
    "desired",
    "measured",
    "current",
    "spring_energy",
    "joint_angle",
    "spring_deflection",
    "mode",
    "saturated",
    "demand",
    "transparent",
)


@dataclass
class Trace:
    """Per-tick arrays of one joint (numpy after `finish`)."""

    data: dict[str, Any] = field(default_factory=lambda: {k: [] for k in FIELDS})

    def add(self, **values: float) -> None:
        for k, v in values.items():
            self.data[k].append(v)

    def finish(self) -> None:
        self.data = {k: np.asarray(v, dtype=float) for k, v in self.data.items()}

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]  # type: ignore[no-any-return]


def _load(wearer: Wearer, joint: str, state: Any, inertia: float) -> JointLoad:
    if wearer.params.free_limb:
        return JointLoad()
    if joint == "ankle":
        ref, vel, acc = state.ankle_angle, state.ankle_velocity, state.ankle_acceleration
        k, b = wearer.params.ankle_stiffness, wearer.params.ankle_damping
    else:
        ref, vel, acc = state.toe_angle, state.toe_velocity, state.toe_acceleration
        k, b = wearer.params.toe_stiffness, wearer.params.toe_damping
    return JointLoad(stiffness=k, damping=b, angle_ref=ref, velocity_ref=vel, torque=inertia * acc)


def run_closed_loop(
    case: str = "active_toe",
    strides: int = 20,
    seed: int = 1,
    ankle: Mapping[str, Any] | None = None,
    toe: Mapping[str, Any] | None = None,
    wearer: Mapping[str, Any] | None = None,
    dt: float = 0.001,
) -> dict[str, Trace]:
    if case not in CASES:
        raise ValueError(f"case: {case!r} is not one of {CASES}")
    w = Wearer(WearerParams(**dict(wearer or {})), seed)
    plants: dict[str, SeaPlant] = {}
    ctrls: dict[str, SeaImpedanceController] = {}
    inertia: dict[str, float] = {}
    s0 = w.state(0.0)
    for j in ("ankle", "toe"):
        jd = DEVICE.joint(j)
        inertia[j] = max(w.params.limb_inertia(j), 1e-4)
        locked = case == "rigid_plate" and j == "toe"
        plant = SeaPlant(jd, PlantOptions(limb_inertia=inertia[j], locked=locked))
        plant.choose_substeps(dt, w.params.ankle_stiffness if j == "ankle" else 50.0)
        plant.reset(s0.ankle_angle if j == "ankle" else (0.0 if locked else s0.toe_angle))
        if not locked:
            plant.joint_velocity = s0.ankle_velocity if j == "ankle" else s0.toe_velocity
        plants[j] = plant
        if j == "ankle" or case == "active_toe":
            params = ControllerParams.from_mapping(
                j, {"nominal_period": dt, **dict((ankle if j == "ankle" else toe) or {})}
            )
            ctrls[j] = SeaImpedanceController(params, transmission_for(jd))
    end = w.stride_start(strides)
    traces = {j: Trace() for j in plants}
    n = 0
    prev_defl = {j: plants[j].spring_deflection() for j in plants}
    while n * dt < end:
        t = n * dt
        ws = w.state(t)
        phase = PhaseInfo(n, ws.phase, ws.cycle_percent)
        for j, plant in plants.items():
            jd = plant.joint
            defl = plant.spring_deflection()
            rate = (defl - prev_defl[j]) / dt if n else 0.0
            prev_defl[j] = defl
            d = jd.derive(plant.motor_angle, plant.motor_velocity, defl, rate)
            sample = SeaSample(
                tick=n,
                stamp_ns=round(t * 1e9),
                joint_angle=d.joint_angle,
                joint_velocity=d.joint_velocity,
                spring_force=d.spring_force,
                joint_torque=d.joint_torque,
                moment_arm=d.moment_arm,
                motor_angle=plant.motor_angle,
                motor_velocity=plant.motor_velocity,
                current_limit=jd.motor.peak_current,
            )
            current: float | None = None
            ctrl = ctrls.get(j)
            if ctrl is not None:
                current, state = ctrl.update(sample, phase)
                desired, mode, sat, transp = (
                    state.desired_torque,
                    state.mode,
                    state.saturated,
                    state.transparent,
                )
            else:
                desired, mode, sat, transp = math.nan, 0, False, True
            traces[j].add(
                time=t,
                phase=ws.phase,
                cycle=ws.cycle_percent,
                stride=ws.stride,
                desired=desired,
                measured=d.joint_torque,
                current=math.nan if current is None else current,
                spring_energy=plant.spring_energy(),
                joint_angle=d.joint_angle,
                spring_deflection=defl,
                mode=mode,
                saturated=float(sat),
                demand=ws.ankle_moment_demand if j == "ankle" else math.nan,
                transparent=float(transp),
            )
            plant.step(current, dt, _load(w, j, ws, inertia[j]))
        n += 1
    for tr in traces.values():
        tr.finish()
    return traces
