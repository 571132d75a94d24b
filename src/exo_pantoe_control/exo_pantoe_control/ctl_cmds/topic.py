"""`topic list|echo|hz|info`: the stack's topics, types resolved from the graph."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from rclpy.qos import QoSProfile

from .errors import CtlError
from .msgyaml import select, to_plain, to_yaml
from .parser import topic_name
from .rate import RateWindow
from .session import Session, import_message

_UNKNOWN = "_NODE_NAME_UNKNOWN_"  # rmw's placeholder until the owning node is discovered
REPORT_PERIOD = 1.0  # `topic hz` prints every second, as `ros2 topic hz` does [s]


def cmd_topic(s: Session, args: argparse.Namespace) -> int:
    if args.action == "list":
        found = s.settle(s.topic_types)
        for name in sorted(found):
            print(f"{name} [{', '.join(found[name])}]")
        return 0
    topic = topic_name(args.topic)
    type_name = s.wait_for_topic(topic)
    if args.action == "info":
        return _info(s, topic, type_name)
    msg_type = import_message(type_name)
    if args.action == "echo":
        return _echo(s, topic, type_name, msg_type, count=args.count, field=args.field)
    return _hz(s, topic, msg_type, args.window, args.duration)


def _echo(
    s: Session, topic: str, type_name: str, msg_type: Any, *, count: int | None, field: str | None
) -> int:
    if field is not None:
        # Refuse a wrong field name now, not at the first message (lists are checked then).
        select(to_plain(msg_type()), field, type_name, stop_at_lists=True)
    printed = 0

    def on_message(msg: Any) -> None:
        nonlocal printed
        if count is not None and printed >= count:
            return
        plain = to_plain(msg)
        if field is not None:
            plain = select(plain, field, type_name)
        sys.stdout.write(to_yaml(plain) + "\n---\n")
        sys.stdout.flush()
        printed += 1

    sub = s.node.create_subscription(msg_type, topic, on_message, s.subscriber_qos(topic))
    try:
        while count is None or printed < count:
            s.spin_once(0.1)
    finally:
        s.node.destroy_subscription(sub)
    return 0


def _hz(s: Session, topic: str, msg_type: Any, window: int, duration: float | None) -> int:
    rate = RateWindow(window)
    # raw=True: no deserialisation, so a 1 kHz topic costs one timestamp per message.
    sub = s.node.create_subscription(
        msg_type, topic, lambda _raw: rate.add(time.monotonic()), s.subscriber_qos(topic), raw=True
    )
    try:
        return _measure(s, topic, rate, duration)
    finally:
        s.node.destroy_subscription(sub)


def _measure(s: Session, topic: str, rate: RateWindow, duration: float | None) -> int:
    start = time.monotonic()
    if duration is not None:
        while time.monotonic() - start < duration:
            s.spin_once(0.05)
        stats = rate.stats()
        if stats is None:
            raise CtlError(
                f"{topic}: {rate.received} message(s) in {duration:g} s, too few for a rate"
            )
        print(stats.format(), flush=True)
        return 0
    next_report = start + REPORT_PERIOD
    last_received = 0
    while True:
        s.spin_once(0.05)
        if time.monotonic() >= next_report:
            next_report += REPORT_PERIOD
            stats = rate.stats()
            if stats is None or rate.received == last_received:
                print(f"no new messages on {topic}", flush=True)
            else:
                print(stats.format(), flush=True)
            last_received = rate.received


def _qos_text(qos: QoSProfile) -> str:
    return f"{qos.reliability.name.lower()}, {qos.durability.name.lower()}"


def _info(s: Session, topic: str, type_name: str) -> int:
    def endpoints() -> tuple[list[Any], list[Any]]:
        return (
            s.node.get_publishers_info_by_topic(topic),
            s.node.get_subscriptions_info_by_topic(topic),
        )

    # An endpoint is discovered before the node owning it is: wait for the owners' names.
    s.wait_for(lambda: all(e.node_name != _UNKNOWN for group in endpoints() for e in group))
    pubs, subs = endpoints()
    lines = [f"type: {type_name}", f"publishers: {len(pubs)}"]
    for e in pubs:
        lines.append(f"  {_endpoint(e.node_namespace, e.node_name)}: {_qos_text(e.qos_profile)}")
    lines.append(f"subscribers: {len(subs)}")
    for e in subs:
        lines.append(f"  {_endpoint(e.node_namespace, e.node_name)}: {_qos_text(e.qos_profile)}")
    print("\n".join(lines))
    return 0


def _endpoint(ns: str, name: str) -> str:
    return ("" if ns in ("", "/") else ns) + "/" + name
