"""What `estop` / `reset-fault` conclude from the HAL's faults when their answer is lost."""

from __future__ import annotations

import pytest

from exo_pantoe_control.ctl_cmds.errors import ServiceTimeoutError
from exo_pantoe_control.ctl_cmds.hal import outcome_of_lost_answer

LOST = "service /hardware_node/x did not answer within 5 s"
ESTOP = "ankle: FAULT_ESTOP (e-stop service) | toe: FAULT_ESTOP (e-stop service)"


@pytest.mark.parametrize(
    ("command", "fault", "said"),
    [
        ("estop", ESTOP, "its answer was lost, but the e-stop is latched (faults: ankle: FAULT_E"),
        ("reset-fault", "", "its answer was lost, but the HAL reports no latched fault"),
    ],
)
def test_took_effect(command: str, fault: str, said: str) -> None:
    assert said in outcome_of_lost_answer(command, "/hardware_node/x", fault, LOST)


@pytest.mark.parametrize(
    ("command", "fault", "raised"),
    [
        ("estop", "", r"no e-stop latched \(faults: none\): it may not have engaged"),
        ("estop", "ankle: FAULT_WATCHDOG (late)", r"no e-stop latched \(faults: ankle: FAULT_WA"),
        ("reset-fault", ESTOP, r"still reports latched faults: ankle: FAULT_ESTOP"),
        ("estop", None, "publishes no /diagnostics either: the outcome is unknown"),
        ("reset-fault", None, "publishes no /diagnostics either"),
        ("calibrate", "", "^service /hardware_node/x did not answer within 5 s$"),
    ],
)
def test_did_not_or_unknown(command: str, fault: str | None, raised: str) -> None:
    with pytest.raises(ServiceTimeoutError, match=raised) as info:
        outcome_of_lost_answer(command, "/hardware_node/x", fault, LOST)
    assert str(info.value).startswith(LOST)
