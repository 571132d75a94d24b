"""Benchmark of the whole stack (issue 7): lockstep and fast real-time factors beside a bare-DDS
echo baseline, and realtime command timeliness beside an rclpy-timer loop, all in this run."""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml
from rosbags.highlevel import AnyReader

from exo_pantoe_control.common import sched
from exo_pantoe_control.orchestration import scenario as scen

try:
    from bench import ceiling, dds_baseline, fast_parts
except ModuleNotFoundError:  # run as `python bench/orchestrate.py`: the repo root is not on path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from bench import ceiling, dds_baseline, fast_parts

STRIDES = 3


def _run(out: Path, *args: str) -> tuple[float, Path]:
    proc = subprocess.run(
        ["exo-pantoe-run", "--out", str(out), "--strides", str(STRIDES), "--no-analysis", *args],
        capture_output=True,
        text=True,
        timeout=1800,
        check=False,
    )
    bag_line = [ln for ln in proc.stdout.splitlines() if ln.startswith("bag: ")]
    if proc.returncode != 0 or not bag_line:
        raise RuntimeError(f"exo-pantoe-run {' '.join(args)} failed:\n{proc.stdout}{proc.stderr}")
    m = re.search(r"real-time factor ([0-9.]+)x", proc.stdout)
    return (float(m.group(1)) if m else float("nan")), Path(bag_line[0][5:])


def _hal_loop_diagnostics(bag: Path) -> dict[str, str]:
    last: dict[str, str] = {}
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        for conn, _t, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            for st in msg.status:
                if st.name == "hardware_node: loop":
                    last = {kv.key: kv.value for kv in st.values}
    return last


def _realtime(out: Path, rate_hz: float) -> dict[str, float]:
    scenario = out / f"rt_{int(rate_hz)}.yaml"
    scenario.write_text(
        yaml.safe_dump(
            {
                "name": f"active_toe_rt{int(rate_hz)}",
                "clock": "realtime",
                "nodes": [
                    "hardware_node",
                    "gait_phase_detector",
                    "ankle_controller",
                    "toe_controller",
                    "recorder",
                ],
                "expected_commands": ["ankle", "toe"],
                "parameters": {
                    "hardware_node": {
                        "rate_hz": rate_hz,
                        "command_timeout": max(0.005, 5.0 / rate_hz),
                    }
                },
            }
        )
    )
    try:
        _, bag = _run(out, "--scenario", str(scenario))
    except RuntimeError as exc:
        # A failed realtime run (typically the watchdog on a loaded machine) is a result too.
        lines = str(exc).strip().splitlines()
        why = [ln for ln in lines if "FAILED" in ln] or lines[-1:]
        print(f"realtime {rate_hz:.0f} Hz run failed: {why[0]}")
        bags = sorted(p for p in out.iterdir() if p.name.startswith(f"active_toe_rt{int(rate_hz)}"))
        if not bags:
            raise
        bag = bags[-1]
    d = _hal_loop_diagnostics(bag)
    it = float(d.get("iterations", "nan"))
    misses = max(float(v) for k, v in d.items() if k.startswith("misses_")) if d else float("nan")
    return {
        "applied_by_next_tick": 1.0 - misses / it if it > 0 else float("nan"),
        "latency_p50_ms": float(d.get("latency_p50_ms", "nan")),
        "latency_p99_ms": float(d.get("latency_p99_ms", "nan")),
        "achieved_rate_hz": float(d.get("achieved_rate_hz", "nan")),
        "periods_on_time": float(d.get("fraction_on_time", "nan")),
    }


def main() -> dict[str, float]:
    res: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        # The stack runs its critical path at SCHED_FIFO when permitted (scenario `priority`);
        # the bare echo is measured both ways, so either comparison can be made.
        prio = scen.DEFAULT_PRIORITY if sched.fifo_permitted(scen.DEFAULT_PRIORITY) else 0
        echo = dds_baseline.lockstep_echo_rate(ticks=3000)
        echo_fifo = dds_baseline.lockstep_echo_rate(ticks=3000, priority=prio) if prio else echo
        lock_rtf, _ = _run(out)
        lock_normal, _ = _run(out, "--priority", "0")
        fast_rtf, _ = _run(out, "--fast")
        res.update(
            baseline_echo_ticks_per_s=echo,
            baseline_echo_fifo_ticks_per_s=echo_fifo,
            lockstep_rtf=lock_rtf,
            lockstep_normal_priority_rtf=lock_normal,
            fast_rtf=fast_rtf,
        )
        print("bare-DDS lockstep echo (HAL + 2 echo ctrl + raw recorder):")
        print(f"   normal priority:                {echo:7.0f} ticks/s")
        print(f"   HAL + echoes at SCHED_FIFO {prio:2d}:   {echo_fifo:7.0f} ticks/s")
        print(
            f"lockstep, five nodes with models, critical path at SCHED_FIFO {prio}: RTF "
            f"{lock_rtf:5.2f}x = {lock_rtf * 1000:5.0f} ticks/s "
            f"({lock_rtf * 1000 / echo_fifo:4.2f} of the FIFO echo, "
            f"{lock_rtf * 1000 / echo:4.2f} of the normal one)  goal >= 1x: "
            f"{'met' if lock_rtf >= 1 else 'NOT met'}"
        )
        print(
            f"lockstep, five nodes, all at normal priority (--priority 0): RTF {lock_normal:5.2f}x"
            f" ({lock_normal * 1000 / echo:4.2f} of the normal echo)"
        )
        print(
            f"fast mode (no DDS):               RTF {fast_rtf:5.2f}x  goal >= 20x: "
            f"{'met' if fast_rtf >= 20 else 'NOT met'}"
        )
        res.update(fast_parts.main())
        for rate, goal in ((1000.0, 0.99), (500.0, 0.999)):
            rt = _realtime(out, rate)
            timer = dds_baseline.timer_loop(rate, seconds=5.0)
            res[f"realtime_{int(rate)}_applied_by_next_tick"] = rt["applied_by_next_tick"]
            res[f"timer_{int(rate)}_on_time"] = timer["on_time"]
            print(
                f"realtime {rate:4.0f} Hz stack: applied by next tick "
                f"{rt['applied_by_next_tick']:.4f} (goal >= {goal}: "
                f"{'met' if rt['applied_by_next_tick'] >= goal else 'NOT met'}), latency p50 "
                f"{rt['latency_p50_ms']:.3f} ms p99 {rt['latency_p99_ms']:.3f} ms (goal <= 1 ms), "
                f"rate {rt['achieved_rate_hz']:.0f} Hz, periods on time {rt['periods_on_time']:.4f}"
            )
            print(
                f"   rclpy-timer echo baseline:   on time {timer['on_time']:.4f}, latency p50 "
                f"{timer['latency_p50'] * 1e3:.3f} ms p99 {timer['latency_p99'] * 1e3:.3f} ms, "
                f"rate {timer['rate']:.0f} Hz"
            )
            # The machine's ceiling at this rate: no loop here can be more punctual.
            probe = ceiling.c_probe(5.0, 0, int(1e9 / rate))
            if probe is not None:
                res[f"cprobe_{int(rate)}_on_time"] = probe["fraction_on_time"]
                print(
                    f"   machine ceiling (C clock_nanosleep loop, no work): periods on time "
                    f"{probe['fraction_on_time']:.4f}, p99 error "
                    f"{probe['period_error_p99_ms']:.3f} ms, "
                    f"max {probe['period_error_max_ms']:.1f} ms"
                )
    return res


if __name__ == "__main__":
    main()
