"""What the orchestrator reads from the HAL's /diagnostics: progress, and a fault it can name."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from exo_pantoe_control.orchestration.hal_status import HalStatus, parse_hal_diagnostics


def _status(name: str, level: bytes, message: str, **values: str) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=level,
        name=name,
        message=message,
        values=[KeyValue(key=k, value=v) for k, v in values.items()],
    )


def test_progress_and_a_named_fault_with_its_reason() -> None:
    msg = DiagnosticArray(
        status=[
            _status(
                "hardware_node: loop",
                DiagnosticStatus.OK,
                "",
                tick="1382",
                sim_time="1.382",
                stride="2",
                fault="ankle: FAULT_WATCHDOG",
            ),
            _status(
                "hardware_node: ankle",
                DiagnosticStatus.ERROR,
                "latched: FAULT_WATCHDOG",
                reason_FAULT_WATCHDOG="newest command answers tick 1370, 12 ms old > 5 ms",
            ),
            _status("hardware_node: toe", DiagnosticStatus.OK, "ok"),
        ]
    )
    status = HalStatus()
    parse_hal_diagnostics(msg, status)
    assert (status.tick, status.sim_time, status.stride) == (1382, 1.382, 2)
    assert status.fault == (
        "ankle: FAULT_WATCHDOG (newest command answers tick 1370, 12 ms old > 5 ms)"
    )


def test_loop_fault_when_no_joint_says_why_and_none_when_healthy() -> None:
    status = HalStatus()
    healthy = _status("hardware_node: loop", DiagnosticStatus.OK, "", tick="5", fault="none")
    parse_hal_diagnostics(DiagnosticArray(status=[healthy]), status)
    assert status.fault == "" and status.tick == 5
    loop = _status("hardware_node: loop", DiagnosticStatus.OK, "", fault="toe: FAULT_ESTOP")
    parse_hal_diagnostics(DiagnosticArray(status=[loop]), status)
    assert status.fault == "toe: FAULT_ESTOP"
    died = _status("hardware_node: loop", DiagnosticStatus.ERROR, "realtime loop died: boom")
    other = HalStatus()
    parse_hal_diagnostics(DiagnosticArray(status=[died]), other)
    assert other.fault == "loop: realtime loop died: boom"
