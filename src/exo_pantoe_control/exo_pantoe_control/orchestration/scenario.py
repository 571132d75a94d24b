"""Scenario files: which nodes run, with which parameters, for how many strides (pure).

A scenario is YAML:

    name: active_toe
    description: the paper's third case (Fig. 11c): toe joint active at toe-off
    strides: 20                   # default stride count of a run
    seed: 1
    clock: lockstep               # lockstep | realtime
    priority: 10                  # SCHED_FIFO priority of the HAL, detector and controllers
                                  # (0 = normal scheduling; the recorder always runs normally)
    speed: 1.1                    # m/s (the paper's subject)
    speed_schedule: []            # [[time_s, speed_mps], ...] piecewise linear; overrides speed
    backend: sim                  # the HAL's backend: sim | cia402_sim (sim's parameters) |
                                  # cia402 (exo-pantoe-drive-sim, a process of the run)
    nodes: [hardware_node, gait_phase_detector, ankle_controller, toe_controller, recorder]
    expected_commands: [ankle, toe]
    parameters:                   # per node: ros__parameters merged over the shipped params file
      hardware_node: {sim.rigid_plate: false}

The orchestrator writes one `--params-file` per node: the node's shipped
`share/exo_pantoe_control/params/<node>.yaml`, overlaid with the scenario's section, overlaid
with what the run itself fixes (clock, seed, speed, expected_commands, the recorder's provenance).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..common import sched, topics
from .errors import ScenarioError

CLOCKS = ("lockstep", "realtime")
REQUIRED_NODES = (topics.HARDWARE_NODE, topics.RECORDER)
SHIPPED = ("rigid_plate", "passive_toe", "active_toe")
SPEED_RANGE = (0.2, 2.5)  # m/s: what the wearer model's normative data can be scaled to
MAX_STRIDES = 100_000
MAX_SEED = 2**31 - 1  # the simulated backend's `seed` range (exo_pantoe_sim.backend)
DEFAULT_PRIORITY = 10  # low for SCHED_FIFO: below the kernel's own threaded interrupts (50)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    strides: int
    seed: int
    clock: str
    speed: float
    speed_schedule: tuple[tuple[float, float], ...]
    nodes: tuple[str, ...]
    expected_commands: tuple[str, ...]
    parameters: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    source: str = ""
    priority: int = DEFAULT_PRIORITY
    backend: str = "sim"

    def with_overrides(self, **changes: Any) -> Scenario:
        data = {k: getattr(self, k) for k in self.__dataclass_fields__}
        data.update({k: v for k, v in changes.items() if v is not None})
        given = ", ".join(f"{k}={v}" for k, v in changes.items() if v is not None)
        where = f"scenario {self.name!r} with {given}"
        _check_run(where, data["strides"], data["seed"], data["clock"], data["priority"])
        _check_speed(where, "speed", float(data["speed"]))
        return Scenario(**data)

    def with_node_parameter(self, node: str, key: str, value: Any) -> Scenario:
        """This scenario with `node`'s parameter `key` set to `value` (a command-line
        override of one scenario parameter, e.g. the HAL's `sim.wearer`)."""
        parameters = {n: dict(p) for n, p in self.parameters.items()}
        parameters.setdefault(node, {})[key] = value
        data = {k: getattr(self, k) for k in self.__dataclass_fields__}
        data["parameters"] = parameters
        return Scenario(**data)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "description": self.description,
            "strides": self.strides,
            "seed": self.seed,
            "clock": self.clock,
            "priority": self.priority,
            "speed": self.speed,
            "speed_schedule": [list(p) for p in self.speed_schedule],
            "backend": self.backend,
            "nodes": list(self.nodes),
            "expected_commands": list(self.expected_commands),
            "parameters": copy.deepcopy(dict(self.parameters)),
            "source": self.source,
        }


def scenario_dir() -> Path:
    """Where the shipped scenarios live (installed share dir, or the source tree)."""
    return params_dir() / "scenarios"


def params_dir() -> Path:
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory("exo_pantoe_control")) / "params"
        if share.is_dir():
            return share
    except (ImportError, LookupError):
        pass  # not installed with colcon: fall back to the source tree below
    return Path(__file__).resolve().parents[2] / "params"


def load(name_or_path: str) -> Scenario:
    """A shipped scenario by name, or a YAML file by path."""
    path = Path(name_or_path)
    if not path.suffix:
        path = scenario_dir() / f"{name_or_path}.yaml"
        if not path.is_file():
            shipped = sorted(p.stem for p in scenario_dir().glob("*.yaml"))
            raise ScenarioError(f"scenario {name_or_path!r} not found; shipped: {shipped}")
    if not path.is_file():
        raise ScenarioError(f"scenario file {str(path)!r} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from exc
    return from_mapping(data, source=str(path))


def from_mapping(data: Any, source: str = "") -> Scenario:
    where = source or "scenario"
    if not isinstance(data, Mapping):
        raise ScenarioError(f"{where}: expected a mapping at the top level")
    known = set(Scenario.__dataclass_fields__) - {"source"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ScenarioError(f"{where}: unknown field(s) {unknown}; allowed: {sorted(known)}")

    def get(key: str, kind: type, default: Any) -> Any:
        value = data.get(key, default)
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            raise ScenarioError(f"{where}: {key}: expected {kind.__name__}, got {value!r}")
        return value

    name = get("name", str, Path(source).stem if source else "scenario")
    strides = get("strides", int, 20)
    seed = get("seed", int, 1)
    clock = get("clock", str, "lockstep")
    priority = get("priority", int, DEFAULT_PRIORITY)
    _check_run(where, strides, seed, clock, priority)
    speed = get("speed", float, 1.1)
    _check_speed(where, "speed", speed)
    schedule_raw = get("speed_schedule", list, [])
    schedule: list[tuple[float, float]] = []
    for i, point in enumerate(schedule_raw):
        if not (isinstance(point, list | tuple) and len(point) == 2):
            raise ScenarioError(f"{where}: speed_schedule[{i}]: expected [time_s, speed_mps]")
        t, v = float(point[0]), float(point[1])
        if schedule and t <= schedule[-1][0]:
            raise ScenarioError(f"{where}: speed_schedule[{i}]: times must increase")
        _check_speed(where, f"speed_schedule[{i}]", v)
        schedule.append((t, v))
    nodes = tuple(get("nodes", list, list(topics.NODES)))
    for n in nodes:
        if n not in topics.NODES:
            raise ScenarioError(f"{where}: nodes: {n!r} is not one of {', '.join(topics.NODES)}")
    for n in REQUIRED_NODES:
        if n not in nodes:
            raise ScenarioError(f"{where}: nodes: {n!r} is required")
    expected = tuple(get("expected_commands", list, ["ankle", "toe"]))
    for j in expected:
        if j not in topics.JOINTS:
            raise ScenarioError(
                f"{where}: expected_commands: {j!r} is not one of {', '.join(topics.JOINTS)}"
            )
        if topics.CONTROLLER_OF_JOINT[j] not in nodes:
            raise ScenarioError(
                f"{where}: expected_commands: {j!r} needs node {topics.CONTROLLER_OF_JOINT[j]!r}"
            )
    backend = get("backend", str, "sim")
    if not backend:
        raise ScenarioError(f"{where}: backend: empty; name a registered backend (e.g. sim)")
    parameters = get("parameters", dict, {})
    for node, section in parameters.items():
        if node not in topics.NODES:
            raise ScenarioError(f"{where}: parameters: unknown node {node!r}")
        if not isinstance(section, Mapping):
            raise ScenarioError(f"{where}: parameters.{node}: expected a mapping")
    return Scenario(
        name=name,
        description=get("description", str, ""),
        strides=strides,
        seed=seed,
        clock=clock,
        speed=speed,
        speed_schedule=tuple(schedule),
        nodes=nodes,
        expected_commands=expected,
        parameters={k: dict(v) for k, v in parameters.items()},
        source=source,
        priority=priority,
        backend=backend,
    )


def _check_run(where: str, strides: int, seed: int, clock: str, priority: int) -> None:
    """The run's own fields, from a file or from the command line."""
    if not 1 <= strides <= MAX_STRIDES:
        raise ScenarioError(
            f"{where}: strides: {strides} is outside the allowed range [1, {MAX_STRIDES}]"
        )
    if not 0 <= seed <= MAX_SEED:
        raise ScenarioError(f"{where}: seed: {seed} is outside the allowed range [0, {MAX_SEED}]")
    if clock not in CLOCKS:
        raise ScenarioError(f"{where}: clock: {clock!r} is not one of {', '.join(CLOCKS)}")
    try:
        sched.check_priority(priority)
    except ValueError as exc:
        raise ScenarioError(f"{where}: {exc}") from exc


def _check_speed(where: str, key: str, v: float) -> None:
    lo, hi = SPEED_RANGE
    if not lo <= v <= hi:
        raise ScenarioError(f"{where}: {key}: {v} m/s outside [{lo}, {hi}]")


def shipped_params(node: str) -> dict[str, Any]:
    """The node's shipped `ros__parameters` (empty if it ships none)."""
    path = params_dir() / f"{node}.yaml"
    if not path.is_file():
        return {}
    data = yaml.safe_load(path.read_text()) or {}
    section = data.get(node, data.get("/**", {}))
    return dict(section.get("ros__parameters", {}))


def node_parameters(scenario: Scenario, node: str, run_fixed: Mapping[str, Any]) -> dict[str, Any]:
    """Shipped params <- scenario section <- what the run fixes."""
    merged = shipped_params(node)
    merged.update(scenario.parameters.get(node, {}))
    merged.update(run_fixed)
    return merged


def params_file_text(node: str, params: Mapping[str, Any]) -> str:
    return yaml.safe_dump({node: {"ros__parameters": dict(params)}}, sort_keys=True)
