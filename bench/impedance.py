"""Impedance controllers: update cost, closed-loop force bandwidth, closed-loop tracking.

1. Controller update cost [us per sample], ankle and toe, over samples recorded from a
   closed-loop run; baselines in the same run: a bare Python function call with the same
   arguments, and one 1 ms step of the SEA plant (what the controller answers every tick).
   Goal: <= 50 us per sample (5 % of a 1 kHz tick).
2. Closed-loop force bandwidth (-3 dB of measured / desired spring force, sine dwell on the SEA
   plant with the joint locked, 25 N amplitude about the working force) next to the SEA's
   open-loop natural frequency sqrt(k_eff / M_reflected) / 2 pi (locked output) and the
   velocity-limited bandwidth k v_max / (2 pi F) of that amplitude. Goal: the force loop's
   bandwidth is at least the open-loop natural frequency.
3. Closed loop with the wearer (5 strides): stance torque-tracking RMS / peak desired.
   Goal: <= 10 %.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from exo_pantoe_control.device import DEVICE
from exo_pantoe_control.impedance.controller import (
    PhaseInfo,
    for_joint,
    transmission_for,
)
from exo_pantoe_control.impedance.force_loop import ForceLoop
from exo_pantoe_control.impedance.params import ControllerParams
from exo_pantoe_sim.sea import JointLoad, PlantOptions, SeaPlant
from tests.impedance.harness import run_closed_loop, stance_tracking

GOAL_US = 50.0
GOAL_TRACKING = 0.10
DT = 0.001
AMPLITUDE = 25.0  # N
FREQS = (1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0, 27.0, 33.0, 40.0, 50.0, 65.0, 80.0, 100.0)


def _recorded_inputs(joint: str) -> list[tuple[Any, PhaseInfo]]:
    """The samples and phases a controller saw over 2 closed-loop strides (replayed for timing)."""
    return run_closed_loop("active_toe", 2, seed=3, keep_inputs=True)[joint].inputs


def _bare(sample: Any, phase: Any) -> tuple[Any, Any]:
    return sample, phase


def update_cost(joint: str) -> tuple[float, float, float]:
    """(controller, bare call, plant step) [us per sample]."""
    inputs = _recorded_inputs(joint)
    ctrl = for_joint(ControllerParams.from_mapping(joint), DEVICE.joint(joint))
    t0 = time.perf_counter()
    for s, p in inputs:
        ctrl.update(s, p)
    ours = (time.perf_counter() - t0) / len(inputs) * 1e6
    t0 = time.perf_counter()
    for s, p in inputs:
        _bare(s, p)
    bare = (time.perf_counter() - t0) / len(inputs) * 1e6
    plant = SeaPlant(DEVICE.joint(joint), PlantOptions(limb_inertia=0.01))
    plant.choose_substeps(DT, 400.0)
    plant.reset(0.1 if joint == "toe" else 0.0)
    load = JointLoad(stiffness=400.0, damping=3.0, angle_ref=plant.joint_angle)
    n = 2000
    t0 = time.perf_counter()
    for _ in range(n):
        plant.step(0.1, DT, load)
    step = (time.perf_counter() - t0) / n * 1e6
    return ours, bare, step


def _locked_plant(joint: str) -> tuple[SeaPlant, float]:
    """Plant with the joint locked where the force arm is typical; (plant, working force [N])."""
    jd = DEVICE.joint(joint)
    angle = 0.0 if joint == "ankle" else math.radians(20.0)
    plant = SeaPlant(jd, PlantOptions(limb_inertia=0.01, locked=True, locked_angle=angle))
    plant.choose_substeps(DT)
    plant.reset(angle)
    # The toe spring pulls only: work about 60 N of tension; the ankle about 0 N.
    return plant, (0.0 if joint == "ankle" else 60.0)


def open_loop_natural_frequency(joint: str) -> float:
    """sqrt(k_eff / M_reflected) / 2 pi with the output locked [Hz]."""
    plant, _ = _locked_plant(joint)
    jd = plant.joint
    _, _, dx_dm = jd.spring_geometry(plant.joint_angle, plant.motor_angle)  # [m/rad]
    k_rot = jd.spring_stiffness * dx_dm**2  # spring seen by the rotor [N m/rad]
    return math.sqrt(k_rot / jd.motor.rotor_inertia) / (2.0 * math.pi)


def gain_at(joint: str, freq: float) -> float:
    """|measured / desired| spring-force amplitude at one frequency (sine dwell)."""
    plant, bias = _locked_plant(joint)
    jd = plant.joint
    params = ControllerParams.from_mapping(joint)
    loop = ForceLoop(params.force_loop_gains(), transmission_for(jd))
    cycles = max(4.0, min(20.0, freq * 2.0))
    settle = 0.3
    n = int((settle + cycles / freq) / DT)
    des, meas = [], []
    for i in range(n):
        t = i * DT
        f_d = bias + AMPLITUDE * math.sin(2.0 * math.pi * freq * t)
        f_m = jd.spring_force(plant.spring_deflection())
        terms = loop.update(f_d, f_m, plant.motor_velocity, DT, jd.motor.peak_current)
        plant.step(terms.current, DT)
        if t >= settle:
            des.append(f_d - bias)
            meas.append(f_m - bias)
    d = np.asarray(des)
    m = np.asarray(meas)
    # Amplitude of the fundamental (projection on sin and cos at freq).
    tt = settle + DT * np.arange(len(d))
    basis = np.exp(-2j * np.pi * freq * tt)
    return float(abs(np.sum(m * basis)) / abs(np.sum(d * basis)))


def bandwidth(joint: str) -> tuple[float, list[tuple[float, float]]]:
    """(-3 dB frequency [Hz] (first crossing below 1/sqrt 2, interpolated), the sweep)."""
    sweep = [(f, gain_at(joint, f)) for f in FREQS]
    limit = 1.0 / math.sqrt(2.0)
    prev_f, prev_g = 0.0, 1.0
    for f, g in sweep:
        if g < limit:
            w = (prev_g - limit) / (prev_g - g)
            return prev_f + w * (f - prev_f), sweep
        prev_f, prev_g = f, g
    return math.inf, sweep


def velocity_limited_bandwidth(joint: str) -> float:
    """k v_max / (2 pi F) at the bench amplitude [Hz] (actuators.md's large-force bound)."""
    jd = DEVICE.joint(joint)
    v_max = jd.motor.max_speed * jd.screw_ratio
    return jd.spring_stiffness * v_max / (2.0 * math.pi * AMPLITUDE)


def main() -> dict[str, float]:
    out: dict[str, float] = {}
    print("controller update cost [us/sample] (2 strides of recorded samples)")
    print(
        f"{'joint':8s}{'controller':>12s}{'bare call':>11s}{'plant step':>12s}"
        f"{'ctrl/plant':>12s}  goal <= {GOAL_US:.0f} us"
    )
    for joint in ("ankle", "toe"):
        ours, bare, step = update_cost(joint)
        ok = "met" if ours <= GOAL_US else "NOT met"
        print(f"{joint:8s}{ours:12.1f}{bare:11.2f}{step:12.1f}{ours / step:12.2f}  {ok}")
        out[f"{joint}_update_us"] = ours
        out[f"{joint}_bare_call_us"] = bare
        out[f"{joint}_plant_step_us"] = step
    print(
        "\nclosed-loop force bandwidth, joint locked, "
        f"{AMPLITUDE:.0f} N sine dwell (goal: >= open-loop natural frequency)"
    )
    print(
        f"{'joint':8s}{'-3 dB [Hz]':>12s}{'open-loop fn':>14s}{'ratio':>8s}"
        f"{'v-limited':>11s}  gain at " + " ".join(f"{f:g}" for f in FREQS) + " Hz"
    )
    for joint in ("ankle", "toe"):
        bw, sweep = bandwidth(joint)
        fn = open_loop_natural_frequency(joint)
        vl = velocity_limited_bandwidth(joint)
        ok = "met" if bw >= fn else "NOT met"
        gains = " ".join(f"{g:.2f}" for _, g in sweep)
        print(f"{joint:8s}{bw:12.1f}{fn:14.1f}{bw / fn:8.2f}{vl:11.1f}  {gains}  {ok}")
        out[f"{joint}_bandwidth_hz"] = bw
        out[f"{joint}_open_loop_fn_hz"] = fn
        out[f"{joint}_velocity_limited_hz"] = vl
    print("\nclosed loop with the wearer, active_toe, 5 strides, seed 1")
    tr = run_closed_loop("active_toe", 5, seed=1)
    rms, peak = stance_tracking(tr["ankle"])
    demand = float(np.max(tr["ankle"]["demand"]))
    ok = "met" if rms <= GOAL_TRACKING * peak else "NOT met"
    print(
        f"ankle stance tracking RMS {rms:.3f} N m = {100 * rms / peak:.1f} % of the peak "
        f"desired {peak:.2f} N m (goal <= {100 * GOAL_TRACKING:.0f} %: {ok}); peak biological "
        f"moment {demand:.1f} N m, device peak share {100 * peak / demand:.1f} %"
    )
    out["ankle_tracking_rms_fraction"] = rms / peak
    out["ankle_peak_share"] = peak / demand
    return out


if __name__ == "__main__":
    main()
