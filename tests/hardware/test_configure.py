"""The HAL node's configure and calibrate work without rclpy: refusals name the field and
close what was opened."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from exo_pantoe_control.hardware.configure import build_core, calibrate_and_store
from exo_pantoe_control.hardware.core import HalCommand
from exo_pantoe_control.hardware.errors import ConfigureRefusedError
from exo_pantoe_control.hardware.params import SPECS
from exo_pantoe_msgs.msg import MotorCommand

from .hal_fakes import ScriptedBackend


def _values(**over: Any) -> dict[str, Any]:
    values: dict[str, Any] = {s.name: s.default for s in SPECS}
    values.update(backend="scripted", expected_commands=["ankle"])
    values.update(over)
    return values


def _factory(made: list[ScriptedBackend]) -> Any:
    def make(name: str) -> ScriptedBackend:
        if name != "scripted":
            raise ValueError(f"no backend {name!r} registered")
        made.append(ScriptedBackend())
        return made[-1]

    return make


def test_builds_the_core_with_the_backend_parameters() -> None:
    made: list[ScriptedBackend] = []
    core, loaded = build_core(_values(rate_hz=500.0), {"port": "/dev/x"}, _factory(made))
    assert (core.period_ns, loaded) == (2_000_000, "")
    assert made[0].configured == {"port": "/dev/x"} and not made[0].closed


def test_unknown_backend_is_refused_naming_it() -> None:
    with pytest.raises(ConfigureRefusedError, match="backend 'nope': no backend 'nope'"):
        build_core(_values(backend="nope"), {}, _factory([]))


def test_unreadable_calibration_is_refused_and_the_backend_closed(tmp_path: Path) -> None:
    bad = tmp_path / "cal.yaml"
    bad.write_text("ankle: {encoder_counts: lots}\n")
    made: list[ScriptedBackend] = []
    with pytest.raises(ConfigureRefusedError, match=r"cal\.yaml"):
        build_core(_values(calibration_file=str(bad)), {}, _factory(made))
    assert made[0].closed


def test_calibrate_is_refused_while_current_flows_then_stores(tmp_path: Path) -> None:
    core, _ = build_core(_values(), {}, _factory([]))
    core.activate()
    core.sample()
    core.step({"ankle": HalCommand(MotorCommand.MODE_CURRENT, 0.5, 0)})
    ok, message = calibrate_and_store(core, [0.0, 0.0], "")
    assert not ok and message.startswith("refused: current is flowing")
    core.deactivate()
    path = tmp_path / "cal.yaml"
    ok, message = calibrate_and_store(core, [0.0, 0.0], str(path))
    assert ok and message.endswith(f"; stored in {path}") and path.exists(), message
    (tmp_path / "a_file").write_text("")
    ok, message = calibrate_and_store(core, [0.0, 0.0], str(tmp_path / "a_file" / "cal.yaml"))
    assert not ok and "offsets measured but calibration_file" in message
