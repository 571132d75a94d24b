"""Build the stack's pure objects from the same parameter dictionaries the nodes get.

The DDS-free fast mode uses this to compose, in one process, exactly what the five nodes would
build from their params files: the HAL core (backend + calibration + safety), the gait-phase
detector with its tick pairer, and one impedance controller per expected joint. Each node's own
spec list and validation are used, so a parameter the node would refuse is refused here too.
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..common import params as cparams
from ..common import topics
from ..device import DEVICE
from ..gait_phase.detector import GaitPhaseDetector
from ..gait_phase.node import ALL_SPECS as DETECTOR_SPECS
from ..gait_phase.node import cross_checks as detector_cross_checks
from ..gait_phase.pairing import TickPairer
from ..gait_phase.params import DetectorParams, detector_values
from ..hardware.backend import load_backend
from ..hardware.configure import build_core
from ..hardware.core import HalCore
from ..hardware.errors import ConfigureRefusedError
from ..hardware.params import SPECS as HAL_SPECS
from ..hardware.params import cross_check as hal_cross_check
from ..impedance.controller import for_joint
from ..impedance.params import ControllerParams
from ..impedance.params import cross_checks as controller_cross_checks
from ..impedance.params import specs as controller_specs
from .errors import OrchestrationError
from .scenario import params_dir


def _values(specs: Any, given: Mapping[str, Any], node: str) -> dict[str, Any]:
    """Defaults overlaid with `given`, validated as the node validates them."""
    values = {s.name: s.default for s in specs}
    values.update({k: v for k, v in given.items() if k in values})
    errors = cparams.validate(specs, values)
    if errors:
        raise OrchestrationError(f"{node}: parameter refused: {'; '.join(errors)}")
    return values


@dataclass
class Composition:
    core: HalCore
    detector: GaitPhaseDetector | None
    pairer: TickPairer | None
    detector_lockstep: bool
    controllers: dict[str, Any]  # joint -> SeaImpedanceController


def sim_calibration(run_dir: Path) -> Path:
    """A copy of the simulated device's stored calibration, private to this run."""
    dst = run_dir / "sim_calibration.yaml"
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(params_dir() / "sim_calibration.yaml", dst)
    return dst


def compose(node_params: Mapping[str, Mapping[str, Any]]) -> Composition:
    hal = _values(HAL_SPECS, node_params[topics.HARDWARE_NODE], topics.HARDWARE_NODE)
    errors = hal_cross_check(hal)
    if errors:
        raise OrchestrationError(f"{topics.HARDWARE_NODE}: parameter refused: {'; '.join(errors)}")
    # What the HAL node's configure does with the same values (hardware/configure.py).
    prefix = hal["backend"] + "."
    backend_params = {
        k[len(prefix) :]: v
        for k, v in node_params[topics.HARDWARE_NODE].items()
        if k.startswith(prefix)
    }
    try:
        core, _ = build_core(hal, backend_params, load_backend)
    except ConfigureRefusedError as exc:
        raise OrchestrationError(f"{topics.HARDWARE_NODE}: configure refused: {exc}") from exc

    detector = pairer = None
    detector_lockstep = False
    if topics.GAIT_PHASE_DETECTOR in node_params:
        det = _values(
            DETECTOR_SPECS, node_params[topics.GAIT_PHASE_DETECTOR], topics.GAIT_PHASE_DETECTOR
        )
        errors = detector_cross_checks(det)
        if errors:
            raise OrchestrationError(f"{topics.GAIT_PHASE_DETECTOR}: {'; '.join(errors)}")
        detector = GaitPhaseDetector(DetectorParams.from_mapping(detector_values(det)))
        pairer = TickPairer(("foot", "ankle", "toe") if det["pair_toe"] else ("foot", "ankle"))
        detector_lockstep = det["clock"] == "lockstep"

    controllers: dict[str, Any] = {}
    for joint in hal["expected_commands"]:
        node = topics.CONTROLLER_OF_JOINT[joint]
        if node not in node_params:
            raise OrchestrationError(f"expected_commands names {joint!r} but {node} is not run")
        specs = controller_specs(joint)
        values = _values(specs, node_params[node], node)
        errors = controller_cross_checks(values)
        if errors:
            raise OrchestrationError(f"{node}: parameter refused: {'; '.join(errors)}")
        controllers[joint] = for_joint(
            ControllerParams.from_mapping(joint, values), DEVICE.joint(joint)
        )
    return Composition(core, detector, pairer, detector_lockstep, controllers)
