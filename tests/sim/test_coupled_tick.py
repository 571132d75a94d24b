"""The dynamic wearer's compiled tick (body/coupled_tick.py) is its Python tick, bit for bit.

The Python tick is `BodySim.tick` with the coupling's and the energy book's substep hooks,
then the event marker (`DynamicWearer.compiled_tick = False`); the compiled one runs the same
kernels from two calls per mj_step and leaves the plants' Python state until they are read.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from exo_pantoe_control.hardware.backend import JointCommand
from exo_pantoe_sim.backend import SimBackend
from exo_pantoe_sim.body import coupled_tick, events_kernel

ZERO = {"ankle": JointCommand(0.0), "toe": JointCommand(0.0)}


def _pair(**params: Any) -> tuple[SimBackend, SimBackend]:
    """Two dynamic backends from the same configuration: the compiled tick, the Python one."""
    out = []
    for compiled in (True, False):
        backend = SimBackend()
        backend.configure({"seed": 3, "wearer": "dynamic", **params})
        backend.dynamic.compiled_tick = compiled
        out.append(backend)
    return out[0], out[1]


def _commands(k: int) -> dict[str, JointCommand]:
    """Current steps and a ramp: both SEAs work, the toe's spring slack and pulling."""
    c = 0.6 if (k // 80) % 2 else -0.4
    return {"ankle": JointCommand(c), "toe": JointCommand(0.3 * math.sin(0.004 * k))}


def _plant_state(backend: Any) -> list[Any]:
    out: list[Any] = []
    for name in ("ankle", "toe"):
        p = backend.plant(name)
        out += [p.motor_angle, p.motor_velocity, p.joint_angle, p.joint_velocity, p.current]
        out += [p.winding_temperature, p.work_in_transit, p.last_bus_current, *p.last_energy]
        out += [p.spring_deflection(), p.device_torque()]
    return out


def _body_state(backend: Any) -> bytes:
    dyn = backend.dynamic
    d = dyn.sim.data
    # not ctrl: the compiled tick sets the next tick's controls at the end of this one (the
    # actuator forces they made are in sensordata)
    parts = [d.qpos, d.qvel, d.qacc_warmstart, d.qfrc_applied, d.sensordata, d.userdata]
    parts += [dyn.book.work, dyn.book.positive, dyn.events.state, dyn.coupling.torques]
    return b"".join(np.asarray(a).tobytes() for a in parts)


@pytest.mark.parametrize(
    "params",
    [
        {},  # active toe, 1.1 m/s, full strength
        {"rigid_plate": True},  # one coupled SEA, the welded toe's plant of its own
        {"strength": 0.25, "speed": 1.3},
    ],
    ids=["active_toe", "rigid_plate", "weak_1p3"],
)
def test_the_compiled_tick_is_the_python_tick_bit_for_bit(params: dict[str, Any]) -> None:
    compiled, python = _pair(**params)
    phases = set()
    for k in range(2600):  # over two strides: every event of both feet's contact
        for backend in (compiled, python):
            backend.write(_commands(k), 1e-3)
        assert _body_state(compiled) == _body_state(python), k
        phases.add(int(compiled.dynamic.events.state[events_kernel.S_PHASE]))
        if k % 3 == 0:  # reads now and then: the plants' state taken back when read
            a, b = compiled.read(), python.read()
            assert a == b, k
            assert np.array(a.ground_truth).tobytes() == np.array(b.ground_truth).tobytes()
    # the last writes were not read: the plants are brought up to date when asked for
    assert _plant_state(compiled) == _plant_state(python)
    assert compiled.dynamic.coupling.books == python.dynamic.coupling.books
    assert phases == {1, 2, 3, 4, 5}  # every event marked: HS, FF, MS, HO, TO opened theirs
    assert not compiled.dynamic.ended


def test_a_run_that_ends_ends_at_the_same_tick_for_the_same_reason() -> None:
    # strength 0.2 with the device off: the body sinks and the guide-force check ends it at
    # 2.951 s (measured)
    compiled, python = _pair(strength=0.2)
    for _ in range(4000):
        for backend in (compiled, python):
            backend.write(ZERO, 1e-3)
        if compiled.dynamic.ended or python.dynamic.ended:
            break
    assert compiled.dynamic.ended == python.dynamic.ended
    assert "guide_force" in compiled.dynamic.ended
    assert compiled.dynamic.sim.tick_count == python.dynamic.sim.tick_count == 2951
    assert compiled.read() == python.read()
    assert compiled.read().faults == {"wearer": compiled.dynamic.ended}


def test_the_compiled_ticks_are_named_after_the_text_of_the_kernels_they_call(
    tmp_path: Path,
) -> None:
    # numba's cache does not see an edit of a called kernel's file: the stamp in the name does
    files = [Path(str(m.__file__)) for m in coupled_tick.DEPENDENCIES]
    stamp = hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()[:12]
    for f in (coupled_tick.before, coupled_tick.after):
        assert f.py_func.__qualname__.endswith(f"_{stamp}")
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("x = 1\n")
    b.write_text("y = 2\n")
    first = coupled_tick.stamp([a, b])
    b.write_text("y = 3\n")
    assert coupled_tick.stamp([a, b]) != first


def test_the_marker_reads_a_negative_touch_sensor_as_no_load() -> None:
    state = events_kernel.initial_state()
    params = np.array([20.0, 10.0, 0.2, 0.03, 0.05, 700.0])
    sens = np.array([-5.0, 300.0, -1.0, 0.0, 400.0])
    # heel -5 N (read as 0), forefoot 300 N, soles -1 + 0 N: the whole foot unloaded
    assert events_kernel.update_sensed(state, params, 0.001, sens, 0, 1, 2, 3) == 0
    assert state[events_kernel.S_LOADED] == 0.0
    assert state[events_kernel.S_HEEL] == 0.0
    assert state[events_kernel.S_FOREFOOT] == 1.0
    # soles 400 N: loaded, a heel strike (the first contact)
    assert events_kernel.update_sensed(state, params, 0.002, sens, 0, 1, 4, 3) == 1
    assert state[events_kernel.S_EVENT_TIME] == 0.002


def test_switching_between_the_ticks_mid_walk_changes_nothing() -> None:
    # the compiled tick sets the next tick's controls at the end of each; after Python ticks
    # (which leave them unset) it sets them again itself
    switching, python = _pair()
    for k in range(1500):
        switching.dynamic.compiled_tick = not 500 <= k < 1000
        for backend in (switching, python):
            backend.write(_commands(k), 1e-3)
    assert _body_state(switching) == _body_state(python)
    assert _plant_state(switching) == _plant_state(python)
    assert switching.read() == python.read()
