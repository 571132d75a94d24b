"""A foot's contact forces per sensor region and its centre of pressure, per tick.

Read from MuJoCo's `contact` sensors (body/mjcf.py, reduce="netforce": MuJoCo sums the
matched contacts in C, so a tick's read is a few sensordata values and float operations,
no loop over contacts; compiled, truth_kernel.foot_forces): the heel and forefoot regions
are the contacts inside their sites, the toe region is the toe segment's contacts, and the
rearfoot's and the toe's net force, moment and point give the centre of pressure. Normal
force = the world-z force on the foot, tangential = its world-x (friction, + forward); on the
flat floor they are the contact frame's normal and friction components
(tests/sim/test_dynamic_wearer.py compares them with `mj_contactForce`, contact by contact).

Regions (the body file's sensor regions, docs/wearer.md): heel = rearfoot contacts from the
heel end to `heel_region_end`, forefoot = rearfoot contacts from `forefoot_region_start` on,
toe = the toe segment's contacts; the midfoot between heel and forefoot is in none (as the
insole).

Centre of pressure: the point of the floor (z = 0) about which the foot's contact forces have
no pitch moment, what a force plate under the foot reports; given as its distance from the heel
end along the rearfoot's sole axis. It differs from the normal-force-weighted mean of the
contact points by the friction's moment about the floor (contact points sit a fraction of a
millimetre inside it): under 1 mm in walking.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from exo_pantoe_sim.body import truth_kernel
from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.mjcf import contact_component
from exo_pantoe_sim.body.params import BodyParams


class FootForces(NamedTuple):
    center_of_pressure: float  # [m] from the heel end along the sole; NaN unloaded
    normal: tuple[float, float, float]  # heel, forefoot, toe region [N]
    tangential: tuple[float, float, float]  # friction force on the foot, + forward (world x) [N]
    vertical: float  # the whole foot's vertical force [N]
    horizontal: float  # the whole foot's horizontal force, + forward [N]
    cop_x: float  # the centre of pressure's world x [m]; NaN unloaded


class FootForceSensors:
    """One leg's contact sensors in one model; `read(data)` per tick."""

    def __init__(self, model: Any, params: BodyParams, leg: str = "r") -> None:
        import mujoco

        def sensor(name: str) -> int:
            i = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name))
            if i < 0:
                raise BodyError(f"foot forces: the model has no sensor {name}")
            return int(model.sensor_adr[i])

        index = []
        for item in truth_kernel.FOOT_COLUMNS:
            name, comp = item.split("_")
            index.append(sensor(f"grf_{name}_{leg}") + contact_component(name, comp))
        self.index = np.array(index, dtype=np.int64)
        self.rear = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"rearfoot_{leg}"))
        if self.rear < 0:
            raise BodyError(f"foot forces: the model has no rearfoot_{leg}")
        self.heel_offset = float(params["ankle_from_heel"])  # the rearfoot's origin: the ankle

    def read(self, d: Any) -> FootForces:
        """This tick's forces from `d` (truth_kernel.foot_forces)."""
        cop, n0, n1, n2, t0, t1, t2, vertical, horizontal, cop_x = truth_kernel.foot_forces(
            d.sensordata, self.index, d.xpos, d.xmat, self.rear, self.heel_offset
        )
        return FootForces(cop, (n0, n1, n2), (t0, t1, t2), vertical, horizontal, cop_x)
