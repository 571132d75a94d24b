"""What a run reports when it stops: the cause before its effect."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from exo_pantoe_control.orchestration import scenario as scen
from exo_pantoe_control.orchestration import stack as stack_mod


class _FakeProcess:
    """A node process that dies after `dies_after` polls (never when None)."""

    def __init__(self, dies_after: int | None) -> None:
        self.polls = 0
        self.dies_after = dies_after

    def alive(self) -> bool:
        self.polls += 1
        return self.dies_after is None or self.polls <= self.dies_after

    def returncode(self) -> int | None:
        dead = self.dies_after is not None and self.polls > self.dies_after
        return -9 if dead else None

    def tail(self, lines: int = 15) -> str:
        return "(log tail)"


def _stack(monkeypatch: pytest.MonkeyPatch, controller: _FakeProcess) -> stack_mod.Stack:
    stack = stack_mod.Stack(scen.load("rigid_plate"), Path("unused"), 0, {})
    stack.procs = {"hardware_node": _FakeProcess(None), "ankle_controller": controller}  # type: ignore[dict-item]
    stack.status.fault = "ankle: FAULT_WATCHDOG (no command answering ...)"
    spins: list[float] = []

    def spin_once(timeout: float) -> None:
        spins.append(timeout)

    monkeypatch.setattr(stack, "spin_once", spin_once)
    return stack


def _no_progress(*_args: Any) -> None:
    return None


def test_a_death_seen_after_the_fault_it_caused_is_reported_first(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Alive through run_strides' own check and a few grace polls, then reaped.
    stack = _stack(monkeypatch, _FakeProcess(dies_after=3))
    failure = stack.run_strides(20, _no_progress, timeout=60.0)
    first, then = failure.split("\n", 1)[0], failure.rsplit("\n", 1)[-1]
    assert first.startswith("ankle_controller: exited with status -9"), failure
    assert then.startswith("(then hardware_node: latched fault: ankle: FAULT_WATCHDOG"), failure


def test_a_fault_with_no_dead_node_is_reported_alone_after_the_grace(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    clock = [0.0]

    def monotonic() -> float:
        clock[0] += 0.05
        return clock[0]

    monkeypatch.setattr(stack_mod.time, "monotonic", monotonic)
    stack = _stack(monkeypatch, _FakeProcess(dies_after=None))
    failure = stack.run_strides(20, _no_progress, timeout=60.0)
    assert failure == f"hardware_node: latched fault: {stack.status.fault}"
    assert clock[0] >= stack_mod.FAULT_CAUSE_GRACE  # it did wait for a cause


def test_refusal_reasons_are_read_from_the_nodes_log() -> None:
    log = (
        "[INFO] [1.0] [hardware_node]: starting\n"
        "[ERROR] [1.1] [hardware_node]: configure refused: rate_hz: 5 is outside [100, 5000]\n"
        "[ERROR] [1.1] [hardware_node]: configure refused: backend 'sim': seed: -1 ...\n"
    )
    assert stack_mod.refusal_reasons(log, "configure") == (
        "rate_hz: 5 is outside [100, 5000]; backend 'sim': seed: -1 ..."
    )
    assert stack_mod.refusal_reasons(log, "activate") == ""
