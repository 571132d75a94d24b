"""`main()` for every node: spin, and on SIGINT, SIGTERM or an external shutdown exit 0 quietly.

We install our own SIGINT/SIGTERM handlers instead of rclpy's: rclpy's shut the context down
inside the signal handler, so a node's `finalize()` (the HAL opening its motor circuits, the
recorder finalising its bag and logging its loss report) would then run on a dead context. Ours
only set a flag; the loop below spins in short slices, sees it within 0.1 s, finalises with the
context still valid, and exits 0. An external `rclpy.shutdown()` ends the loop the same way.
A parameter refused while the node is being built (a params-file value outside the range its
descriptor declares) ends the process with one line naming the parameter and its range, and
exit status 2, not a traceback. Any other exception propagates: a crashing node must exit
non-zero with its traceback, so the orchestrator can name it.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable
from types import FrameType

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

SPIN_SLICE = 0.1  # s: how long a stop request may wait for the loop to notice it
EXIT_PARAMETER = 2  # a parameter was refused before the node existed


def default_executor() -> Executor:
    """rclpy's EventsExecutor (C++ dispatch, a fraction of SingleThreadedExecutor's per-callback
    cost) unless EXO_PANTOE_EXECUTOR=single asks for the classic one."""
    if os.environ.get("EXO_PANTOE_EXECUTOR", "events") == "single":
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def run(
    node_factory: Callable[[], Node],
    executor_factory: Callable[[], Executor] = default_executor,
    args: list[str] | None = None,
) -> None:
    """Create the node, spin it until a stop request, finalise it, exit 0."""
    stop = threading.Event()

    def request_stop(signum: int, frame: FrameType | None) -> None:
        stop.set()

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    rclpy.init(
        args=sys.argv if args is None else args, signal_handler_options=SignalHandlerOptions.NO
    )
    node: Node | None = None
    executor: Executor | None = None
    try:
        try:
            node = node_factory()
        except (InvalidParameterValueException, InvalidParameterTypeException) as exc:
            print(f"{os.path.basename(sys.argv[0])}: parameter refused: {exc}", file=sys.stderr)
            sys.exit(EXIT_PARAMETER)  # the finally below shuts rclpy down
        executor = executor_factory()
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_SLICE)
        node.get_logger().info("stop requested; finalising")
    except ExternalShutdownException:
        pass  # someone shut the context down: the normal end, nothing left to finalise on it
    finally:
        if node is not None:
            finalize = getattr(node, "finalize", None)
            if callable(finalize) and rclpy.ok():
                finalize()
            node.destroy_node()
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown()
    sys.exit(0)
