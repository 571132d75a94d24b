"""hardware_node with the registered backends (found by name through the entry points)."""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from exo_pantoe_control.hardware.backend import available_backends
from exo_pantoe_control.safety import Status

from . import test_node
from .test_node import Harness, echo, wait_for

make = test_node.make  # the fixture

pytestmark = pytest.mark.ros

SIM_CALIBRATION = (
    Path(__file__).resolve().parents[2] / "src/exo_pantoe_control/params/sim_calibration.yaml"
)


def _need(*names: str) -> None:
    missing = [n for n in names if n not in available_backends()]
    if missing:
        pytest.skip(f"backends not registered: {missing}")


def test_frozen_backend_reported_on_diagnostics_and_in_status(
    make: Callable[..., Harness],
) -> None:
    _need("frozen", "mirror")
    h = make(
        registered=True,
        backend="frozen",
        diagnostics_rate_hz=10.0,
        **{"frozen.inner": "mirror", "frozen.freeze_after": 0.02},
    )
    h.probe.answer = echo(0.0)
    h.configure_and_activate()

    def frozen_diag() -> bool:
        with h.probe.lock:
            diags = list(h.probe.diagnostics)
        return any(
            s.level == b"\x02" and "frozen" in s.message and s.name.endswith("backend")
            for d in diags
            for s in d.status
        )

    assert wait_for(frozen_diag)
    with h.probe.lock:
        msgs = list(h.probe.samples["ankle"])
    flagged = [m.tick for m in msgs if m.status & Status.FEEDBACK_FROZEN]
    assert flagged
    assert min(flagged) >= 19  # not before the freeze (20 ms at 1 kHz)


def test_lockstep_with_the_sim_backend(make: Callable[..., Harness], tmp_path: Path) -> None:
    _need("sim")
    calibration = tmp_path / "sim_calibration.yaml"
    shutil.copy(SIM_CALIBRATION, calibration)
    h = make(
        registered=True,
        backend="sim",
        calibration_file=str(calibration),
        **{"sim.seed": 3},
    )
    h.probe.answer = lambda joint, tick: (0, 0.0, tick)  # DISABLED: a transparent device
    h.configure_and_activate()
    assert wait_for(lambda: len(h.probe.ticks("toe")) > 200, timeout=8.0)
    with h.probe.lock:
        ankle = list(h.probe.samples["ankle"])
    assert [m.tick for m in ankle] == list(range(len(ankle)))
    last = ankle[-1]
    assert not last.status & Status.NOT_CALIBRATED
    assert not last.status & (Status.FAULT_WATCHDOG | Status.FAULT_LIMIT)
    assert math.radians(-20) < last.joint_angle < math.radians(30)  # calibrated, plausible
    assert h.hal._core is not None and h.hal._core.last is not None
    assert h.hal._core.last.ground_truth is not None
