"""Closed loop without ROS: the `sim` backend (SEA plants + wearer + sensors) under the pure HAL
core (calibration, device derivation, safety layer) with the impedance controllers at 1 kHz,
fed the simulator's ground-truth phase (the detector has its own tests). Used by the closed-loop
tests and by bench/impedance.py.

Foot cases (the paper's experiment): rigid_plate = toe locked in the plant, no toe command
(the HAL holds it open circuit); passive_toe = toe motor open circuit, the toe bends against
Spring 2 as the transmission allows; active_toe = toe controller on. The ankle assists in all.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.gait_phase.detector import DetectorInput, GaitPhaseDetector
from exo_pantoe_control.gait_phase.params import DetectorParams
from exo_pantoe_control.hardware.calibration import Calibration, Offsets
from exo_pantoe_control.hardware.core import HalCommand, HalCore
from exo_pantoe_control.impedance.controller import (
    PhaseInfo,
    SeaImpedanceController,
    for_joint,
)
from exo_pantoe_control.impedance.params import ControllerParams
from exo_pantoe_control.safety import MODE_CURRENT, MODE_DISABLED, Status
from exo_pantoe_sim.backend import SimBackend
from exo_pantoe_sim.sensors import DEFAULT_SENSORS

CASES: tuple[str, ...] = ("rigid_plate", "passive_toe", "active_toe")
FIELDS = (
    "time",
    "phase",
    "cycle",
    "stride",
    "desired",
    "measured",
    "current",
    "motor_current",
    "spring_energy",
    "joint_angle",
    "joint_velocity",
    "spring_deflection",
    "mode",
    "saturated",
    "demand",
    "transparent",
    "used_phase",
    "used_cycle",
    "status",
    "temperature",
    "current_limit",
)
RATE_HZ = 1000.0


@dataclass
class Trace:
    """Per-tick arrays of one joint (numpy after `finish`)."""

    data: dict[str, Any] = field(default_factory=lambda: {k: [] for k in FIELDS})
    inputs: list[tuple[Any, PhaseInfo]] = field(default_factory=list)  # if keep_inputs

    def add(self, **values: float) -> None:
        for k, v in values.items():
            self.data[k].append(v)

    def finish(self) -> None:
        self.data = {k: np.asarray(v, dtype=float) for k, v in self.data.items()}

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]


def controllers_for(
    case: str, ankle: Mapping[str, Any] | None = None, toe: Mapping[str, Any] | None = None
) -> dict[str, SeaImpedanceController]:
    """The controllers a case runs (the toe controller only in active_toe)."""
    if case not in CASES:
        raise ValueError(f"case: {case!r} is not one of {CASES}")
    joints = {"ankle": ankle} if case != "active_toe" else {"ankle": ankle, "toe": toe}
    return {
        j: for_joint(
            ControllerParams.from_mapping(j, {"nominal_period": 1.0 / RATE_HZ, **dict(o or {})}),
            DEVICE.joint(j),
        )
        for j, o in joints.items()
    }


def run_closed_loop(
    case: str = "active_toe",
    strides: int = 20,
    *,
    seed: int = 1,
    ankle: Mapping[str, Any] | None = None,
    toe: Mapping[str, Any] | None = None,
    sim: Mapping[str, Any] | None = None,
    keep_inputs: bool = False,
    phase_source: str = "truth",
) -> dict[str, Trace]:
    """Run `strides` strides of `case`; per joint a Trace (and, if `keep_inputs`, every
    (JointSample, PhaseInfo) the controller was given). `phase_source`: "truth" (the
    simulator's noise-free contact model) or "detector" (the gait_phase core on the HAL's
    foot samples, default parameters)."""
    if phase_source not in ("truth", "detector"):
        raise ValueError(f"phase_source: {phase_source!r} is not one of truth, detector")
    detector = GaitPhaseDetector(DetectorParams.from_mapping({}))
    ctrls = controllers_for(case, ankle, toe)
    backend = SimBackend()
    backend.configure({"seed": seed, "rigid_plate": case == "rigid_plate", **dict(sim or {})})
    core = HalCore(
        backend, DEVICE, rate_hz=RATE_HZ, command_timeout=0.005, expected_commands=list(ctrls)
    )
    # Calibrate with the sim's known sensor offsets: the calibrate service assumes the zero
    # pose, and at t = 0 the wearer's toe is not flat (14.6 deg at heel strike).
    calibration = Calibration(core.joints)
    calibration.offsets = {
        j: Offsets(DEFAULT_SENSORS[j].encoder_offset_counts, DEFAULT_SENSORS[j].deflection_offset)
        for j in core.joints
    }
    calibration.calibrated = True
    core.calibration = calibration
    core.activate()
    end = backend.wearer.stride_start(strides)
    traces = {j: Trace() for j in core.joints}
    while core.tick * core.dt < end:
        ts = core.sample()
        gt = ts.ground_truth
        assert gt is not None
        if phase_source == "truth":
            phase = PhaseInfo(ts.tick, gt.phase, gt.cycle_percent)
        else:
            f = ts.foot
            out = detector.update(
                DetectorInput(
                    time=ts.time,
                    tick=ts.tick,
                    heel=f.heel_force,
                    forefoot=f.forefoot_force,
                    toe=f.toe_force,
                    vertical_load=f.vertical_load,
                    ankle_angle=ts.joints["ankle"].joint_angle,
                    toe_angle=ts.joints["toe"].joint_angle,
                )
            )
            phase = PhaseInfo(out.tick, int(out.phase), out.cycle_percent)
        commands: dict[str, HalCommand | None] = {}
        for j in core.joints:
            s = ts.joints[j]
            ctrl = ctrls.get(j)
            current: float | None = None
            desired, mode, sat, transp = math.nan, 0, False, True
            if ctrl is not None:
                current, st = ctrl.update(s, phase)
                desired, mode, sat, transp = (
                    st.desired_torque,
                    st.mode,
                    st.saturated,
                    st.transparent,
                )
                commands[j] = HalCommand(
                    MODE_DISABLED if current is None else MODE_CURRENT, current or 0.0, ts.tick
                )
            if keep_inputs:
                traces[j].inputs.append((s, phase))
            plant = backend.plant(j)
            traces[j].add(
                time=ts.time,
                phase=gt.phase,
                cycle=gt.cycle_percent,
                used_phase=phase.phase,
                used_cycle=phase.cycle_percent,
                stride=gt.stride,
                desired=desired,
                measured=s.joint_torque,
                current=math.nan if current is None else current,
                motor_current=s.motor_current,
                spring_energy=plant.spring_energy(),
                joint_angle=s.joint_angle,
                joint_velocity=s.joint_velocity,
                spring_deflection=s.spring_deflection,
                mode=mode,
                saturated=float(sat),
                demand=gt.ankle_moment_demand,
                transparent=float(transp),
                status=s.status,
                temperature=s.winding_temperature,
                current_limit=s.current_limit,
            )
        core.step(commands)
    core.close()
    for tr in traces.values():
        tr.finish()
    return traces


LIMIT_BITS = int(
    Status.LIMIT_CURRENT
    | Status.LIMIT_THERMAL
    | Status.LIMIT_ROM
    | Status.COMMAND_REJECTED
    | Status.FAULT_WATCHDOG
    | Status.FAULT_LIMIT
    | Status.FAULT_ESTOP
    | Status.FAULT_LOCKSTEP
)


def limit_ticks(trace: Trace) -> int:
    """Ticks whose sample reports a limit, a rejected command or a latched fault."""
    return int(np.count_nonzero(trace["status"].astype(np.int64) & LIMIT_BITS))


def stance_tracking(trace: Trace, skip_strides: int = 1) -> tuple[float, float]:
    """(RMS of desired - measured joint torque over stance [N m], peak |desired| [N m])."""
    m = (trace["phase"] >= 1) & (trace["phase"] <= 4) & (trace["stride"] >= skip_strides)
    err = trace["desired"][m] - trace["measured"][m]
    return float(np.sqrt(np.mean(err**2))), float(np.max(np.abs(trace["desired"][m])))
