"""System tests: the whole stack as separate processes, lockstep, recorded, analysed."""

from __future__ import annotations

import math
import os
import signal
import subprocess
from pathlib import Path

import pytest

from tests.system.bagtools import read_msgs, read_raw

pytestmark = [pytest.mark.ros, pytest.mark.slow]

EVENTS = {1: "HS", 2: "FF", 3: "MS", 4: "HO", 5: "TO"}
SAMPLE_TOPICS = ["/exo/ankle/sea_state", "/exo/toe/sea_state", "/exo/foot_sensors"]


def _run(tmp: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["exo-pantoe-run", "--out", str(tmp), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def _bag_of(proc: subprocess.CompletedProcess[str]) -> Path:
    for line in proc.stdout.splitlines():
        if line.startswith("bag: "):
            return Path(line[5:].strip())
    raise AssertionError(f"no bag path printed:\n{proc.stdout}\n{proc.stderr}")


def _leftover_nodes(tag: str) -> list[str]:
    out = subprocess.run(
        ["ps", "-ww", "-eo", "pid,args"], capture_output=True, text=True, check=True
    )
    return [ln for ln in out.stdout.splitlines() if tag in ln and "ps -eo" not in ln]


@pytest.fixture(scope="module")
def lockstep_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    tmp = tmp_path_factory.mktemp("lockstep")
    proc = _run(tmp, "--scenario", "active_toe", "--strides", "10", "--seed", "7")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert _leftover_nodes(str(tmp)) == [], "node processes left behind"
    return _bag_of(proc), proc.stdout


def test_every_stride_shows_all_events_in_order(lockstep_run: tuple[Path, str]) -> None:
    bag, _ = lockstep_run
    phases = read_msgs(bag, ["/exo/gait_phase"])["/exo/gait_phase"]
    events: list[str] = []
    last = None
    for msg in phases:
        key = (msg.last_event, msg.last_event_time)
        if msg.last_event and key != last:
            events.append(EVENTS[msg.last_event])
            last = key
    first_hs = events.index("HS")
    cycle = ["HS", "FF", "MS", "HO", "TO"]
    strides = [events[i : i + 5] for i in range(first_hs, len(events) - 4, 5)]
    assert len(strides) >= 9, events
    for s in strides:
        assert s == cycle, f"stride events out of order: {s} in {events}"


def test_no_watchdog_trip_and_no_loss(lockstep_run: tuple[Path, str]) -> None:
    bag, _ = lockstep_run
    msgs = read_msgs(bag, [*SAMPLE_TOPICS, "/exo/gait_phase", "/exo/ankle/motor_command"])
    for topic, items in msgs.items():
        seqs = [m.seq for m in items]
        assert seqs == list(range(len(seqs))), f"{topic}: lost messages (seq gaps)"
    watchdog = 2  # SeaState.STATUS_FAULT_WATCHDOG
    for topic in ("/exo/ankle/sea_state", "/exo/toe/sea_state"):
        assert not any(m.status & watchdog for m in msgs[topic]), f"{topic}: watchdog tripped"
        ticks = [m.tick for m in msgs[topic]]
        assert ticks == list(range(len(ticks))), f"{topic}: skipped ticks"
    n = len(msgs["/exo/ankle/sea_state"])
    assert len(msgs["/exo/gait_phase"]) >= n - 1  # lockstep: one phase per tick
    assert len(msgs["/exo/ankle/motor_command"]) >= n - 1


def test_critical_path_ran_at_fifo_and_the_bag_says_so(lockstep_run: tuple[Path, str]) -> None:
    """The HAL reports its scheduling on /diagnostics; the provenance records what was applied."""
    import yaml

    from exo_pantoe_control.common import sched
    from exo_pantoe_control.recording import metadata

    bag, _ = lockstep_run
    expected = "SCHED_FIFO 10" if sched.fifo_permitted(10) else "SCHED_OTHER 0"
    seen = {
        kv.value
        for msg in read_msgs(bag, ["/diagnostics"])["/diagnostics"]
        for st in msg.status
        if st.name == "hardware_node: loop"
        for kv in st.values
        if kv.key == "scheduling"
    }
    assert seen == {expected}
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    prov = metadata.provenance(info)
    assert prov["scheduling"]["policy"] == expected.split(maxsplit=1)[0]
    assert prov["scenario"]["priority"] == 10


def test_energy_report_exists_and_is_finite(lockstep_run: tuple[Path, str]) -> None:
    bag, stdout = lockstep_run
    assert "ankle" in stdout and "toe" in stdout
    png = bag / "energy.png"
    assert png.is_file() and png.stat().st_size > 1000
    csv = png.with_suffix(".csv").read_text().splitlines()
    assert len(csv) >= 2
    numbers = [float(x) for row in csv[1:] for x in row.split(",") if _is_number(x)]
    assert numbers and all(math.isfinite(x) for x in numbers)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _lockstep_twice_and_fast(tmp_path: Path, *args: str) -> list[dict[str, list[bytes]]]:
    """The raw bags of two lockstep runs and one fast-mode run of the same command line."""
    runs = []
    for i, extra in enumerate([[], [], ["--fast"]]):
        proc = _run(tmp_path / str(i), *args, "--no-analysis", *extra)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        runs.append(read_raw(_bag_of(proc)))
    return runs


def test_same_seed_same_samples_and_fast_mode_agrees(tmp_path: Path) -> None:
    first, second, fast = _lockstep_twice_and_fast(
        tmp_path, "--scenario", "active_toe", "--strides", "3", "--seed", "11"
    )
    # Fast mode records everything but the nodes' /diagnostics (wall-clock statistics).
    assert set(first) - set(fast) == {"/diagnostics"}
    assert set(second) == set(first)
    for topic in sorted(set(fast)):
        if topic == "/exo/estop":
            assert first[topic] == second[topic] == fast[topic] == []  # nobody pressed it
            continue
        assert len(first[topic]) > 2500, f"{topic}: only {len(first[topic])} samples"
        # Whole bags, not prefixes: the HAL ends the walk at the tick fast mode ends it.
        assert first[topic] == second[topic], f"{topic}: lockstep runs differ"
        assert first[topic] == fast[topic], f"{topic}: fast mode differs from lockstep"


_KILL_RATE_HZ = 100.0
_KILL_WATCHDOG_TICKS = 8


def _walk_and_kill_the_ankle_controller(out: Path) -> tuple[int, str] | None:
    """A realtime run whose ankle controller is SIGKILLed once a stride is walked: the run's
    exit status and stderr; None when the watchdog (a machine stall) ended it before that."""
    scenario = out / "rt.yaml"
    scenario.write_text(
        "name: rt_kill\nclock: realtime\nnodes: [hardware_node, gait_phase_detector, "
        "ankle_controller, recorder]\nexpected_commands: [ankle]\nparameters:\n"
        f"  hardware_node: {{rate_hz: {_KILL_RATE_HZ}, "
        f"command_timeout: {_KILL_WATCHDOG_TICKS / _KILL_RATE_HZ}}}\n"
    )
    argv = ["exo-pantoe-run", "--out", str(out), "--scenario", str(scenario)]
    argv += ["--strides", "20", "--no-analysis"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        victim = None
        assert proc.stderr is not None
        # Wait until it walks: the progress bar (one line per stride off a terminal).
        seen: list[str] = []
        for line in proc.stderr:
            seen.append(line)
            if " 1/20 strides" in line:
                break
        else:
            proc.wait()
            if "FAULT_WATCHDOG" in "".join(seen):
                return None
            raise AssertionError(f"run ended before walking a stride: {''.join(seen)}")
        for line in _leftover_nodes(str(out)):
            if "ankle_controller" in line and "--params-file" in line:
                victim = int(line.split()[0])
        assert victim is not None, "ankle_controller process not found"
        os.kill(victim, signal.SIGKILL)
        _out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, err


def test_killed_controller_zeroes_current_and_fails_the_run(tmp_path: Path) -> None:
    # Realtime: in lockstep the HAL would (rightly) stop stepping when an answer is missing;
    # in realtime it keeps ticking, so the bag shows what the watchdog does to the current.
    # 100 Hz with an 8-tick watchdog: slow enough for the loaded 2-core test machine to keep
    # up in realtime. Its hypervisor still stalls every process at times for up to ~110 ms;
    # a stall before the kill trips the watchdog legitimately (the run ends before its first
    # stride, or its first trip precedes the controller's last answer), and such a run says
    # nothing of the kill: it is run again.
    for attempt in range(4):
        out = tmp_path / f"attempt{attempt}"
        out.mkdir()
        walked = _walk_and_kill_the_ankle_controller(out)
        assert _leftover_nodes(str(out)) == [], "node processes left behind"
        if walked is None:
            continue  # stalled before the first stride: nothing to kill yet
        returncode, err = walked
        bag = next(p for p in out.iterdir() if p.is_dir() and p.name.startswith("rt_kill"))
        states = read_msgs(bag, ["/exo/ankle/sea_state", "/exo/ankle/motor_command"])
        samples = states["/exo/ankle/sea_state"]
        last_answered = states["/exo/ankle/motor_command"][-1].answers_tick
        watchdog, enabled = 2, 1  # SeaState.STATUS_FAULT_WATCHDOG, STATUS_ENABLED
        tripped = [s.tick for s in samples if s.status & watchdog]
        if not tripped or tripped[0] > last_answered:
            break
    else:
        raise AssertionError("the watchdog tripped before the kill in all four runs")
    assert returncode != 0
    # The cause, whether the orchestrator saw the death or the watchdog's trip first.
    assert err.startswith("exo-pantoe-run: FAILED: ankle_controller: exited with status -9"), err
    # The killed node never reported its final counts: its topics' tail is unknown, said after
    # the failure (realtime: a warning, not the reason).
    assert "warning: the bag is incomplete:" in err and "tail unknown" in err, err
    assert tripped, "the watchdog never tripped after the controller died"
    # Within 10 ticks of the last answer (the bound): the ticks the HAL ran, because a
    # stalled realtime loop skips deadline slots, and a skipped slot runs no code and writes
    # no current.
    ran_until_trip = [s.tick for s in samples if last_answered < s.tick <= tripped[0]]
    assert len(ran_until_trip) <= 10, (
        f"watchdog tripped at tick {tripped[0]}, {len(ran_until_trip)} ticks run after the "
        f"last answer (for tick {last_answered})"
    )
    after = [s for s in samples if s.tick > tripped[0]]
    assert after, "the HAL published nothing after the trip"
    assert not any(s.status & enabled for s in after), "current enabled after the trip"
    # Open circuit: no current is driven. The winding still conducts through the bridge's
    # freewheel diodes while the wearer back-drives the motor faster than the bus voltage
    # allows (back-EMF > bus): that current is physics, not a command, so it is excluded.
    from exo_pantoe_control.device import DEVICE

    k = DEVICE.joint("ankle").motor.torque_constant
    quiet = [s for s in after if abs(k * s.motor_velocity) < 0.9 * s.bus_voltage]
    assert len(quiet) > len(after) // 2
    worst = max(quiet, key=lambda s: abs(s.motor_current))
    # 0.1 A: the simulated current sensor's zero offset (20 mA) plus a few sigma of its noise.
    assert abs(worst.motor_current) < 0.1, (
        f"current {worst.motor_current:.3f} A at tick {worst.tick} after the trip at tick "
        f"{tripped[0]} (last answer {last_answered})"
    )


def test_node_refused_at_start_up_fails_the_run_naming_it(tmp_path: Path) -> None:
    """A parameter out of its range in a scenario: the node refuses to start, the run exits 1
    naming the node and the parameter, claims no bag, and leaves no process behind."""
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(
        "name: bad_ctrl\n"
        "nodes: [hardware_node, gait_phase_detector, ankle_controller, recorder]\n"
        "expected_commands: [ankle]\n"
        "parameters: {ankle_controller: {assistance: 5.0}}\n"
    )
    proc = _run(tmp_path, "--scenario", str(scenario), "--strides", "2", "--no-analysis")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "ankle_controller: exited during start-up with status 2" in proc.stderr
    assert "assistance" in proc.stderr and "Max: 1.5" in proc.stderr
    assert "bag: none written" in proc.stdout
    assert "Traceback" not in proc.stderr
    assert _leftover_nodes(str(tmp_path)) == []


def test_hal_refusing_its_backend_parameter_fails_the_run_saying_why(tmp_path: Path) -> None:
    """The HAL starts and refuses a bad value at configure: the run quotes the reason the
    node logged (not just "see its log") and leaves no process behind."""
    scenario = tmp_path / "bad_sim.yaml"
    scenario.write_text("name: bad_sim\nparameters: {hardware_node: {sim.noise_scale: -1.0}}\n")
    proc = _run(tmp_path, "--scenario", str(scenario), "--strides", "2", "--no-analysis")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert (
        "hardware_node: configure refused (node is unconfigured): backend 'sim': sim backend: "
        "noise_scale: -1.0 is outside the allowed range [0, 10]"
    ) in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
    assert _leftover_nodes(str(tmp_path)) == []


def test_node_hung_at_start_up_fails_the_run_naming_it(tmp_path: Path) -> None:
    """A node that never offers its lifecycle services (SIGSTOPped as soon as it exists): the
    run exits 1 naming it as hung, and no process is left (a stopped one needs SIGKILL)."""
    import time

    proc = subprocess.Popen(
        [
            "exo-pantoe-run",
            "--out",
            str(tmp_path),
            "--strides",
            "1",
            "--no-analysis",
            "--startup-timeout",
            "4",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    stopped = None
    deadline = time.monotonic() + 20
    while stopped is None and time.monotonic() < deadline and proc.poll() is None:
        for line in _leftover_nodes(str(tmp_path)):
            if "lib/exo_pantoe_control/toe_controller " in line:
                stopped = int(line.split()[0])
                os.kill(stopped, signal.SIGSTOP)
                break
        time.sleep(0.005)
    out, err = proc.communicate(timeout=120)
    assert stopped is not None, "never saw toe_controller start"
    assert proc.returncode == 1, out + err
    # Stopped before its services came up (the usual case), or, if it was quicker than this
    # poll, while being configured: a hang at start-up either way, and named.
    assert (
        "toe_controller: hung at start-up (no lifecycle services after 4 s)" in err
        or "toe_controller: no answer to configure within 4 s" in err
    ), err
    assert _leftover_nodes(str(tmp_path)) == []


def test_compare_runs_the_three_foot_cases(tmp_path: Path) -> None:
    """`--compare` (fast, to keep it short): three bags, one table with a column each, the toe
    motor's energy only where it works, the model's caveat said, and the comparison PNG."""
    proc = _run(tmp_path, "--fast", "--compare", "--strides", "2")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = proc.stdout
    names = ("rigid_plate", "passive_toe", "active_toe")
    # (the lines naming the comparison's files hold the three names too)
    header = [ln for ln in out.splitlines() if all(n in ln for n in names) and "compare_" not in ln]
    assert len(header) == 1, out  # one table, a column per case, in the paper's order
    assert [header[0].index(n) for n in names] == sorted(header[0].index(n) for n in names)
    toe = out.split("-- toe", 1)[1].splitlines()
    battery = next(ln for ln in toe if ln.startswith("battery energy [J]"))
    rigid, passive, active = (
        float(cell.split("±")[0]) for cell in battery[28:].split("  ") if "±" in cell
    )
    assert rigid == 0.0 and passive == 0.0 and active > 0.5
    assert "note: the simulated wearer drives each joint" in out
    # the run's summary says per bag how many strides it is over (fast mode loses nothing)
    strides = next(ln for ln in out.splitlines() if ln.startswith("strides used (of complete)"))
    assert strides.split()[4:] == ["2", "of", "2"] * 3, strides
    assert "left out" not in out
    pngs = list(tmp_path.glob("compare_*.png"))
    assert len(pngs) == 1 and pngs[0].stat().st_size > 1000
    # named after the comparison (not after its last case), its CSV beside it
    assert pngs[0].name.startswith("compare_rigid_plate-passive_toe-active_toe_"), pngs[0].name
    assert pngs[0].name.endswith("_seed1.png") and pngs[0].with_suffix(".csv").is_file()
    assert len([p for p in tmp_path.iterdir() if p.is_dir() and not p.name.startswith(".")]) == 3


def test_the_dynamic_wearer_is_deterministic_in_lockstep_fast_mode_and_rerun(
    tmp_path: Path,
) -> None:
    # Issue 14: lockstep = fast mode = rerun, bit for bit, on the same machine and wheel
    # (across CPUs is not promised), whole bags: the HAL ends the walk at the tick fast mode does.
    first, second, fast = _lockstep_twice_and_fast(
        tmp_path,
        "--scenario",
        "passive_toe",
        "--wearer",
        "dynamic",
        "--strides",
        "2",
        "--seed",
        "7",
    )
    assert set(first) - set(fast) == {"/diagnostics"}
    for topic in sorted(set(fast) - {"/exo/estop"}):
        assert len(first[topic]) > 2000, f"{topic}: only {len(first[topic])} samples"
        assert first[topic] == second[topic], f"{topic}: lockstep runs differ"
        assert first[topic] == fast[topic], f"{topic}: fast mode differs from lockstep"


def test_a_dynamic_wearer_run_reports_the_ankles_mechanical_work(tmp_path: Path) -> None:
    """With the body, the run's analysis takes its strides from the ground truth and prints
    the device's and the wearer's ankle work after the battery table (issue 14's (b))."""
    proc = _run(
        tmp_path, "--fast", "--scenario", "passive_toe", "--wearer", "dynamic", "--strides", "2"
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = proc.stdout
    assert "ankle mechanical work per stride [J]" in out, out
    rows = [ln for ln in out.splitlines() if ln.count("|") == 9 and "device" not in ln]
    assert [r.split("|")[0].strip() for r in rows][-1] == "mean" and len(rows) >= 2, out
    wearer_positive = float(rows[-1].split("|")[4])
    assert wearer_positive > 5.0  # the wearer's ankle pushes off (tens of J per stride)
    assert "note: the simulated wearer drives each joint" not in out  # the prescribed caveat
