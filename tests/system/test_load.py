"""Lockstep records every sample whatever the load (issue: "every sample recorded"): with the
machine saturated, and with the recorder stopped for 2 s mid-run, the bag is complete (no loss,
no tail, no skipped or repeated tick) and equals an unloaded run of the same seed, whole.

The unloaded reference is a fast-mode run: it runs no DDS and no scheduler can change it, and
tests/system/test_stack.py shows it equal to lockstep bag for bag. No timing is asserted."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from bench.load import saturated
from exo_pantoe_control.common import sched
from exo_pantoe_control.common.domain import reserve_domain
from exo_pantoe_control.recording.info import content_digest
from exo_pantoe_control.recording.loss import incomplete

pytestmark = [pytest.mark.ros, pytest.mark.slow]

CHAIN_PRIORITY = 10  # exo-pantoe-run's default
SCENARIO = (
    "name: load\n"
    "parameters:\n"
    "  hardware_node: {recorder_window: 100, lockstep_wait_timeout: 10.0}\n"
)
ARGS = ("--strides", "3", "--seed", "5", "--no-analysis")


def _argv(out: Path, *extra: str) -> list[str]:
    scenario = out / "load.yaml"
    out.mkdir(parents=True, exist_ok=True)
    scenario.write_text(SCENARIO)
    return ["exo-pantoe-run", "--out", str(out), "--scenario", str(scenario), *ARGS, *extra]


def _bag_of(stdout: str) -> Path:
    for line in stdout.splitlines():
        if line.startswith("bag: "):
            return Path(line[5:].strip())
    raise AssertionError(f"no bag path printed:\n{stdout}")


def _run(out: Path, *extra: str) -> Path:
    proc = subprocess.run(
        _argv(out, *extra), capture_output=True, text=True, timeout=900, check=False
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return _bag_of(proc.stdout)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    return content_digest(_run(tmp_path_factory.mktemp("reference"), "--fast"))


def _assert_complete_and_equal(bag: Path, reference: dict[str, str]) -> dict[str, object]:
    report = yaml.safe_load((bag / "loss.yaml").read_text())
    assert incomplete(report) == [], report
    digest = content_digest(bag)
    assert set(digest) - set(reference) == {"/diagnostics"}
    for topic, value in reference.items():
        assert digest[topic] == value, f"{topic}: differs from the unloaded run"
    return dict(report)


def test_saturated_machine_loses_nothing_and_changes_nothing(
    tmp_path: Path, reference: dict[str, str]
) -> None:
    fifo = CHAIN_PRIORITY + 10 if sched.fifo_permitted(CHAIN_PRIORITY + 10) else 0
    with saturated(per_core=2, fifo_priority=fifo) as pids:
        assert all(_alive(p) for p in pids)
        bag = _run(tmp_path)
        assert all(_alive(p) for p in pids), "a load process ended before the run did"
    _assert_complete_and_equal(bag, reference)


def test_stopped_recorder_holds_the_hal_and_loses_nothing(
    tmp_path: Path, reference: dict[str, str]
) -> None:
    # 215..231: a domain whose DDS ports lie above Linux's ephemeral range (the ROS 2 docs' safe
    # band), apart from conftest's so no node of this pytest process shares it, and reserved
    # so no other session's load test does.
    lease = reserve_domain(range(215, 232))
    domain = lease.domain
    seen_tick = _TickWatch(domain)
    # Files, not pipes: the nodes log to the orchestrator's stderr, and a pipe nobody reads
    # while the run goes on fills (64 KiB) and blocks every node that writes to it.
    out_path, err_path = tmp_path / "run.out", tmp_path / "run.err"
    with out_path.open("w") as out_file, err_path.open("w") as err_file:
        proc = subprocess.Popen(
            _argv(tmp_path, "--domain-id", str(domain)), stdout=out_file, stderr=err_file
        )
    stopped = False
    recorder = 0
    try:
        reached = seen_tick.wait_for(1000, timeout=300, alive=lambda: proc.poll() is None)
        assert reached, (
            f"the HAL never reached tick 1000 (newest seen: {seen_tick.status.tick}, run "
            f"exit code {proc.poll()}):\n{_tail(out_path)}\n{_tail(err_path)}"
        )
        recorder = _pid_of("lib/exo_pantoe_control/recorder ", str(tmp_path))
        os.kill(recorder, signal.SIGSTOP)
        stopped = True
        time.sleep(2.0)
        os.kill(recorder, signal.SIGCONT)
        stopped = False
        proc.wait(timeout=600)
    finally:
        seen_tick.close()
        lease.release()
        if stopped:
            os.kill(recorder, signal.SIGCONT)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    out, err = out_path.read_text(), err_path.read_text()
    assert proc.returncode == 0, out + err
    bag = _bag_of(out)
    _assert_complete_and_equal(bag, reference)
    held = _last_hal_value(bag, "recorder_held_ticks")
    assert held is not None and int(held) > 0, "the HAL never held a tick for the recorder"


def _tail(path: Path, lines: int = 40) -> str:
    return "\n".join(path.read_text().splitlines()[-lines:])


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def _pid_of(executable: str, tag: str) -> int:
    out = subprocess.run(
        ["ps", "-ww", "-eo", "pid,args"], capture_output=True, text=True, check=True
    )
    for line in out.stdout.splitlines():
        if executable in line and tag in line:
            return int(line.split()[0])
    raise AssertionError(f"no process {executable!r} with {tag!r}")


def _last_hal_value(bag: Path, key: str) -> str | None:
    from tests.system.bagtools import read_msgs

    value = None
    for msg in read_msgs(bag, ["/diagnostics"]).get("/diagnostics", []):
        for st in msg.status:
            if st.name == "hardware_node: loop":
                value = next((kv.value for kv in st.values if kv.key == key), value)
    return value


class _TickWatch:
    """The HAL's tick from its /diagnostics, on the run's domain, in a thread of its own."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray

        from exo_pantoe_control.orchestration.hal_status import HalStatus, parse_hal_diagnostics
        from tests.rosutil import Spinner

        self.status = HalStatus()
        self._ctx = rclpy.Context()
        rclpy.init(context=self._ctx, domain_id=domain)
        self._node = rclpy.create_node("load_test_watch", context=self._ctx)
        self._node.create_subscription(
            DiagnosticArray, "/diagnostics", lambda m: parse_hal_diagnostics(m, self.status), 10
        )
        self._spinner = Spinner(self._ctx, self._node)

    def wait_for(self, tick: int, timeout: float, alive: Callable[[], bool]) -> bool:
        """True once the HAL said a tick >= `tick`; False after `timeout` or once not alive()."""
        end = time.monotonic() + timeout
        while time.monotonic() < end and alive():
            if self.status.tick >= tick:
                return True
            time.sleep(0.01)
        return self.status.tick >= tick

    def close(self) -> None:
        import rclpy

        self._spinner.stop()
        self._node.destroy_node()
        rclpy.shutdown(context=self._ctx)
