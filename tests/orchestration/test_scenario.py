"""Scenario files: shipped ones load, bad ones are refused naming the field."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from exo_pantoe_control.orchestration import scenario as scen
from exo_pantoe_control.orchestration.errors import ScenarioError


@pytest.mark.parametrize("name", scen.SHIPPED)
def test_shipped_scenarios_load(name: str) -> None:
    s = scen.load(name)
    assert s.name == name
    assert s.clock == "lockstep"
    assert s.strides == 20
    assert s.speed == pytest.approx(1.1)  # the paper's subject's most comfortable speed
    assert "hardware_node" in s.nodes and "recorder" in s.nodes


def test_foot_cases_differ_as_the_paper_describes() -> None:
    rigid, passive, active = (scen.load(n) for n in scen.SHIPPED)
    assert rigid.parameters["hardware_node"]["sim.rigid_plate"] is True
    assert passive.parameters["hardware_node"]["sim.rigid_plate"] is False
    assert "toe_controller" not in rigid.nodes and "toe_controller" not in passive.nodes
    assert "toe_controller" in active.nodes
    assert rigid.expected_commands == ("ankle",) == passive.expected_commands
    assert active.expected_commands == ("ankle", "toe")


def _write(tmp_path: Path, data: dict[str, Any]) -> str:
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


@pytest.mark.parametrize(
    ("data", "fragment"),
    [
        ({"strides": 0}, "strides: 0 is outside the allowed range [1, 100000]"),
        ({"seed": -1}, "seed: -1 is outside the allowed range [0, 2147483647]"),
        ({"clock": "wall"}, "clock: 'wall' is not one of lockstep, realtime"),
        ({"speed": 9.0}, "speed: 9.0 m/s outside [0.2, 2.5]"),
        ({"nodes": ["hardware_node"]}, "nodes: 'recorder' is required"),
        ({"nodes": ["hardware_node", "recorder", "knee"]}, "nodes: 'knee' is not one of"),
        (
            {"nodes": ["hardware_node", "recorder"], "expected_commands": ["ankle"]},
            "expected_commands: 'ankle' needs node 'ankle_controller'",
        ),
        ({"speed_schedule": [[0, 1.0], [0, 1.2]]}, "speed_schedule[1]: times must increase"),
        ({"speed_schedule": [[0, 1.0, 3]]}, "speed_schedule[0]: expected [time_s, speed_mps]"),
        ({"colour": "red"}, "unknown field(s) ['colour']"),
        ({"parameters": {"knee_node": {}}}, "parameters: unknown node 'knee_node'"),
        ({"seed": "x"}, "seed: expected int"),
        ({"priority": 100}, "priority: 100 is outside the allowed range [0, 99]"),
        ({"priority": -1}, "priority: -1 is outside the allowed range [0, 99]"),
        ({"priority": True}, "priority: expected int"),
    ],
)
def test_bad_scenarios_name_the_field(tmp_path: Path, data: dict[str, Any], fragment: str) -> None:
    with pytest.raises(ScenarioError) as err:
        scen.load(_write(tmp_path, data))
    assert fragment in str(err.value)


def test_priority_default_override_and_record() -> None:
    s = scen.load("active_toe")
    assert s.priority == scen.DEFAULT_PRIORITY == 10
    assert s.with_overrides(priority=0).priority == 0
    assert s.with_overrides(priority=0).to_dict()["priority"] == 0
    with pytest.raises(ScenarioError, match=r"priority: 120 is outside the allowed range"):
        s.with_overrides(priority=120)


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        ({"strides": 0}, "strides: 0 is outside the allowed range [1, 100000]"),
        ({"seed": -1}, "seed: -1 is outside the allowed range [0, 2147483647]"),
        ({"seed": 2**31}, "seed: 2147483648 is outside the allowed range"),
        ({"clock": "wall"}, "clock: 'wall' is not one of lockstep, realtime"),
    ],
)
def test_command_line_overrides_are_checked_like_the_file(
    change: dict[str, Any], fragment: str
) -> None:
    """`--strides 0` or `--seed -1` is refused before anything starts (not after a walk of no
    strides, or by the simulator with a traceback)."""
    with pytest.raises(ScenarioError) as err:
        scen.load("active_toe").with_overrides(**change)
    assert fragment in str(err.value)
    assert scen.load("active_toe").with_overrides(strides=1, seed=0).seed == 0


def test_the_seed_range_is_the_simulators() -> None:
    from exo_pantoe_sim.backend import SPECS as SIM_SPECS

    (seed,) = [s for s in SIM_SPECS if s.name == "seed"]
    assert (seed.min, seed.max) == (0, scen.MAX_SEED)


def test_unknown_name_lists_shipped() -> None:
    with pytest.raises(ScenarioError, match=r"shipped: .*active_toe"):
        scen.load("moonwalk")


def test_overrides_and_parameter_merge(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        {"name": "t", "parameters": {"hardware_node": {"rate_hz": 500.0, "sim.seed": 3}}},
    )
    s = scen.load(path).with_overrides(strides=3, seed=None)
    assert s.strides == 3 and s.seed == 1
    merged = scen.node_parameters(s, "hardware_node", {"sim.seed": 9, "clock": "lockstep"})
    assert merged["rate_hz"] == 500.0  # scenario over shipped
    assert merged["sim.seed"] == 9  # the run's own setting wins
    text = scen.params_file_text("hardware_node", merged)
    assert yaml.safe_load(text)["hardware_node"]["ros__parameters"]["sim.seed"] == 9
