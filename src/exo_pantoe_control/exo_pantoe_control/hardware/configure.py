"""What the HAL node's configure and calibrate transitions do, without rclpy: build the HAL
core from validated parameter values, and measure + store a calibration.

Each refusal is a `ConfigureRefusedError` / a `(False, message)` naming the field; whatever was
opened on the way (the backend) is closed again, so a refused configure leaves nothing behind.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from exo_pantoe_control.device import DEVICE, DeviceError
from exo_pantoe_control.hardware.backend import JOINTS, Backend, BackendError
from exo_pantoe_control.hardware.calibration import Calibration
from exo_pantoe_control.hardware.core import HalCore
from exo_pantoe_control.hardware.errors import CalibrationError, ConfigureRefusedError

BackendFactory = Callable[[str], Backend]


def build_core(
    values: Mapping[str, Any],
    backend_params: Mapping[str, Any],
    backend_factory: BackendFactory,
) -> tuple[HalCore, str]:
    """The HAL core for validated `values` (hardware/params.py SPECS) and the backend's own
    `<backend>.<key>` parameters; also says where the calibration came from ('' = none)."""
    name = values["backend"]
    try:
        backend = backend_factory(name)
        backend.configure(dict(backend_params))
    except (BackendError, ValueError) as exc:
        raise ConfigureRefusedError(f"backend {name!r}: {exc}") from exc
    try:
        calibration = Calibration(JOINTS)
        path = values["calibration_file"]
        loaded = ""
        if path and Path(path).exists():
            calibration.load(path)
            loaded = path
        core = HalCore(
            backend,
            DEVICE,
            rate_hz=values["rate_hz"],
            command_timeout=values["command_timeout"],
            expected_commands=tuple(values["expected_commands"]),
            calibration=calibration,
        )
    except (CalibrationError, ValueError) as exc:
        backend.close()
        raise ConfigureRefusedError(str(exc)) from exc
    return core, loaded


def calibrate_and_store(core: HalCore, pose_values: Sequence[float], path: str) -> tuple[bool, str]:
    """The calibrate service: refused while current flows; else the offsets measured at
    `pose_values` (one joint angle per joint [rad]), stored in `path` when one is given.
    (success, message)."""
    if any(c.current for c in core.applied.values()):
        return False, (
            "refused: current is flowing; calibrate with the motors open-circuit "
            "(deactivate or e-stop first), joints at zero, springs unloaded"
        )
    pose = {j: float(a) for j, a in zip(JOINTS, pose_values, strict=True)}
    try:
        cal = core.calibrate(pose)
    except DeviceError as exc:
        return False, f"calibration_pose: {exc}"
    stored = ""
    if path:
        try:
            cal.save(path)
        except OSError as exc:
            return False, f"offsets measured but calibration_file {path!r}: {exc}"
        stored = f"; stored in {path}"
    offsets = {j: (o.encoder_counts, o.spring_deflection) for j, o in cal.offsets.items()}
    return True, f"offsets (counts, m) {offsets}{stored}"
