"""One ROS session of the CLI: its own context, a hidden node, and waits bounded by --timeout.

There is no `ros2` daemon here, so the graph is whatever this process has discovered: every
look-up waits (up to the timeout) for the thing it needs to appear before it reports it missing.
"""

from __future__ import annotations

import importlib
import os
import time
from collections.abc import Callable
from types import TracebackType
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import NodeNameNonExistentError
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from .errors import NoAnswerError, NodeNotFoundError, ServiceTimeoutError, UnknownTopicError

POLL = 0.05  # graph polling period [s]
# The graph counts as discovered once unchanged this long [s]. Measured here with the five
# stack nodes running (HAL at 1 kHz, load ~3.5 on 2 cores): a new process sees them in
# chunks over up to 2.4 s, with gaps of up to 0.9 s between chunks.
SETTLE = 1.5


def fqn(node: str) -> str:
    """Fully qualified node name: `ankle_controller` -> `/ankle_controller`."""
    node = node.strip()
    return node if node.startswith("/") else "/" + node


class Session:
    def __init__(self, timeout: float, domain_id: int | None = None) -> None:
        if domain_id is not None:
            # Set before init so the DDS participant joins that domain.
            os.environ["ROS_DOMAIN_ID"] = str(domain_id)
        self.timeout = timeout
        self.context = Context()
        # No rclpy signal handlers: Ctrl-C stays a KeyboardInterrupt that main() handles.
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(
            f"_exo_pantoe_ctl_{os.getpid()}",
            context=self.context,
            start_parameter_services=False,
            enable_rosout=False,
        )
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._clients: dict[tuple[Any, str], Any] = {}

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        # Finalise the DDS participant now, not at garbage collection: in a long-lived process
        # (tests, a notebook) a lingering participant keeps announcing this node.
        self.context.destroy()

    def __enter__(self) -> Session:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # -- graph -------------------------------------------------------------------------------
    def node_names(self, hidden: bool = False) -> list[str]:
        names = []
        for name, ns in self.node.get_node_names_and_namespaces():
            if not hidden and name.startswith("_"):
                continue
            names.append(("" if ns == "/" else ns) + "/" + name)
        return sorted(set(names))

    def settle(
        self, probe: Callable[[], Any], complete: Callable[[Any], bool] | None = None
    ) -> Any:
        """`probe()` once it is non-empty and stopped changing for SETTLE s (or is `complete`).

        Discovery starts from nothing in a new process, so an empty answer is waited on (up
        to the timeout) before it is believed.
        """
        start = time.monotonic()
        last = probe()
        changed = start
        while True:
            now = time.monotonic()
            if complete is not None and complete(last):
                return last
            if now - start >= self.timeout or (last and now - changed >= SETTLE):
                return last
            time.sleep(POLL)
            current = probe()
            if current != last:
                last, changed = current, time.monotonic()

    def wait_for(self, probe: Callable[[], bool]) -> bool:
        deadline = time.monotonic() + self.timeout
        while not probe():
            if time.monotonic() >= deadline:
                return False
            time.sleep(POLL)
        return True

    def wait_for_node(self, node: str) -> str:
        name = fqn(node)
        if not self.wait_for(lambda: name in self.node_names(hidden=True)):
            running = ", ".join(self.node_names()) or "none"
            raise NodeNotFoundError(
                f"no node {name} in the graph within {self.timeout:g} s "
                f"(ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')}; running: {running})"
            )
        return name

    def has_service(self, node: str, service: str) -> bool:
        name = fqn(node)
        ns, _, base = name.rpartition("/")
        try:
            services = self.node.get_service_names_and_types_by_node(base, ns or "/")
        except NodeNameNonExistentError:
            return False  # it left the graph since it was listed
        return any(s == service for s, _ in services)

    def topic_types(self) -> dict[str, list[str]]:
        return dict(self.node.get_topic_names_and_types())

    def wait_for_topic(self, topic: str) -> str:
        """The single type of `topic` once it is in the graph."""
        found: dict[str, list[str]] = {}

        def probe() -> bool:
            found.update(self.topic_types())
            return topic in found

        if not self.wait_for(probe):
            raise UnknownTopicError(
                f"no topic {topic} in the graph within {self.timeout:g} s "
                "(`exo-pantoe-ctl topic list` shows the topics)"
            )
        types = found[topic]
        if len(types) != 1:
            raise UnknownTopicError(f"topic {topic} has several types: {', '.join(types)}")
        return types[0]

    def subscriber_qos(self, topic: str) -> QoSProfile:
        """A QoS that matches every publisher of `topic` (and gets latched messages)."""
        infos = self.node.get_publishers_info_by_topic(topic)
        best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos)
        latched = bool(infos) and all(
            i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos
        )
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=100,
            reliability=ReliabilityPolicy.BEST_EFFORT
            if best_effort
            else ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )

    # -- services ----------------------------------------------------------------------------
    def client(self, srv_type: Any, service: str) -> Any:
        """One client per service for the whole session.

        Reused, not re-created per call: with Fast DDS, a client created right after another
        one of the same service was destroyed sometimes never gets its responses.
        """
        key = (srv_type, service)
        if key not in self._clients:
            self._clients[key] = self.node.create_client(srv_type, service)
        return self._clients[key]

    def call(self, srv_type: Any, service: str, request: Any) -> Any:
        """Call `service` and return its response, or raise naming what did not answer."""
        client = self.client(srv_type, service)
        if not self.wait_for(client.service_is_ready):
            raise ServiceTimeoutError(
                f"service {service} is not available within {self.timeout:g} s"
            )
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=self.timeout)
        if not future.done():
            client.remove_pending_request(future)
            raise NoAnswerError(
                f"service {service} did not answer within {self.timeout:g} s "
                "(a slow transition or calibration? raise --timeout)"
            )
        return future.result()

    def spin_once(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=timeout)


def import_message(type_name: str) -> Any:
    """`pkg/msg/Name` -> the message class, by `importlib.import_module(pkg + ".msg")`."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "msg":
        raise UnknownTopicError(f"type {type_name!r} is not of the form pkg/msg/Name")
    pkg, _, name = parts
    try:
        module = importlib.import_module(pkg + ".msg")
    except ImportError as exc:
        raise UnknownTopicError(
            f"cannot import {pkg}.msg for type {type_name} ({exc}); "
            "is install/setup.sh (tools/env.sh) sourced?"
        ) from exc
    cls = getattr(module, name, None)
    if cls is None:
        raise UnknownTopicError(f"{pkg}.msg has no message {name} (type {type_name})")
    return cls
