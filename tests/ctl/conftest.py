"""Fixtures of the ctl tests."""

from __future__ import annotations

import gc
from collections.abc import Iterator

import pytest


@pytest.fixture(autouse=True)
def _collect_dead_nodes() -> Iterator[None]:
    """Collect a test's node objects before the next test.

    A destroyed rclpy node object that is still referenced (cyclically) keeps its context's
    DDS participant alive, so the next test's graph would still list the node.
    """
    yield
    gc.collect()


class Ctl:
    """`exo-pantoe-ctl` in this process, all commands of one test on one ROS session (one
    discovery instead of one per command; `main()` with its own session is tested too)."""

    def __init__(self) -> None:
        from exo_pantoe_control.ctl_cmds.session import Session

        self.session = Session(timeout=5.0)

    def __call__(self, *argv: str) -> int:
        from exo_pantoe_control.ctl import main

        return main(list(argv), session=self.session)


@pytest.fixture
def ctl() -> Iterator[Ctl]:
    c = Ctl()
    try:
        yield c
    finally:
        c.session.close()
