"""A foot's contact forces per sensor region and its centre of pressure, per tick.

Read from MuJoCo's `contact` sensors (body/mjcf.py, reduce="netforce": MuJoCo sums the
matched contacts in C, so a tick's read is one fancy index of sensordata and a few float
operations, no loop over contacts): the heel and forefoot regions are the contacts inside
their sites, the toe region is the toe segment's contacts, and the rearfoot's and the toe's
net force, moment and point give the centre of pressure. Normal force = the world-z force on
the foot, tangential = its world-x (friction, + forward); on the flat floor they are the
contact frame's normal and friction components (tests/sim/test_dynamic_wearer.py compares
them with `mj_contactForce`, contact by contact).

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

import math
from collections.abc import Sequence
from operator import itemgetter
from typing import Any, NamedTuple

import numpy as np

from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.mjcf import contact_component
from exo_pantoe_sim.body.params import BodyParams

_READ = [
    "heel_fx",
    "heel_fz",
    "forefoot_fx",
    "forefoot_fz",
    "rear_fx",
    "rear_fz",
    "rear_ty",
    "rear_px",
    "rear_pz",
    "toe_fx",
    "toe_fz",
    "toe_ty",
    "toe_px",
    "toe_pz",
]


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
        for item in _READ:
            name, comp = item.split("_")
            index.append(sensor(f"grf_{name}_{leg}") + contact_component(name, comp))
        self._index = np.array(index)
        self._pick = itemgetter(*index)
        self._rear = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"rearfoot_{leg}"))
        if self._rear < 0:
            raise BodyError(f"foot forces: the model has no rearfoot_{leg}")
        self._heel_offset = float(params["ankle_from_heel"])  # the rearfoot's origin: the ankle

    def read(self, d: Any, sensordata: Sequence[float] | None = None) -> FootForces:
        """This tick's forces from `d` (`sensordata`: d.sensordata as a list, if the caller
        has made one: picking from it is cheaper than indexing the array)."""
        (hx, hz, fx, fz, rx, rz, rty, rpx, rpz, tx, tz, tty, tpx, tpz) = (
            d.sensordata[self._index].tolist() if sensordata is None else self._pick(sensordata)
        )
        # the regions' sensors give the foot's force on the world: negated
        normal = (-hz, -fz, tz)
        tangential = (-hx, -fx, tx)
        vertical = rz + tz
        if vertical <= 1e-9:
            return FootForces(math.nan, normal, tangential, vertical, rx + tx, math.nan)
        # moment balance about the floor point (c, 0): c Fz = sum p_x Fz - tau_y - p_z Fx
        moment = rpx * rz - rty - rpz * rx + tpx * tz - tty - tpz * tx
        cop_x = moment / vertical
        rear = self._rear
        pos, mat = d.xpos, d.xmat  # (nbody, 3), (nbody, 9); item(): plain floats
        s = (
            (cop_x - pos.item(rear, 0)) * mat.item(rear, 0)
            - pos.item(rear, 2) * mat.item(rear, 6)
            + self._heel_offset
        )
        return FootForces(s, normal, tangential, vertical, rx + tx, cop_x)
