"""A publisher that stamps the per-topic `seq` counter (DESIGN.md: a gap is a lost message)."""

from __future__ import annotations

from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile


class CountingPublisher:
    """`publish(msg)` sets `msg.seq` contiguously from 0, then publishes.

    A plain (not lifecycle-managed) publisher on purpose: a managed one silently drops messages
    while inactive, which would open a `seq` gap, and a controller must still be able to send
    its DISABLED answer while deactivating. Nodes gate their output on their own state instead.
    """

    def __init__(self, node: Node, msg_type: Any, topic: str, qos: QoSProfile) -> None:
        self._pub: Any = node.create_publisher(msg_type, topic, qos)
        self._node = node
        self.topic = topic
        self.count = 0

    def publish(self, msg: Any) -> None:
        msg.seq = self.count
        self._pub.publish(msg)
        self.count += 1

    def publish_bytes(self, data: bytes) -> None:
        """Publish CDR bytes packed with `seq = self.count` (no message object needed)."""
        self._pub.publish(data)
        self.count += 1

    def subscription_count(self) -> int:
        return int(self._pub.get_subscription_count())

    def destroy(self) -> None:
        self._node.destroy_publisher(self._pub)

    @property
    def handle(self) -> Any:
        return self._pub
