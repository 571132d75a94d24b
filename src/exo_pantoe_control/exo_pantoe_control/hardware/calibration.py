"""Encoder and spring-sensor zero offsets: measured by the calibrate service, stored as YAML.

Calibration is done with the motors open-circuit and the springs unloaded, each joint at a
known pose (by default the zero pose: ankle neutral, toe flat): the raw deflection then *is* the
spring-sensor offset, and the encoder offset is the raw count minus the count the device
description gives for that pose. Calibrated value = raw - offset.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from exo_pantoe_control.hardware.backend import RawJointReading
from exo_pantoe_control.hardware.errors import CalibrationError

FORMAT = "exo_pantoe calibration v1"
MAX_DEFLECTION_OFFSET = 0.05  # a sensor zero further off than 50 mm is a broken sensor [m]


@dataclass(frozen=True)
class Offsets:
    encoder_counts: int = 0  # [counts]
    spring_deflection: float = 0.0  # [m]

    def __post_init__(self) -> None:
        d = self.spring_deflection
        if not (math.isfinite(d) and abs(d) <= MAX_DEFLECTION_OFFSET):
            raise CalibrationError(
                f"spring_deflection offset: {d!r} is outside the allowed range "
                f"[-{MAX_DEFLECTION_OFFSET}, {MAX_DEFLECTION_OFFSET}] m"
            )


class Calibration:
    """Offsets per joint; `calibrated` is False until measured or loaded."""

    def __init__(self, joints: tuple[str, ...]) -> None:
        self.joints = joints
        self.offsets: dict[str, Offsets] = {j: Offsets() for j in joints}
        self.calibrated = False

    def correct(self, joint: str, raw: RawJointReading) -> tuple[int, float]:
        off = self.offsets[joint]
        return (
            raw.encoder_counts - off.encoder_counts,
            raw.spring_deflection - off.spring_deflection,
        )

    def zero(
        self,
        readings: Mapping[str, RawJointReading],
        pose_counts: Mapping[str, int] | None = None,
    ) -> None:
        """Offsets from the present raw readings, springs unloaded. `pose_counts`: the
        calibrated encoder count each joint's present pose should read (0 = the zero pose)."""
        pose = pose_counts or {}
        self.offsets = {
            j: Offsets(
                int(readings[j].encoder_counts) - int(pose.get(j, 0)),
                float(readings[j].spring_deflection),
            )
            for j in self.joints
        }
        self.calibrated = True

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "offsets": {
                j: {
                    "encoder_counts": o.encoder_counts,
                    "spring_deflection": o.spring_deflection,
                }
                for j, o in self.offsets.items()
            },
        }

    def save(self, path: str | Path) -> None:
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.with_suffix(p.suffix + ".tmp")
        tmp.write_text(yaml.safe_dump(self.to_dict(), sort_keys=True))
        tmp.replace(p)  # atomic: a crash never leaves half a calibration

    def load(self, path: str | Path) -> None:
        p = Path(path)
        try:
            data = yaml.safe_load(p.read_text())
        except (OSError, yaml.YAMLError) as exc:
            raise CalibrationError(f"calibration_file {str(p)!r}: cannot read: {exc}") from exc
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise CalibrationError(
                f"calibration_file {str(p)!r}: not an {FORMAT!r} file (key 'format')"
            )
        offsets = data.get("offsets")
        if not isinstance(offsets, dict) or set(offsets) != set(self.joints):
            raise CalibrationError(
                f"calibration_file {str(p)!r}: 'offsets' must name exactly {list(self.joints)}"
            )
        parsed: dict[str, Offsets] = {}
        for j in self.joints:
            entry = offsets[j]
            try:
                parsed[j] = Offsets(int(entry["encoder_counts"]), float(entry["spring_deflection"]))
            except (KeyError, TypeError, ValueError) as exc:
                raise CalibrationError(f"calibration_file {str(p)!r}: offsets.{j}: {exc}") from exc
        self.offsets = parsed
        self.calibrated = True
