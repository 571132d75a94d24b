"""`exo-pantoe-ctl`: lifecycle, HAL services, parameters and topics of a by-hand started stack.

There is no `ros2` command on these machines; this covers what a user who starts the nodes
with `ros2 run exo_pantoe_control <exe>` needs. Usage and examples: docs/ctl.md.
The commands live in `ctl_cmds/`, one module per group; rclpy is imported only once the
arguments parsed, so `--help` and usage errors are instant.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING

from .ctl_cmds.errors import CtlError
from .ctl_cmds.parser import build_parser

if TYPE_CHECKING:
    from .ctl_cmds.session import Session

# Commands that run until Ctrl-C (or --count / --duration): Ctrl-C there is the normal end.
_STREAMING = {("topic", "echo"), ("topic", "hz"), ("estop", None)}


def _handler(args: argparse.Namespace) -> Callable[..., int]:
    if args.command in ("nodes", "state", "up", "down"):
        from .ctl_cmds import lifecycle

        return {
            "nodes": lifecycle.cmd_nodes,
            "state": lifecycle.cmd_state,
            "up": lifecycle.cmd_up,
            "down": lifecycle.cmd_down,
        }[args.command]
    if args.command in ("reset-fault", "calibrate", "estop"):
        from .ctl_cmds import hal

        return hal.cmd_trigger
    if args.command == "param":
        from .ctl_cmds import params

        return params.cmd_param
    from .ctl_cmds import topic

    return topic.cmd_topic


def main(argv: list[str] | None = None, session: Session | None = None) -> int:
    """Run one command; the exit status. `session` lets a caller (tests, scripts that issue
    many commands) reuse one ROS session, and so one discovery, across commands."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "estop" and args.hold and not (args.topic or args.release):
        parser.error("estop --hold goes with --topic or --release (the service latches itself)")
    streaming = (args.command, getattr(args, "action", None)) in _STREAMING
    restore = _stop_on_sigterm()
    try:
        handler = _handler(args)
        if session is not None:
            session.timeout = args.timeout
            return handler(session, args)
        from .ctl_cmds.session import Session

        with Session(args.timeout, args.domain_id) as own:
            return handler(own, args)
    except CtlError as exc:
        sys.stdout.flush()
        print(f"exo-pantoe-ctl: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        # Ctrl-C ends echo / hz / estop --hold normally; elsewhere it interrupted a command.
        return 0 if streaming else 130
    except BrokenPipeError:
        # `exo-pantoe-ctl topic echo ... | head`: the reader left; that is not an error.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    finally:
        restore()


def _stop_on_sigterm() -> Callable[[], None]:
    """SIGTERM (a launcher, `kill`) ends the command like Ctrl-C: quietly, sessions closed."""
    if threading.current_thread() is not threading.main_thread():
        return lambda: None  # signal handlers can only be set from the main thread

    def on_sigterm(_signum: int, _frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_sigterm)

    def restore() -> None:
        signal.signal(signal.SIGTERM, previous)

    return restore


if __name__ == "__main__":
    sys.exit(main())
