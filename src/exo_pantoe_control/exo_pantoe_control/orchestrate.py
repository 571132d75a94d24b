"""`exo-pantoe-run`: walk the simulated exoskeleton, record it, report energy per stride.

A plain Python script (no ros2 launch): starts the five nodes as separate processes from their
installed executables, brings them up in DESIGN.md's order through their lifecycle services,
runs the scenario for N strides, stops them with SIGINT in order, and runs the energy analysis
on the bag. `--fast` composes the same objects in one loop with no DDS.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from .common import sched, topics
from .common.errors import DomainError
from .orchestration import scenario as scen
from .orchestration.errors import OrchestrationError, ScenarioError

# Issue 14: no Fig. 11 study may run on the dynamic wearer before its body passes issue 13's
# validation check. tests/sim/test_body_validation.py holds this flag equal to the check's
# verdict, so it cannot say "ready" while a row fails (or stay False once all pass). True since
# the trajectory-optimised 1.1 m/s gait passes every row (docs/wearer.md, "Validation").
DYNAMIC_STUDY_READY = True
# The study's strides 1-3 settle and are excluded (issue 14).
STUDY_SETTLE_STRIDES = 3
EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2


# Said where the comparison is read: identical ankle columns are the model, not a fault.
COMPARE_NOTE = (
    "note: the simulated wearer drives each joint along its own normative trajectory, so the "
    "foot case changes the toe's energy but not the ankle's (the paper's Fig. 11a, rigid plate "
    "costing the ankle more, needs foot-ground coupling the model lacks; README, Known "
    "limitations)"
)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="exo-pantoe-run",
        description=(
            "Walk the simulated EXO-PANTOE 1 for N strides (HAL + detector + controllers + "
            "recorder as separate processes, lockstep by default), record an MCAP bag under "
            "--out, and print the energy per stride and joint."
        ),
    )
    p.add_argument(
        "--scenario",
        default="active_toe",
        help="shipped scenario name (rigid_plate, passive_toe, active_toe) or a YAML file",
    )
    p.add_argument("--strides", type=int, help="strides to walk (default: the scenario's, 20)")
    p.add_argument("--seed", type=int, help="random seed (default: the scenario's)")
    p.add_argument("--clock", choices=scen.CLOCKS, help="lockstep (default) or realtime")
    p.add_argument("--fast", action="store_true", help="one Python loop, no DDS, same bag")
    p.add_argument(
        "--backend",
        help="the HAL's backend (default: the scenario's, sim): sim, cia402_sim (simulated "
        "CANopen drives on a virtual bus in the HAL's process) or cia402 (the same drives in "
        "a process of their own, exo-pantoe-drive-sim, over a unix socket; not with --fast)",
    )
    p.add_argument(
        "--wearer",
        choices=("prescribed", "dynamic"),
        help="the simulated wearer (default: the scenario's sim.wearer, prescribed): "
        "prescribed (normative joint paths and loads) or dynamic (the MuJoCo body; "
        "docs/wearer.md)",
    )
    p.add_argument(
        "--speed",
        type=float,
        help="walking speed [m/s] (default: the scenario's, 1.1); the dynamic wearer walks "
        "only the speeds it has a reference gait for (docs/wearer.md)",
    )
    p.add_argument(
        "--strength",
        type=float,
        help="the dynamic wearer's strength, [0, 1.5] (default 1): its exo-side ankle's torque "
        "capacity x this (the paper's subject's injured ankle); with --wearer dynamic only",
    )
    p.add_argument(
        "--priority",
        type=_priority,
        help="SCHED_FIFO priority of the HAL, detector and controllers, 0 = normal scheduling "
        f"(default: the scenario's, {scen.DEFAULT_PRIORITY}; needs root or CAP_SYS_NICE)",
    )
    p.add_argument("--out", default="bags", help="directory for the new bag (default: bags/)")
    p.add_argument("--compare", action="store_true", help="run the three foot cases, compare")
    p.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID (default: one of this run's own)")
    p.add_argument("--no-analysis", action="store_true", help="skip the energy report")
    p.add_argument(
        "--startup-timeout", type=float, default=30.0, help="seconds a node may take to come up"
    )
    return p


def check_loss(bag: Path) -> tuple[str, str]:
    """The recorder's loss.yaml, said where the user looks: (failure, warning), '' for none. In
    lockstep and fast mode a complete bag is guaranteed by construction, so anything missing
    there is a failure; in realtime losses can happen, and are a warning."""
    import yaml

    from .recording.loss import incomplete

    path = bag / "loss.yaml"
    if not path.is_file():
        return "", ""  # no report: a recorder that crashed is reported as the run's failure
    report = yaml.safe_load(path.read_text()) or {}
    missing = incomplete(report)
    if not missing:
        return "", ""
    what = f"the bag is incomplete: {', '.join(missing)} (per topic: {path})"
    return ("", what) if report.get("clock") == "realtime" else (what, "")


def _priority(text: str) -> int:
    try:
        value = int(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from exc
    try:
        sched.check_priority(value, "--priority")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc
    return value


def bag_path(out: Path, scenario: scen.Scenario) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    base = out / f"{scenario.name}_{stamp}_seed{scenario.seed}"
    path, i = base, 1
    while path.exists():
        path = Path(f"{base}_{i}")
        i += 1
    return path


def compare_path(out: Path, scenarios: Sequence[scen.Scenario], stamp: str) -> Path:
    """The comparison's PNG (its CSV beside it), named like a bag after the cases compared, the
    time and the seed they share: compare_rigid_plate-passive_toe-active_toe_<time>_seed1.png."""
    seeds = {s.seed for s in scenarios}
    seed = f"_seed{seeds.pop()}" if len(seeds) == 1 else ""
    base = out / f"compare_{'-'.join(s.name for s in scenarios)}_{stamp}{seed}"
    path, i = Path(f"{base}.png"), 1
    while path.exists() or path.with_suffix(".csv").exists():
        path = Path(f"{base}_{i}.png")
        i += 1
    return path


def _scenario(args: argparse.Namespace, name: str) -> scen.Scenario:
    scenario = scen.load(name).with_overrides(
        strides=args.strides,
        seed=args.seed,
        clock=args.clock,
        priority=args.priority,
        backend=args.backend,
        speed=args.speed,
    )
    if args.wearer is not None:
        scenario = scenario.with_node_parameter(topics.HARDWARE_NODE, "sim.wearer", args.wearer)
    if args.strength is not None:
        if not dynamic_wearer(scenario):
            raise ScenarioError(
                f"--strength {args.strength}: the strength is the dynamic wearer's "
                "(add --wearer dynamic); the prescribed wearer follows its normative paths"
            )
        scenario = scenario.with_node_parameter(topics.HARDWARE_NODE, "sim.strength", args.strength)
    return scenario


def run_one(args: argparse.Namespace, scenario: scen.Scenario) -> tuple[int, Path | None]:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bag = bag_path(out, scenario)
    if args.fast:
        from .orchestration.fast import run_fast

        result = run_fast(scenario, bag)
    else:
        from .common.domain import run_domain
        from .orchestration.run import run_stack

        with run_domain(args.domain_id) as domain:  # held until the run ends
            print(f"domain: {domain} (exo-pantoe-ctl --domain-id {domain} status)", flush=True)
            result = run_stack(
                scenario, bag, domain_id=domain, startup_timeout=args.startup_timeout
            )
    warning = ""
    if bag.exists():
        print(f"bag: {bag}")
        incomplete, warning = check_loss(bag)
        if incomplete and not result.failure:
            result.failure = f"{scenario.clock}{' (fast)' if args.fast else ''}: {incomplete}"
    else:
        print("bag: none written (the run ended before the recorder was configured)")
    if result.failure:
        print(f"exo-pantoe-run: FAILED: {result.failure}", file=sys.stderr)
    if warning:  # after the failure, which is what the user must read first
        print(f"exo-pantoe-run: warning: {warning}", file=sys.stderr)
    if result.failure:
        from .orchestration.run import run_dir_of

        print(f"node logs: {run_dir_of(bag) / 'logs'}", file=sys.stderr)
        return EXIT_FAILED, bag if bag.exists() else None
    rtf = result.sim_time / result.wall_time if result.wall_time > 0 else float("nan")
    print(
        f"walked {result.strides} strides, {result.sim_time:.2f} s simulated in "
        f"{result.wall_time:.2f} s wall (real-time factor {rtf:.2f}x, {scenario.clock}"
        f"{', fast' if args.fast else ''})"
    )
    return EXIT_OK, bag


def dynamic_wearer(scenario: scen.Scenario) -> bool:
    """Whether the scenario's HAL walks the MuJoCo body (sim.wearer: dynamic)."""
    return scenario.parameters.get(topics.HARDWARE_NODE, {}).get("sim.wearer") == "dynamic"


def analyse(bags: Sequence[Path], plot: Path | None, truth: bool = False, settle: int = 0) -> int:
    """The energy analysis of `bags`; `truth`: strides from the simulator's ground truth (with
    the dynamic wearer it carries the ankle's mechanical work); `settle`: strides left out."""
    from .analysis.cli import main as energy_main

    argv = [str(b) for b in bags]
    if truth:
        argv.append("--truth")
    if settle:
        argv += ["--settle", str(settle)]
    if plot is not None:
        argv += ["--plot", str(plot), "--csv", str(plot.with_suffix(".csv"))]
    return int(energy_main(argv))


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    names = list(scen.SHIPPED) if args.compare else [args.scenario]
    stamp = time.strftime("%Y%m%d-%H%M%S")
    bags: list[Path] = []
    if args.compare and args.wearer == "dynamic" and not DYNAMIC_STUDY_READY:
        print(
            "exo-pantoe-run: --compare --wearer dynamic is the Fig. 11 study, and the body has "
            "not passed its validation check yet (exo-pantoe-sim validate; docs/wearer.md, "
            "docs/fig11.md); single runs with --wearer dynamic are allowed",
            file=sys.stderr,
        )
        return EXIT_USAGE
    failed: list[str] = []
    try:
        cases = [_scenario(args, name) for name in names]  # every case checked before a run
        dynamic = all(dynamic_wearer(c) for c in cases)
        # The body's study goes on past a foot case that cannot walk (that is a result, said
        # below); with the prescribed wearer every case walks, so a failure stops the run.
        study = args.compare and dynamic
        for case in cases:
            code, bag = run_one(args, case)
            if code != EXIT_OK:
                if not study:
                    return code
                failed.append(case.name)
                continue
            assert bag is not None
            bags.append(bag)
    except (ScenarioError, OrchestrationError, DomainError) as exc:
        print(f"exo-pantoe-run: {exc}", file=sys.stderr)
        return EXIT_USAGE if isinstance(exc, ScenarioError) else EXIT_FAILED
    except KeyboardInterrupt:
        print("exo-pantoe-run: interrupted; nodes stopped", file=sys.stderr)
        return 130
    if not bags:
        return EXIT_FAILED
    if args.no_analysis:
        return EXIT_FAILED if failed else EXIT_OK
    # One run: beside its bag's data; a comparison: next to the three bags.
    plot = compare_path(Path(args.out), cases, stamp) if args.compare else bags[-1] / "energy.png"
    # The dynamic wearer's bags: strides and the ankle's work from the ground truth; the study
    # leaves out the settling strides.
    settle = STUDY_SETTLE_STRIDES if study else 0
    code = analyse(bags, plot, truth=dynamic, settle=settle)
    if plot.is_file():  # not when no bag had a stride to report (said on stderr)
        print(f"plot: {plot}")
    if args.compare and not dynamic:
        print(COMPARE_NOTE)
    if failed:
        print(
            f"not in the comparison: {', '.join(failed)} (the run failed; its cause and bag "
            "are above)"
        )
    return EXIT_OK if code == 0 and not failed else EXIT_FAILED


__all__ = ["main"]

if __name__ == "__main__":
    sys.exit(main())
