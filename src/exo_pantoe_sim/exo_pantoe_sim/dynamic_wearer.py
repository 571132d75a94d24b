"""The dynamic wearer behind the `sim` backend (`wearer: dynamic`, issue 14).

The SEA plants of the `sim` backend push on the MuJoCo body (body/): the exo ankle and toe are
body joints integrated only by MuJoCo, each SEA coupled substep by substep
(body/coupling.py). What the HAL reads is unchanged in kind: the SEAs' encoder / spring /
current sensors (sensors.py), and foot sensors that read the normal force of the body's
contact in their regions (foot.py's sensor model on the touch sensors). The ground truth is
marked on the contact (body/events.py); cycle percent and stride time are the reference
gait's clock; the moment demand is the prescribed wearer's at that clock (what a controller
assisting as a fraction of normal walking's moment asks for).

Foot cases: `rigid_plate` is the body model with the exo toe welded (no toe joint), the toe
SEA then a plant of its own with its joint locked at 0 (its motor can still wind its spring);
passive and active toe keep the toe hinge and differ only in the toe current the controller
sends. What is refused, each with its reason: `free_limb` (there is no limb without a body),
a speed without a shipped reference gait, and a speed schedule (the body walks one gait).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from operator import itemgetter
from typing import Any

import numpy as np

from exo_pantoe_control.device import DeviceDescription
from exo_pantoe_control.hardware.backend import BackendError, GroundTruth
from exo_pantoe_sim.body import coupled_tick, events_kernel, reference, truth_kernel
from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body.coupling import DeviceCoupling, external_plants
from exo_pantoe_sim.body.energy import EnergyBook
from exo_pantoe_sim.body.errors import BodyError, RunEndedError
from exo_pantoe_sim.body.events import GroundTruthEvents
from exo_pantoe_sim.body.foot_forces import FootForceSensors
from exo_pantoe_sim.body.mjcf import WEARER_JOINTS
from exo_pantoe_sim.body.sim import BodySim
from exo_pantoe_sim.sea import FREE_LIMB, PlantOptions, SeaPlant
from exo_pantoe_sim.wearer import Wearer, WearerParams

_ANKLE, _TOE = WEARER_JOINTS.index("ankle_r"), WEARER_JOINTS.index("toe_r")
# SimGroundTruth's names of the body's joints (WEARER_JOINTS order; r = the exo leg)
GT_JOINTS = tuple(
    f"{'exo' if leg == 'r' else 'other'}_{j}"
    for leg, j in (w.split("_")[::-1] for w in WEARER_JOINTS)
)
# EnergyBook term -> SimGroundTruth field
_WORK_FIELDS = {
    "device_ankle": "work_device_ankle",
    "device_toe": "work_device_toe",
    **{f"wearer_{w}": f"work_{g}" for w, g in zip(WEARER_JOINTS, GT_JOINTS, strict=True)},
    **{f"guide_{a}": f"work_guide_{a}" for a in ("x", "z", "pitch")},
    "limits": "work_limits",
    "damping": "work_damping",
    "contact": "work_contact",
}


def _moment_demand(gait: Any, body_mass: float, seed: int) -> np.ndarray:
    """The prescribed wearer's ankle moment demand per tick of the reference clock [N m]
    (noise-free: one stride of it, sampled at the same cycle fractions)."""
    wearer = Wearer(
        WearerParams(speed=gait.speed, body_mass=body_mass, stride_cv=0.0, amplitude_cv=0.0),
        seed,
    )
    start, duration = wearer.stride_start(1), wearer.stride_duration(1)
    return np.array(
        [wearer.state(start + duration * k / gait.n).ankle_moment_demand for k in range(gait.n)]
    )


def _gait(values: Mapping[str, Any]) -> Any:
    """The reference gait these `sim` values walk, or BackendError saying why there is none."""
    why = ""
    if values["free_limb"]:
        why = "free_limb needs the prescribed wearer (the dynamic wearer is a body, not a limb)"
    elif values["speed_schedule"]:
        why = "speed_schedule needs the prescribed wearer (the body walks one reference gait)"
    else:
        try:
            return reference.load(
                float(values["speed"]),
                foot_case="rigid_plate" if values["rigid_plate"] else None,  # its own gait
                strength=float(values["strength"]),  # a weak ankle's own gait where shipped
            )
        except BodyError as exc:
            why = f"speed {values['speed']} m/s: {exc}"
    raise BackendError(f"sim backend (wearer: dynamic): {why}")


class DynamicWearer:
    """The body, its coupling to the SEA plants, its contact sensing and events."""

    def __init__(self, values: Mapping[str, Any], device: DeviceDescription, seed: int) -> None:
        self.gait = _gait(values)
        self.foot_case = "rigid_plate" if values["rigid_plate"] else "active_toe"
        try:
            p = body_params.load().with_values(
                body_mass=float(values["body_mass"]), strength=float(values["strength"])
            )
            self.sim = BodySim(p, self.gait, foot_case=self.foot_case)
        except BodyError as exc:
            raise BackendError(f"sim backend (wearer: dynamic): {exc}") from exc
        ambient = float(values["ambient_temperature"])
        plants = external_plants(device, ambient)
        if self.foot_case == "rigid_plate":
            toe = SeaPlant(
                device.joint("toe"),
                PlantOptions(
                    limb_inertia=float(values["toe_device_inertia"]),
                    locked=True,
                    ambient_temperature=ambient,
                ),
            )
            toe.reset(0.0)
            plants = {"ankle": plants["ankle"]}
            self.locked_toe: SeaPlant | None = toe
        else:
            self.locked_toe = None
        self.coupling = DeviceCoupling(self.sim.model, self.sim.data, plants)
        self.sim.device = self.coupling
        self.book = EnergyBook(self.sim)
        self.sim.energy_book = self.book
        self.foot_forces = FootForceSensors(self.sim.model, p)
        names = list(self.coupling.names)
        self._ankle_k = names.index("ankle")
        self._toe_k = names.index("toe") if "toe" in names else -1
        self._gt_order, self._gt_built = _field_order([_WORK_FIELDS[n] for n in self.book.names])
        self._plants: dict[str, SeaPlant] = dict(plants)
        if self.locked_toe is not None:
            self._plants["toe"] = self.locked_toe
        self.tick = float(p["tick"])
        self.weight = float(p["body_mass"]) * float(p["gravity"])
        self.events = GroundTruthEvents(self.weight)
        self.demand = _moment_demand(self.gait, float(values["body_mass"]), seed)
        s = self.sim.sensors
        self._regions = s.regions["r"]
        self._sole = s.grf["r"]
        self._tau = s.tau
        self._sens = self.sim.data.sensordata
        self._per_tick_reads(s)
        # False: the tick as sim.tick() and _mark (the reference the compiled one is tested on)
        self.compiled_tick = True
        self._pending = 0.0  # s of a write not yet stepped (dt not a multiple of the tick)
        self.ended = ""  # why the body stopped (a fall or an instability), once it has
        self._strides = -1
        self._event = 0
        self._phase = 0
        # coupled_tick.after's arguments after the step's own (the body walks one gait: its
        # check arguments are never repacked by a retarget)
        self._after_fixed = (
            *self.book.kernel_head,
            self.book.scratch,
            *self.coupling.kernel_args,
            *self.sim.check_args,
            self.events.state,
            self.events.params,
            *self._mark_cols,
        )
        # ... and after the marker's: the next tick's controls (BodySim.controls_tail less
        # what coupled_tick.after has already)
        _, kt, bt, ctrl_gx, hip_l, _, _, _, pitch_dof, pitch_ref, _ = self.sim.controls_tail
        self._after_end = (
            self.sim.data.ctrl,
            self.sim.table,
            kt,
            bt,
            ctrl_gx,
            hip_l,
            pitch_dof,
            pitch_ref,
        )
        self._controls_tick = -1  # the tick whose controls are in ctrl (the compiled tick's)
        self._start_velocity = self.book.start_velocity
        self._mj_step = self.sim.mj.mj_step
        self._mark(0.0)
        self._event_in_write = self._event
        self._event_time_in_write = self._event_time

    # ---- stepping ------------------------------------------------------------------------
    def step(self, commands: Mapping[str, Any], dt: float) -> int:
        """Hold each JointCommand's current [A] (hardware.backend; a joint without one is open
        circuit) for dt [s]: whole body ticks, the remainder carried to the next write.
        Returns the number of ticks stepped. A fall ends the body (`ended`: reported as a
        latched fault in the feedback, the body not stepped again)."""
        # what set_currents holds, without its key check (every key is a coupled joint's by
        # construction)
        held = [None if (c := commands.get(n)) is None else c.current for n in self._coupled]
        self.coupling.hold(held)
        toe = commands.get("toe") if self.locked_toe is not None else None
        locked_toe_current = None if toe is None else toe.current
        self._pending += dt
        n = int(self._pending / self.tick + 1e-9)
        self._pending -= n * self.tick
        self._event_in_write = 0
        self._event_time_in_write = math.nan
        for _ in range(n):
            if self.ended:
                break  # the body fell: it is not stepped again (its fault stays reported)
            try:
                if self.compiled_tick:
                    self._tick()
                else:
                    self.sim.tick()
                    self._mark(float(self.sim.data.time))
            except RunEndedError as exc:
                # Reported as a latched fault in the feedback (the HAL latches it on every
                # joint and the run ends saying why), not raised: the HAL still has to write
                # its open circuit, and a raise there would hide the cause.
                self.ended = f"the body's run ended: {exc}"
                break
            if self.locked_toe is not None:
                self.locked_toe.step(locked_toe_current, self.tick, FREE_LIMB)
            if self._event:
                self._event_in_write = self._event  # several in one write: the latest
                self._event_time_in_write = self._event_time
        return n

    def _per_tick_reads(self, s: Any) -> None:
        """Index lists the per-tick reads pick with (`operator.itemgetter` on one `tolist()`
        of a MuJoCo array: a numpy call per element, or on a 3-10 element array, costs more
        than the whole pick; bench/dynamic_wearer.py), and truth_kernel.fill's fixed
        arguments."""
        sim = self.sim
        heel, fore, toe = self._regions
        self._mark_cols = (heel, fore, *self._sole)
        self._mark_pick = itemgetter(*self._mark_cols)
        self._region_pick = itemgetter(heel, fore, toe)
        # WEARER_JOINTS columns of qpos / qvel / sensordata; -1: a welded toe (reads 0.0)
        q_at, v_at, t_at = (np.full(len(WEARER_JOINTS), -1, dtype=np.int64) for _ in range(3))
        for j, c in enumerate(sim.cols.tolist()):
            q_at[c] = int(sim.qadr[j])
            v_at[c] = int(sim.dadr[j])
            t_at[c] = s.tau.start + j
        self._coupled = self.coupling.names
        g = self.gait
        d = sim.data
        feet = self.foot_forces
        # truth_kernel.fill's arguments: the scratch and order, the gait's; then the body's
        self._gt_out = np.zeros(len(self._gt_order))
        self._gt_head: tuple[Any, ...] = (
            self._gt_out,
            np.zeros(self._gt_built),
            np.ascontiguousarray(self._gt_order, dtype=np.int64),
        )
        self._gt_gait: tuple[Any, ...] = (
            g.n,
            g.speed,
            g.stride_time,
            np.ascontiguousarray(g.q[:, [_ANKLE, _TOE]]),  # per phase index: ankle, toe [rad]
            np.ascontiguousarray(self.demand, dtype=np.float64),
            d.qpos,
            d.qvel,
            self._sens,
            q_at,
            v_at,
            t_at,
            np.ascontiguousarray(_BODY_COLS, dtype=np.int64),
            np.ascontiguousarray(sim.root_q, dtype=np.int64),
            self.coupling.torques,
            self._ankle_k,
        )
        self._gt_feet: tuple[Any, ...] = (
            _ANKLE,
            _TOE,
            *self._sole,
            feet.index,
            d.xpos,
            d.xmat,
            feet.rear,
            feet.heel_offset,
            d.energy,
        )
        self._gt_cop = GroundTruth._fields.index("center_of_pressure") - 3

    def _tick(self) -> None:
        """`sim.tick()` (the coupling and the book attached) and `_mark` at its end, as one
        compiled call after each mj_step, `coupled_tick.before` only where no tick has set
        the controls (body/coupled_tick.py: the same kernels in the same order, the same
        bits). Written for cost (bench/dynamic_wearer.py): each Python
        step here costs about as much as a kernel's arithmetic."""
        sim = self.sim
        tick = sim.tick_count
        if self._controls_tick != tick:  # the first tick (else the last one's end set them)
            coupled_tick.before(*sim.controls_args(), self._start_velocity)
        step_rows, fixed, fixed_end = self.book.step_rows, self._after_fixed, self._after_end
        m, d, last = sim.model, sim.data, sim.substeps - 1
        row, guide_x = sim.controls_at(tick + 1)
        event = 0
        for k in range(last + 1):
            self._mj_step(m, d)
            event = coupled_tick.after(
                k == last, d.time, row, guide_x, *step_rows(), *fixed, *fixed_end
            )
        sim.tick_count = tick + 1
        self.coupling.rows_ahead = True  # the plants take their rows when next read (`plants`)
        if event == 0:  # events_kernel.NONE: the common tick
            self._event = 0
            self._controls_tick = tick + 1
        elif event == coupled_tick.RUN_CHECK_TRIPPED:
            sim.raise_ended()
        else:
            self._marked(event, d.time)
            self._controls_tick = tick + 1

    def _mark(self, t: float) -> None:
        """Mark the events of the contact now, at time t [s]."""
        events = self.events
        self._marked(
            events_kernel.update_sensed(
                events.state, events.params, t, self._sens, *self._mark_cols
            ),
            t,
        )

    def _marked(self, event: int, t: float) -> None:
        """Take the marker's answer at time t (events_kernel.update_sensed's)."""
        if event < 0:  # cold path: name the value
            heel, fore, s0, s1 = self._mark_pick(self._sens.tolist())
            self.events.refuse(event, t, {"heel": heel, "forefoot": fore, "total": s0 + s1})
        state = self.events.state
        self._event = event
        self._event_time = state.item(events_kernel.S_EVENT_TIME)
        self._phase = int(state.item(events_kernel.S_PHASE))
        if event == events_kernel.HS:
            self._strides += 1

    # ---- sensing -------------------------------------------------------------------------
    @property
    def plants(self) -> dict[str, SeaPlant]:
        """The SEA plant per device joint (a welded toe's own), up to date."""
        self.coupling.take_back()
        return self._plants

    def region_loads(self) -> tuple[float, float, float]:
        """True normal force of the exo foot's heel, forefoot and toe regions [N]."""
        heel, fore, toe = self._region_pick(self._sens.tolist())
        return max(heel, 0.0), max(fore, 0.0), max(toe, 0.0)

    def locked_toe_torque(self) -> float:
        """The welded toe's SEA torque [N m] (its plant is not coupled to the body)."""
        return self._plants["toe"].device_torque()

    def ground_truth(self) -> GroundTruth:
        """This tick's truth (SimGroundTruth's fields; a welded toe reads 0 torque and work),
        from truth_kernel.fill (written for cost: bench/dynamic_wearer.py)."""
        book = self.book
        coupling = self.coupling
        toe_device = (
            coupling.torques.item(self._toe_k) if self._toe_k >= 0 else self.locked_toe_torque()
        )
        energy0 = book.energy0
        args: tuple[Any, ...] = (
            *self._gt_head,
            self.sim.phase_index(),
            *self._gt_gait,
            toe_device,
            *self._gt_feet,
            energy0 is not None,
            0.0 if energy0 is None else energy0,
            book.accumulators,
        )
        nans = truth_kernel.fill(*args)
        values = self._gt_out.tolist()
        # A NaN becomes the math.nan object, so that two equal runs' ground truths compare
        # equal (a tuple compares NaN by identity). The centre of pressure is NaN in every
        # swing: the common case is that one alone.
        if nans:
            if nans == 1 and math.isnan(values[self._gt_cop]):
                values[self._gt_cop] = math.nan
            else:
                values = [math.nan if math.isnan(v) else v for v in values]
        counts = (self._phase, self._event_in_write, max(self._strides, 0))
        return GroundTruth._make((*counts, *values, self._event_time_in_write))


# the body joints whose angle and wearer torque have fields of their own (the exo ankle's and
# toe's are GroundTruth's ankle_/toe_ fields)
_BODY_COLS = np.array([i for i in range(len(WEARER_JOINTS)) if i not in (_ANKLE, _TOE)])
_HEAD = [
    "cycle_percent",
    "speed",
    "stride_time",
    "ankle_angle_intended",
    "toe_angle_intended",
    "ankle_angle",
    "toe_angle",
    "ankle_device_torque",
    "toe_device_torque",
    "ankle_wearer_torque",
    "toe_wearer_torque",
    "ankle_moment_demand",
    "vertical_grf",
    "heel_normal_force",
    "forefoot_normal_force",
    "toe_normal_force",
    "heel_tangential_force",
    "forefoot_tangential_force",
    "toe_tangential_force",
    "energy_change",
    "work_exo_toe",
]


def _field_order(work_fields: list[str]) -> tuple[np.ndarray, int]:
    """Index of GroundTruth's float fields (all after phase, event, stride) into the values
    truth_kernel.fill builds, in this order: _HEAD, pelvis, body angles, body torques,
    powers, works, and the centre of pressure; and how many it builds."""
    joints = [GT_JOINTS[i] for i in _BODY_COLS]
    names = [
        *_HEAD,
        "pelvis_x",
        "pelvis_z",
        "pelvis_pitch",
        *(f"{j}_angle" for j in joints),
        *(f"{j}_wearer_torque" for j in joints),
        *(f"{j}_wearer_power" for j in GT_JOINTS),
        *work_fields,
        "center_of_pressure",
    ]
    if "work_exo_toe" in work_fields:  # the toe's own book, not _HEAD's placeholder
        names[_HEAD.index("work_exo_toe")] = ""
    if GroundTruth._fields[-1] != "event_time":
        raise BodyError("ground truth: event_time must be GroundTruth's last field")
    fields = GroundTruth._fields[3:-1]
    missing = set(fields) - set(names)
    if missing or len(set(names) - {""}) != len(names) - names.count(""):
        raise BodyError(f"ground truth: fields without a value: {sorted(missing)}")
    return np.array([names.index(f) for f in fields]), len(names)
