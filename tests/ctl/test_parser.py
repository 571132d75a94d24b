"""Argument parsing of exo-pantoe-ctl (pure)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from exo_pantoe_control.ctl import main
from exo_pantoe_control.ctl_cmds.parser import (
    STARTUP_ORDER,
    build_parser,
    node_name,
    startup_order,
    topic_name,
)


def test_defaults() -> None:
    args = build_parser().parse_args(["state", "get", "ankle_controller"])
    assert args.timeout == 5.0
    assert args.domain_id is None
    assert (args.command, args.action, args.node) == ("state", "get", "ankle_controller")


def test_global_options() -> None:
    args = build_parser().parse_args(["--timeout", "0.5", "--domain-id", "42", "nodes"])
    assert args.timeout == 0.5
    assert args.domain_id == 42


@pytest.mark.parametrize(
    "argv",
    [
        ["--timeout", "0", "nodes"],
        ["--timeout", "x", "nodes"],
        ["--domain-id", "233", "nodes"],
        ["state", "set", "recorder", "start"],
        ["topic", "echo", "/x", "--count", "0"],
        ["topic", "hz", "/x", "--duration", "-1"],
        ["estop", "--topic", "--release"],
        ["param", "set", "recorder", "clock"],
        [],
    ],
)
def test_bad_arguments_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(argv)
    assert exc.value.code == 2
    assert "usage" in capsys.readouterr().err


def test_subcommands() -> None:
    p = build_parser()
    a = p.parse_args(["state", "set", "recorder", "shutdown"])
    assert a.transition == "shutdown"
    a = p.parse_args(["param", "set", "ankle_controller", "k", "[1, 2]"])
    assert (a.name, a.value) == ("k", "[1, 2]")
    a = p.parse_args(["topic", "echo", "/joint_states", "--count", "3", "--field", "position"])
    assert (a.count, a.field) == (3, "position")
    a = p.parse_args(["topic", "hz", "/clock", "--window", "50", "--duration", "2"])
    assert (a.window, a.duration) == (50, 2.0)
    a = p.parse_args(["estop", "--release"])
    assert a.release and not a.topic
    a = p.parse_args(["up", "recorder", "hardware_node"])
    assert a.nodes == ["recorder", "hardware_node"]


def test_names() -> None:
    assert node_name("/recorder") == "recorder"
    assert topic_name("exo/estop") == "/exo/estop"
    assert topic_name("/exo/estop") == "/exo/estop"


def test_startup_order_hal_last() -> None:
    given = ["hardware_node", "toe_controller", "other", "recorder", "gait_phase_detector"]
    assert startup_order(given) == [
        "recorder",
        "gait_phase_detector",
        "toe_controller",
        "hardware_node",
        "other",
    ]
    assert STARTUP_ORDER[-1] == "hardware_node"
    assert STARTUP_ORDER[0] == "recorder"


def test_hold_needs_topic_or_release(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["estop", "--hold"])
    assert exc.value.code == 2
    assert "--hold goes with --topic or --release" in capsys.readouterr().err


def test_pure_modules_and_help_need_no_rclpy() -> None:
    code = (
        "import sys\n"
        "from exo_pantoe_control.ctl_cmds import msgyaml, parser, rate, values\n"
        "from exo_pantoe_control import ctl\n"
        "try:\n"
        "    ctl.main(['--help'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "assert 'rclpy' not in sys.modules, 'rclpy imported'\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert out.returncode == 0, out.stderr
    assert "usage: exo-pantoe-ctl" in out.stdout
