"""`main()` for every node: spin, and on SIGINT, SIGTERM or an external shutdown exit 0 quietly.

rclpy's default signal handlers turn SIGINT and SIGTERM into a context shutdown, which makes
`spin()` raise ExternalShutdownException (or KeyboardInterrupt, if the signal lands before the
handlers are installed). Both are the normal way a node ends, not errors. Before the node is
destroyed its `finalize()` (if it has one) runs: the HAL opens the motor circuits, the recorder
finalises its bag. Any other exception propagates: a crashing node must exit non-zero with its
traceback, so the orchestrator can name it.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node


def run(
    node_factory: Callable[[], Node],
    executor_factory: Callable[[], Executor] = SingleThreadedExecutor,
    args: list[str] | None = None,
) -> None:
    """Create the node, spin it until shutdown, finalise it, exit 0."""
    rclpy.init(args=sys.argv if args is None else args)
    node: Node | None = None
    try:
        node = node_factory()
        executor = executor_factory()
        executor.add_node(node)
        try:
            executor.spin()
        except (KeyboardInterrupt, ExternalShutdownException):
            node.get_logger().info("shutdown requested; finalising")
        finally:
            executor.shutdown(timeout_sec=1.0)
    except (KeyboardInterrupt, ExternalShutdownException):
        # The signal arrived while the node was still being built: nothing to finalise yet.
        pass
    finally:
        if node is not None:
            finalize = getattr(node, "finalize", None)
            if callable(finalize):
                finalize()
            node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(0)
