"""The device on the body: one external-joint SEA per device joint, stepped with MuJoCo.

Per MuJoCo substep h (`BodySim.tick` calls `before_substep` / `after_substep` around each
mj_step; a model of its own steps with `substep`):
1. each SEA's spring torque at the substep's start (`SeaPlant.device_torque`: MuJoCo's
   semi-implicit Euler applies it as a kick there; see sea.py) is in `qfrc_applied` of its
   joint: put there at the end of the substep before (step 3) or by `sync`;
2. MuJoCo steps (the joint's inertia, limits, contact and wearer torque are MuJoCo's only);
3. each SEA integrates rotor, screw and electrics over the joint's realised motion
   (`SeaPlant.step_external`'s arithmetic), books the device work and the coupling mismatch,
   and puts its torque at the end state into `qfrc_applied` (step 1 of the next substep).
The current set-points are held over a tick (`set_currents`). Running books per device joint
(`books`): device work at the joint, its absolute value, the coupling term and the battery
energy, summed substep by substep (the per-substep EnergyTerms are each plant's `last_energy`).

Step 3 is one compiled call for all plants (`sea_kernel.step_coupled`, the same `advance` that
`SeaPlant.step_external` calls, with the same arguments: the same bits), on state rows the
coupling keeps; each plant takes its row back after it (`SeaPlant.take`), so a plant always
reads as if it had been stepped itself.

The SEA's state is not part of MuJoCo's (`BodySim.get_state` does not save it): a restored body
needs `sync()` and starts its SEAs from rest.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from exo_pantoe_control.device import DEVICE, DeviceDescription
from exo_pantoe_sim import sea_kernel
from exo_pantoe_sim.sea import PlantOptions, SeaPlant
from exo_pantoe_sim.sea_errors import PlantError

# device joint -> the body model's joint (body/mjcf.py: the right leg is the exo leg)
DEVICE_JOINTS: dict[str, str] = {"ankle": "ankle_r", "toe": "toe_r"}


def external_plants(
    device: DeviceDescription = DEVICE, ambient_temperature: float = 298.15
) -> dict[str, SeaPlant]:
    """One external-joint SEA per device joint (the inertia, stops and load are the body's)."""
    return {
        name: SeaPlant(
            device.joint(name),
            PlantOptions(
                limb_inertia=0.0, external_joint=True, ambient_temperature=ambient_temperature
            ),
        )
        for name in DEVICE_JOINTS
    }


@dataclass
class DeviceBooks:
    """Running energy of one device joint since the coupling was made or `clear_books` [J]."""

    work: float = 0.0  # device work at the joint: applied torque x h x mid-step velocity
    abs_work: float = 0.0  # sum over substeps of |work|
    coupling: float = 0.0  # spring's work on the realised path - work (EnergyTerms.coupling)
    battery: float = 0.0


class DeviceCoupling:
    """Steps SEA plants with a MuJoCo model; not thread-safe, one per run."""

    def __init__(
        self,
        model: Any,
        data: Any,
        plants: Mapping[str, SeaPlant],
        joints: Mapping[str, str] = DEVICE_JOINTS,
    ) -> None:
        import mujoco  # lazy: only the body model needs the engine

        self.mj = mujoco
        self.model = model
        self.data = data
        self.h = float(model.opt.timestep)
        self.names = tuple(plants)
        self._plants = [plants[n] for n in self.names]
        self.rows_ahead = False  # the state rows are newer than the plants (take_back)
        qadr: list[int] = []
        dadr: list[int] = []
        for name, plant in zip(self.names, self._plants, strict=True):
            if not plant.options.external_joint:
                raise PlantError(f"{name}: the coupled plant needs PlantOptions.external_joint")
            if name not in joints:
                raise PlantError(f"{name}: no body joint for it; known: {sorted(joints)}")
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joints[name])
            if jid < 0:
                raise PlantError(f"{name}: the body model has no joint '{joints[name]}'")
            if model.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE:
                raise PlantError(f"{name}: body joint '{joints[name]}' is not a hinge")
            qadr.append(int(model.jnt_qposadr[jid]))
            dadr.append(int(model.jnt_dofadr[jid]))
        self.qadr = qadr
        self.dadr = dadr
        n = len(self._plants)
        # sea_kernel.step_coupled's rows, one per plant
        self._params = np.ascontiguousarray(np.stack([p.kernel_params for p in self._plants]))
        self._qpos, self._qvel, self._qfrc = data.qpos, data.qvel, data.qfrc_applied
        self._state = np.zeros((n, sea_kernel.N_STATE))
        self._inputs = np.zeros((n, sea_kernel.N_INPUTS))
        self._books = np.zeros((n, sea_kernel.N_BOOKS))
        self._qadr = np.array(qadr, dtype=np.int64)
        self._dadr = np.array(dadr, dtype=np.int64)
        self.torques = np.zeros(n)  # applied over the last substep [N m]
        self._slots = list(zip(self._plants, qadr, dadr, strict=True))
        # sea_kernel.step_coupled's arguments (all fixed for the run)
        self.kernel_args = (
            self._params,
            self._state,
            self._inputs,
            self.torques,
            self._books,
            self._qpos,
            self._qvel,
            self._qfrc,
            self._qadr,
            self._dadr,
            self.h,
        )
        self.choose_substeps()
        self.sync()

    @property
    def books(self) -> dict[str, DeviceBooks]:
        """The running books per device joint (a snapshot)."""
        return {
            n: DeviceBooks(*row) for n, row in zip(self.names, self._books.tolist(), strict=True)
        }

    def choose_substeps(self, omega_h: float = 0.5) -> None:
        """Each SEA's own substeps per MuJoCo substep: the rotor against its spring and end
        stops (the joint's frequencies are MuJoCo's)."""
        for k, plant in enumerate(self._plants):
            plant.choose_substeps(self.h, 0.0, omega_h)
            self._inputs[k, sea_kernel.U_SUBSTEPS] = plant.substeps
            self._inputs[k, sea_kernel.U_ITERATIONS] = plant.iterations
            self._inputs[k, sea_kernel.U_DECAY] = plant.thermal_decay(self.h)

    def sync(self, motor_angles: Mapping[str, float] | None = None) -> None:
        """Put each SEA at the body's joint angle and velocity, rotor at rest where the spring
        is relaxed (or at `motor_angles`), its torque there into qfrc_applied (the next
        substep's), and clear the torques applied over the last substep (none yet)."""
        qpos, qvel, qfrc = self._qpos, self._qvel, self._qfrc
        for k, (n, (plant, a, d)) in enumerate(zip(self.names, self._slots, strict=True)):
            plant.reset(qpos.item(a), None if motor_angles is None else motor_angles[n])
            plant.joint_velocity = qvel.item(d)
            self._state[k] = plant.kernel_state()
            qfrc[d] = plant.device_torque()
        self.rows_ahead = False
        self.torques[:] = 0.0

    def set_currents(self, currents: Mapping[str, float | None]) -> None:
        """Current set-points [A] (None = open circuit), held until the next call."""
        unknown = sorted(set(currents) - set(self.names))
        if unknown:
            raise PlantError(f"set_currents: unknown joint(s) {unknown}; known: {self.names}")
        self.hold([currents.get(n) for n in self.names])

    def hold(self, currents: list[float | None]) -> None:
        """`set_currents` by position (`names` order), without its key check."""
        u = self._inputs
        for k, c in enumerate(currents):
            if c is None:
                u[k, sea_kernel.U_CURRENT] = 0.0
                u[k, sea_kernel.U_ENABLED] = 0.0
            else:
                u[k, sea_kernel.U_CURRENT] = c
                u[k, sea_kernel.U_ENABLED] = 1.0

    def clear_books(self) -> None:
        self._books[:] = 0.0

    # ---- per substep ----------------------------------------------------------------------
    def before_substep(self) -> None:
        """Nothing: this substep's torques are in qfrc_applied already (the last
        `after_substep` or `sync` put them there)."""

    def after_substep(self) -> None:
        sea_kernel.step_coupled(*self.kernel_args)
        self.rows_ahead = True
        self.take_back()

    @property
    def plants(self) -> list[SeaPlant]:
        """The plants, in `names` order, up to date (`take_back`)."""
        self.take_back()
        return self._plants

    def take_back(self) -> None:
        """Each plant takes its state row back if the rows are ahead: a caller that runs
        `sea_kernel.step_coupled` on `kernel_args` itself (DynamicWearer, body/coupled_tick.py)
        sets `rows_ahead` and leaves this to whoever reads a plant next, as the dynamic
        wearer's `plants` and the backend do (a plant's Python state is a tenth of a tick's
        cost; bench/dynamic_wearer.py)."""
        if self.rows_ahead:
            for plant, row in zip(self._plants, self._state.tolist(), strict=True):
                plant.take(row)
            self.rows_ahead = False

    def substep(self) -> None:
        """One MuJoCo substep of a model stepped without BodySim."""
        self.before_substep()
        self.mj.mj_step(self.model, self.data)
        self.after_substep()
