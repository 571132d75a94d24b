"""What the orchestrator reads from the HAL's /diagnostics: progress, and a fault it can name
(key names: docs/hardware.md)."""

from __future__ import annotations

from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from ..common import topics


@dataclass
class HalStatus:
    """What the HAL's /diagnostics tells the orchestrator (key names: docs/hardware.md)."""

    tick: int = 0
    sim_time: float = 0.0
    stride: int = 0
    level: int = 0
    fault: str = ""
    seen: bool = False


def walked_strides(true_stride: int) -> int:
    """Strides walked after the first one. The first stride is the detector's acquisition
    stride: it recognises a heel strike only after it has seen a swing, so a run of N strides
    walks N + 1 and the bag holds N complete detected strides (heel strike to heel strike)."""
    return max(0, true_stride - 1)


def parse_hal_diagnostics(msg: DiagnosticArray, status: HalStatus) -> None:
    joint_faults: list[str] = []
    loop_fault = ""
    for st in msg.status:
        if not st.name.startswith(topics.HARDWARE_NODE):
            continue
        values = {kv.key: kv.value for kv in st.values}
        status.seen = True
        level = _level(st.level)
        status.level = level
        if "tick" in values:
            status.tick = int(values["tick"])
        if "sim_time" in values:
            status.sim_time = float(values["sim_time"])
        if "stride" in values:
            status.stride = int(values["stride"])
        fault = values.get("fault", "")
        if fault and fault not in ("none", "0", ""):
            loop_fault = fault
        elif level >= _level(DiagnosticStatus.ERROR):
            # A joint's status says which fault and why ("hardware_node: ankle": reason_<FAULT>).
            joint = st.name.removeprefix(f"{topics.HARDWARE_NODE}: ")
            why = [
                f"{k.removeprefix('reason_')} ({v})"
                for k, v in values.items()
                if k.startswith("reason_")
            ]
            joint_faults.append(
                f"{joint}: {'; '.join(why) or st.message or 'HAL reported an error'}"
            )
    if joint_faults:
        status.fault = " | ".join(joint_faults)
    elif loop_fault:
        status.fault = loop_fault


def _level(level: bytes | int) -> int:
    # diagnostic_msgs levels are `byte` fields: bytes in rclpy
    return int.from_bytes(level, "little") if isinstance(level, bytes) else int(level)
