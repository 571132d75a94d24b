"""`topic list|info|echo|hz` against a 100 Hz publisher; HAL services and /exo/estop."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Callable

import pytest
import yaml

from exo_pantoe_control.ctl import main

from .conftest import Ctl
from .fake_stack import fake_stack

pytestmark = pytest.mark.ros


def test_topic_list_info(ctl: Ctl, capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack("hardware_node", publisher=True):
        assert ctl("topic", "info", "/exo/gait_phase") == 0
        out = capsys.readouterr().out
        assert "type: exo_pantoe_msgs/msg/GaitPhase" in out
        assert "publishers: 1" in out
        assert "/fake_publisher: reliable, volatile" in out
        assert ctl("topic", "list") == 0
        lines = capsys.readouterr().out.splitlines()
        assert "/exo/gait_phase [exo_pantoe_msgs/msg/GaitPhase]" in lines
        assert "/exo/estop [std_msgs/msg/Bool]" in lines


def test_echo_count_and_field(ctl: Ctl, capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack(publisher=True):
        assert ctl("topic", "echo", "/exo/gait_phase", "--count", "3") == 0
        docs = [d for d in capsys.readouterr().out.split("---\n") if d.strip()]
        assert len(docs) == 3
        msgs = [yaml.safe_load(d) for d in docs]
        assert all(m["reason"] == "fake" and m["phase"] == 5 for m in msgs)
        assert [m["seq"] for m in msgs] == sorted(m["seq"] for m in msgs)
        assert set(msgs[0]["header"]) == {"stamp", "frame_id"}

        assert ctl("topic", "echo", "exo/gait_phase", "--count", "2", "--field", "reason") == 0
        assert capsys.readouterr().out == "fake\n---\nfake\n---\n"

        assert ctl("topic", "echo", "/exo/gait_phase", "--field", "phse") == 2
        err = capsys.readouterr().err
        assert "no field 'phse' in exo_pantoe_msgs/msg/GaitPhase" in err


def test_echo_receives_a_latched_message_published_before_it_started(
    ctl: Ctl, capsys: pytest.CaptureFixture[str]
) -> None:
    with fake_stack() as stack:
        stack.add_estop_button(pressed=True)
        assert ctl("topic", "echo", "/exo/estop", "--count", "1") == 0
        assert capsys.readouterr().out == "data: true\n---\n"
        assert ctl("topic", "info", "/exo/estop") == 0
        assert "/fake_estop_button: reliable, transient_local" in capsys.readouterr().out


def test_hz_of_a_100_hz_publisher(ctl: Ctl, capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack(publisher=True) as stack:
        before = stack.published[0]
        assert ctl("topic", "hz", "/exo/gait_phase", "--duration", "2") == 0
        published = stack.published[0] - before
        out = capsys.readouterr().out
        # Consistency, not wall-clock speed (the machine is shared): the figures describe the
        # messages received, which are at most those published meanwhile.
        rate = float(out.split("average rate:")[1].split()[0])
        lo = float(out.split("min:")[1].split("s")[0])
        hi = float(out.split("max:")[1].split("s")[0])
        window = int(out.split("window:")[1].split()[0])
        assert 0 < window < published, out
        assert lo <= 1.0 / rate <= hi, out


def test_unknown_topic(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--timeout", "0.5", "topic", "echo", "/exo/nothing"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        "exo-pantoe-ctl: no topic /exo/nothing in the graph within 0.5 s "
        "(`exo-pantoe-ctl topic list` shows the topics)"
    )


def test_hal_trigger_services(ctl: Ctl, capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack("hardware_node") as stack:
        hal = stack.nodes["hardware_node"]
        assert ctl("reset-fault") == 0
        assert capsys.readouterr().out.strip() == "/hardware_node/reset_fault: ok: reset_fault done"
        assert ctl("calibrate") == 0
        assert ctl("estop") == 0
        assert "until `exo-pantoe-ctl reset-fault`" in capsys.readouterr().out
        assert hal.triggers == ["reset_fault", "calibrate", "estop"]
        hal.refuse_reset = True
        assert ctl("reset-fault") == 2
        assert capsys.readouterr().err.strip() == (
            "exo-pantoe-ctl: /hardware_node/reset_fault refused: e-stop still engaged on /exo/estop"
        )


def test_service_that_does_not_answer_in_time(ctl: Ctl, capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack("hardware_node") as stack:
        assert ctl("reset-fault") == 0  # discovered, answering
        stack.nodes["hardware_node"].delays["calibrate"] = 1.5
        assert ctl("--timeout", "0.3", "calibrate") == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(
            "exo-pantoe-ctl: service /hardware_node/calibrate did not answer within 0.3 s"
        )
        assert "raise --timeout" in err


def test_lost_estop_and_reset_answers_are_checked_on_diagnostics(
    ctl: Ctl, capsys: pytest.CaptureFixture[str]
) -> None:
    """An e-stop or a reset whose answer is lost: the HAL's /diagnostics say whether it took
    effect (ok), or the call fails saying what they report."""
    with fake_stack("hardware_node", hal_diagnostics=True) as stack:
        hal = stack.nodes["hardware_node"]
        assert ctl("reset-fault") == 0  # discovered, answering
        capsys.readouterr()
        hal.delays = {"estop": 1.5, "reset_fault": 1.5}
        assert ctl("--timeout", "0.5", "estop") == 0
        out = capsys.readouterr().out
        assert "/hardware_node/estop: its answer was lost, but the e-stop is latched" in out, out
        assert "FAULT_ESTOP (test)" in out, out
        time.sleep(1.5)  # the late callback has returned: the fake HAL serves again
        assert ctl("--timeout", "0.5", "reset-fault") == 0
        out = capsys.readouterr().out
        assert "its answer was lost, but the HAL reports no latched fault" in out, out
        time.sleep(1.5)
        hal.faults.add("FAULT_WATCHDOG")
        hal.refuse_reset = True
        assert ctl("--timeout", "0.5", "reset-fault") == 2
        err = capsys.readouterr().err
        assert "did not answer within 0.5 s; the HAL still reports latched faults" in err, err
        assert "FAULT_WATCHDOG" in err, err


def test_hal_missing_on_another_domain(capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack("hardware_node"):
        # The HAL runs on this run's domain; --domain-id points the CLI elsewhere.
        other = str(200 + (int(os.environ["ROS_DOMAIN_ID"]) + 1) % 30)
        assert main(["--timeout", "0.5", "--domain-id", other, "reset-fault"]) == 2
    err = capsys.readouterr().err
    assert f"no node /hardware_node in the graph within 0.5 s (ROS_DOMAIN_ID={other};" in err


def _wait_until(predicate: Callable[[], bool], timeout: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout
    while not predicate() and time.monotonic() < deadline:
        time.sleep(0.02)
    return predicate()


def test_estop_topic_and_release(ctl: Ctl, capsys: pytest.CaptureFixture[str]) -> None:
    with fake_stack("hardware_node") as stack:
        hal = stack.nodes["hardware_node"]
        assert ctl("estop", "--topic") == 0
        assert "published True (e-stop) to 1 subscriber(s)" in capsys.readouterr().out
        # The HAL's e-stop reader keeps only the newest sample (latched QoS, depth 1): let it
        # take the True before the release replaces it.
        assert _wait_until(lambda: hal.estops == [True])
        assert ctl("estop", "--release") == 0
        out = capsys.readouterr().out
        assert "published False (release)" in out
        assert "reset-fault" in out
        assert _wait_until(lambda: hal.estops == [True, False])


@pytest.mark.parametrize(
    ("argv", "sig"),
    [
        (["topic", "echo", "/exo/gait_phase", "--field", "seq"], signal.SIGINT),
        (["topic", "hz", "/exo/gait_phase"], signal.SIGTERM),
    ],
)
def test_ctrl_c_or_sigterm_during_echo_or_hz_exits_0_quietly(
    argv: list[str], sig: signal.Signals
) -> None:
    with fake_stack(publisher=True):
        proc = subprocess.Popen(
            ["exo-pantoe-ctl", *argv],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=os.environ.copy(),
        )
        try:
            assert proc.stdout is not None
            first = proc.stdout.readline()  # a message arrived, or a rate was printed
            assert first.strip().isdigit() or first.startswith("average rate:")
            proc.send_signal(sig)
            _, err = proc.communicate(timeout=10)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 0
        assert "Traceback" not in err
        assert err == ""


def test_estop_hold_keeps_the_latched_value_for_late_joiners(
    ctl: Ctl, capsys: pytest.CaptureFixture[str]
) -> None:
    with fake_stack("hardware_node") as stack:
        proc = subprocess.Popen(
            ["exo-pantoe-ctl", "estop", "--topic", "--hold"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            assert proc.stdout is not None
            assert "published True (e-stop) to 1 subscriber(s)" in proc.stdout.readline()
            assert proc.stdout.readline().startswith("holding /exo/estop latched")
            # A subscriber that starts now still gets the e-stop.
            assert ctl("topic", "echo", "/exo/estop", "--count", "1") == 0
            assert capsys.readouterr().out == "data: true\n---\n"
            proc.send_signal(signal.SIGINT)
            _, err = proc.communicate(timeout=10)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 0
        assert err == ""
        assert stack.nodes["hardware_node"].estops[0] is True
