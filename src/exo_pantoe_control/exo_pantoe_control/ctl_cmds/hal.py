"""`reset-fault`, `calibrate`, `estop`: the HAL's std_srvs/Trigger services and /exo/estop."""

from __future__ import annotations

import argparse
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.duration import Duration
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from exo_pantoe_control.common import topics
from exo_pantoe_control.common.qos import DIAGNOSTICS_QOS, LATCHED_QOS
from exo_pantoe_control.orchestration.hal_status import HalStatus, parse_hal_diagnostics

from .errors import CtlError, NoAnswerError, RefusedError, ServiceTimeoutError
from .session import Session

SERVICES = {
    "reset-fault": topics.RESET_FAULT_SERVICE,
    "calibrate": topics.CALIBRATE_SERVICE,
    "estop": topics.ESTOP_SERVICE,
}


def trigger(s: Session, service: str) -> str:
    """Call a Trigger service; its message if it succeeded, else raise with its message."""
    s.wait_for_node(topics.HARDWARE_NODE)
    resp = s.call(Trigger, service, Trigger.Request())
    if not resp.success:
        raise RefusedError(f"{service} refused: {resp.message or '(no message)'}")
    return str(resp.message)


# At least this long for the HAL's next /diagnostics: one period at its slowest allowed rate
# (diagnostics_rate_hz >= 1) plus the new subscription's discovery, whatever --timeout says.
DIAGNOSTICS_WAIT = 3.0  # [s]


def hal_faults_now(s: Session) -> str | None:
    """The HAL's latched faults as its next /diagnostics names them ('' for none), or None
    when it publishes none within max(--timeout, DIAGNOSTICS_WAIT)."""
    status = HalStatus()
    sub = s.node.create_subscription(
        DiagnosticArray,
        topics.DIAGNOSTICS,
        lambda m: parse_hal_diagnostics(m, status),
        DIAGNOSTICS_QOS,
    )

    deadline = time.monotonic() + max(s.timeout, DIAGNOSTICS_WAIT)
    try:
        while not status.seen and time.monotonic() < deadline:
            s.spin_once(0.05)
    finally:
        s.node.destroy_subscription(sub)
    return status.fault if status.seen else None


def outcome_of_lost_answer(command: str, service: str, fault: str | None, lost: str) -> str:
    """An e-stop or a fault reset whose answer was lost: the HAL's faults (`fault`, from its
    /diagnostics after the call) say whether it took effect. The line to print when it did;
    else ServiceTimeoutError with what is known. `lost`: the timeout's own message."""
    if command not in ("estop", "reset-fault"):
        raise ServiceTimeoutError(lost)  # a calibration leaves no trace in /diagnostics
    if fault is None:
        raise ServiceTimeoutError(
            f"{lost}; hardware_node publishes no {topics.DIAGNOSTICS} either: the outcome is "
            "unknown"
        )
    faults = fault or "none"
    if command == "estop":
        if "FAULT_ESTOP" in fault:
            return f"{service}: its answer was lost, but the e-stop is latched (faults: {faults})"
        raise ServiceTimeoutError(
            f"{lost}; the HAL reports no e-stop latched (faults: {faults}): it may not have "
            f"engaged. Use `exo-pantoe-ctl estop --topic` or the device's own stop"
        )
    if not fault:
        return f"{service}: its answer was lost, but the HAL reports no latched fault"
    raise ServiceTimeoutError(f"{lost}; the HAL still reports latched faults: {faults}")


def cmd_trigger(s: Session, args: argparse.Namespace) -> int:
    if args.command == "estop" and (args.topic or args.release):
        return _estop_topic(s, engaged=not args.release, hold=args.hold)
    service = SERVICES[args.command]
    try:
        message = trigger(s, service)
    except NoAnswerError:
        if args.command == "calibrate":
            raise  # it leaves no trace in /diagnostics to check
        lost = f"service {service} did not answer within {s.timeout:g} s"
        print(outcome_of_lost_answer(args.command, service, hal_faults_now(s), lost))
    else:
        print(f"{service}: ok" + (f": {message}" if message else ""))
    if args.command == "estop":
        print("the HAL holds zero current until `exo-pantoe-ctl reset-fault`")
    return 0


def _estop_topic(s: Session, engaged: bool, hold: bool) -> int:
    pub = s.node.create_publisher(Bool, topics.ESTOP, LATCHED_QOS)
    try:
        return _publish_estop(s, pub, engaged, hold)
    finally:
        s.node.destroy_publisher(pub)


def _publish_estop(s: Session, pub: Any, engaged: bool, hold: bool) -> int:
    if not s.wait_for(lambda: pub.get_subscription_count() > 0) and not hold:
        raise CtlError(
            f"nobody subscribes to {topics.ESTOP} within {s.timeout:g} s: "
            f"the {'e-stop' if engaged else 'release'} reached no node "
            "(is hardware_node running? `exo-pantoe-ctl estop` uses the service)"
        )
    pub.publish(Bool(data=engaged))
    acked = pub.wait_for_all_acked(Duration(seconds=s.timeout))
    n = pub.get_subscription_count()
    what = "True (e-stop)" if engaged else "False (release)"
    print(
        f"{topics.ESTOP}: published {what} to {n} subscriber(s)"
        + ("" if acked else ", not all acknowledged")
    )
    if not engaged:
        print(
            "note: releasing the topic does not clear the HAL's latched e-stop fault; "
            "run `exo-pantoe-ctl reset-fault` once it is safe"
        )
    if hold:
        # The latched value lives as long as its publisher: stay, so late joiners get it too.
        print(f"holding {topics.ESTOP} latched; Ctrl-C to stop", flush=True)
        while True:
            s.spin_once(0.2)
    if not acked:
        raise CtlError(f"{topics.ESTOP}: not every subscriber acknowledged within {s.timeout:g} s")
    return 0
