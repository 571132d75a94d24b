"""Helpers shared by the in-process ROS tests."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node


def wait_for(cond: Callable[[], bool], timeout: float = 5.0, poll: float = 0.005) -> bool:
    """Poll `cond` until it holds or `timeout` [s] passes; a last check decides."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(poll)
    return cond()


class Spinner:
    """One executor spun on a background thread in short slices until `stop()` (as
    common.node_main does): shutting an executor down while another thread blocks in it races
    inside rclpy (an AttributeError on a destroyed guard condition in the spinning thread)."""

    def __init__(self, context: Context, *nodes: Node) -> None:
        self.executor = SingleThreadedExecutor(context=context)
        for node in nodes:
            self.executor.add_node(node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def stop(self) -> None:
        """Stop spinning, then shut the executor down (no thread is inside it any more)."""
        self._stop.set()
        self.thread.join(timeout=2.0)
        if self.thread.is_alive():
            raise RuntimeError("the executor's thread did not stop within 2 s")
        self.executor.shutdown(timeout_sec=2.0)
