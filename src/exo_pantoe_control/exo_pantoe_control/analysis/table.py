"""Terminal table and CSV of several bags side by side (the paper's Fig. 11 comparison)."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .energy import METRICS, PEAKS
from .report import PHASES, BagEnergy

LABELS: dict[str, str] = {
    "battery_energy": "battery energy [J]",
    "battery_energy_no_regen": "  without regeneration [J]",
    "regenerated_energy": "  regenerated [J]",
    "motor_electrical_energy": "motor electrical [J]",
    "driver_loss": "driver loss [J]",
    "copper_loss": "copper loss [J]",
    "motor_work_positive": "motor work + [J]",
    "motor_work_negative": "motor work - [J]",
    "joint_work_positive": "joint work + [J]",
    "joint_work_negative": "joint work - [J]",
    "peak_battery_power": "peak battery power [W]",
    "peak_joint_power": "peak joint power [W]",
}


def _cell(mean: float, sd: float) -> str:
    if math.isnan(mean):
        return "-"
    return f"{mean:9.3f} ± {sd:7.3f}"


def format_table(results: Sequence[BagEnergy], phases: bool = False) -> str:
    """Per joint, per metric: mean ± SD per stride, one column per bag."""
    names = [r.name for r in results]
    width = max(21, *(len(n) for n in names))
    joints = sorted({j for r in results for j in r.joints})
    lines = [
        "per stride, mean ± SD over strides",
        f"{'':<28}" + "".join(f"{n:>{width + 2}}" for n in names),
        f"{'strides':<28}"
        + "".join(
            f"{', '.join(str(j.n_strides) for j in r.joints.values()):>{width + 2}}"
            for r in results
        ),
    ]
    for joint in joints:
        lines.append(f"-- {joint}")
        for metric in METRICS + PEAKS:
            row = f"{LABELS[metric]:<28}"
            for r in results:
                je = r.joints.get(joint)
                row += f"{(_cell(*je.mean_sd(metric)) if je else '-'):>{width + 2}}"
            lines.append(row)
        if phases:
            short = {
                "battery_energy": "battery",
                "joint_work_positive": "joint +",
                "joint_work_negative": "joint -",
            }
            for metric, label in short.items():
                for ph in PHASES:
                    row = f"  {label:<8} {ph.name.lower():<17}"
                    for r in results:
                        je = r.joints.get(joint)
                        cell = _cell(*je.mean_sd(metric, int(ph))) if je else "-"
                        row += f"{cell:>{width + 2}}"
                    lines.append(row)
    return "\n".join(lines)


def _phase_seen(je: Any, phase: int) -> bool:
    """Whether any stride spent a sample in `phase` (its peak power is then finite)."""
    return bool(np.isfinite(je.per_phase[PEAKS[0]][:, phase]).any())


def write_csv(results: Sequence[BagEnergy], path: Path) -> None:
    """Long format: bag, scenario, joint, phase ('stride' = whole stride), metric, mean, sd, n."""
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["bag", "scenario", "joint", "phase", "metric", "mean", "sd", "strides", "unit"])
        for r in results:
            for joint, je in r.joints.items():
                for metric in METRICS + PEAKS:
                    unit = "W" if metric in PEAKS else "J"
                    scopes: list[tuple[str, int | None]] = [("stride", None)]
                    scopes += [(p.name.lower(), int(p)) for p in PHASES]
                    for scope, ph in scopes:
                        if ph is not None and not _phase_seen(je, ph):
                            continue  # a phase no stride went through has no figures at all
                        mean, sd = je.mean_sd(metric, ph)
                        w.writerow(
                            [
                                str(r.path),
                                r.name,
                                joint,
                                scope,
                                metric,
                                f"{mean:.9g}",
                                f"{sd:.9g}",
                                je.n_strides,
                                unit,
                            ]
                        )
