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
from typing import Any

import numpy as np

from exo_pantoe_control.device import DeviceDescription
from exo_pantoe_control.hardware.backend import BackendError, GroundTruth
from exo_pantoe_sim.body import params as body_params
from exo_pantoe_sim.body import reference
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
        self._gt_order = _field_order([_WORK_FIELDS[n] for n in self.book.names])
        self.plants: dict[str, SeaPlant] = dict(plants)
        if self.locked_toe is not None:
            self.plants["toe"] = self.locked_toe
        self.tick = float(p["tick"])
        self.weight = float(p["body_mass"]) * float(p["gravity"])
        self.events = GroundTruthEvents(self.weight)
        self.demand = _moment_demand(self.gait, float(values["body_mass"]), seed)
        s = self.sim.sensors
        self._regions = s.regions["r"]
        self._sole = s.grf["r"]
        self._tau = s.tau
        self._pending = 0.0  # s of a write not yet stepped (dt not a multiple of the tick)
        self.ended = ""  # why the body stopped (a fall or an instability), once it has
        self._strides = -1
        self._event = 0
        self._phase = 0
        self._sens = self.sim.data.sensordata
        self._mark(0.0)
        self._event_in_write = self._event
        self._event_time_in_write = self._event_time

    # ---- stepping ------------------------------------------------------------------------
    def step(self, currents: Mapping[str, float | None], dt: float) -> int:
        """Hold `currents` [A] for dt [s]: whole body ticks, the remainder carried to the next
        write. Returns the number of ticks stepped. A fall ends the body (`ended`: reported
        as a latched fault in the feedback, the body not stepped again)."""
        coupled = {n: currents.get(n) for n in self.coupling.names}
        self.coupling.set_currents(coupled)
        self._pending += dt
        n = int(self._pending / self.tick + 1e-9)
        self._pending -= n * self.tick
        self._event_in_write = 0
        self._event_time_in_write = math.nan
        for _ in range(n):
            if self.ended:
                break  # the body fell: it is not stepped again (its fault stays reported)
            try:
                self.sim.tick()
            except RunEndedError as exc:
                # Reported as a latched fault in the feedback (the HAL latches it on every
                # joint and the run ends saying why), not raised: the HAL still has to write
                # its open circuit, and a raise there would hide the cause.
                self.ended = f"the body's run ended: {exc}"
                break
            if self.locked_toe is not None:
                self.locked_toe.step(currents.get("toe"), self.tick, FREE_LIMB)
            self._mark(float(self.sim.data.time))
            if self._event:
                self._event_in_write = self._event  # several in one write: the latest
                self._event_time_in_write = self._event_time
        return n

    def _mark(self, t: float) -> None:
        sens = self._sens
        heel, fore, _toe = (float(sens[i]) for i in self._regions)
        total = float(sens[self._sole[0]] + sens[self._sole[1]])
        marked = self.events.update(t, max(heel, 0.0), max(fore, 0.0), max(total, 0.0))
        self._event = int(marked.event)
        self._event_time = float(marked.event_time)
        self._phase = int(marked.phase)
        if marked.event == 1:  # HS
            self._strides += 1

    # ---- sensing -------------------------------------------------------------------------
    def region_loads(self) -> tuple[float, float, float]:
        """True normal force of the exo foot's heel, forefoot and toe regions [N]."""
        sens = self._sens
        heel, fore, toe = (max(float(sens[i]), 0.0) for i in self._regions)
        return heel, fore, toe

    def locked_toe_torque(self) -> float:
        """The welded toe's SEA torque [N m] (its plant is not coupled to the body)."""
        return self.plants["toe"].device_torque()

    def ground_truth(self) -> GroundTruth:
        """This tick's truth (SimGroundTruth's fields; a welded toe reads 0 torque and work).

        Written for cost (bench/dynamic_wearer.py): every float field in one array, put into
        GroundTruth's field order by an index made once (`_field_order`)."""
        sim, gait = self.sim, self.gait
        k = sim.phase_index()
        d = sim.data
        q, qd = sim.joint_angles(), sim.joint_velocities()
        tau = np.zeros(len(WEARER_JOINTS))
        tau[sim.cols] = self._sens[self._tau]
        feet = self.foot_forces.read(d)
        book = self.book
        sens = self._sens
        coupled = self.coupling.torques
        toe_device = coupled[self._toe_k] if self._toe_k >= 0 else self.locked_toe_torque()
        head = (
            100.0 * k / gait.n,
            gait.speed,
            gait.stride_time,
            gait.q[k, _ANKLE],
            gait.q[k, _TOE],
            q[_ANKLE],
            q[_TOE],
            coupled[self._ankle_k],
            toe_device,
            tau[_ANKLE],
            tau[_TOE],
            self.demand[k],
            sens[self._sole[0]] + sens[self._sole[1]],
            feet.center_of_pressure,
            *feet.normal,
            *feet.tangential,
            0.0 if book.energy0 is None else book.energy - book.energy0,
            0.0,  # work_exo_toe when a welded toe has no wearer actuator (else unused)
        )
        values = np.concatenate(
            (head, d.qpos[sim.root_q], q[_BODY_COLS], tau[_BODY_COLS], tau * qd, book.settled_work)
        )
        # a NaN (the centre of pressure in swing) becomes the math.nan object again, so that
        # two equal runs' ground truths compare equal (a tuple compares NaN by identity)
        ordered = [math.nan if math.isnan(v) else v for v in values[self._gt_order].tolist()]
        counts = (self._phase, self._event_in_write, max(self._strides, 0))
        return GroundTruth._make((*counts, *ordered, self._event_time_in_write))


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
    "center_of_pressure",
    "heel_normal_force",
    "forefoot_normal_force",
    "toe_normal_force",
    "heel_tangential_force",
    "forefoot_tangential_force",
    "toe_tangential_force",
    "energy_change",
    "work_exo_toe",
]


def _field_order(work_fields: list[str]) -> np.ndarray:
    """Index of GroundTruth's float fields (all after phase, event, stride) into the value
    array `ground_truth` builds: _HEAD, pelvis, body angles, body torques, powers, works."""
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
    ]
    if "work_exo_toe" in work_fields:  # the toe's own book, not _HEAD's placeholder
        names[_HEAD.index("work_exo_toe")] = ""
    if GroundTruth._fields[-1] != "event_time":
        raise BodyError("ground truth: event_time must be GroundTruth's last field")
    fields = GroundTruth._fields[3:-1]
    missing = set(fields) - set(names)
    if missing or len(set(names) - {""}) != len(names) - names.count(""):
        raise BodyError(f"ground truth: fields without a value: {sorted(missing)}")
    return np.array([names.index(f) for f in fields])
