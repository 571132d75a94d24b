"""exo-pantoe-sim: the body model's command line.

exo-pantoe-sim model --out body.xml [--foot-case CASE] [--body FILE] [--set key=value ...]
    write the MJCF of the body file, the exo foot as rigid_plate, passive_toe or active_toe
    (open it in MuJoCo's viewer: `python -m mujoco.viewer --mjcf body.xml`); the model is
    compiled by MuJoCo before the file is written.
exo-pantoe-sim validate [--speed 1.1] [--strides 21] [--gait FILE] [--report FILE]
                        [--foot-case CASE]
    walk the body on its reference gait (the foot case's own where one is shipped: the rigid
    plate's at 1.1 m/s) and print the validation table (docs/wearer.md);
    exit status 1 if a row fails or the walk ended early.
exo-pantoe-sim find-gait --out FILE [--speed 1.1] [--stride-time 1.149] [--strides N] [--settle N]
        [--toe-flat [--toe-flat-window A B] [--toe-flat-max-pf DEG]] [--cop-bound] [--ff-gain G]
        [--stepped [--objective power|axis_power|force]]
        [--optimise [--base-speed V] [--generations G] [--seed S] [--workers W] [--popsize L]
                    [--foot-case CASE] [--start-from FILE [--sigma0 S]] [--walk-strides N]
                    [--speed-cutoff RAD_S]]
    search a reference periodic gait (find_gait.py) and write it as a gait file; --toe-flat
    starts from the toe-flat terminal stance (chain.py), --stepped runs find_stepped;
    --optimise then corrects that gait by trajectory optimisation (optimise_gait.py, CMA-ES),
    or with --base-speed the gait shipped for that speed (for this foot case and strength,
    reference.shipped_name), retimed to --speed, --stride-time;
    --foot-case: the exo foot the optimisation's body walks on (default active_toe);
    --start-from: CMA-ES starts from that earlier search's decision vector (a warm start);
    --walk-strides: the objective's walk (default 9); --speed-cutoff: a walk whose exo ankle
    passes it counts as ended there (optimise_gait.Objective.speed_cutoff).
exo-pantoe-sim filmstrip --out stride.png [--gif stride.gif] [--stride 3] [--instants 8]
    walk the shipped gait (no device) and draw one exo stride as sticks, GRF arrows and ankle
    torques (body/filmstrip.py); --gif animates it.
exo-pantoe-sim predict-fig11
    what the device's own numbers predict for Fig. 11 before any run (docs/fig11.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from exo_pantoe_sim.body.errors import BodyError
from exo_pantoe_sim.body.mjcf import DEFAULT_FOOT_CASE, FOOT_CASES


def _overrides(items: list[str]) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise BodyError(f"--set expects key=value, got {item!r}")
        try:
            out[key.strip()] = float(value)
        except ValueError as exc:
            raise BodyError(f"--set {key}: expected a number, got {value!r}") from exc
    return out


def _params(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from exo_pantoe_sim.body import params

    return params.load(args.body, **_overrides(args.set))


def cmd_model(args: argparse.Namespace) -> int:
    from exo_pantoe_sim.body.mjcf import generate
    from exo_pantoe_sim.body.sim import compile_model

    p = _params(args)
    xml = generate(p, args.foot_case)
    model = compile_model(p, args.foot_case)  # refuse to write a file MuJoCo cannot load
    Path(args.out).write_text(xml)
    print(
        f"wrote {args.out} ({args.foot_case}): {model.nbody - 1} bodies, {model.nv} DOF, "
        f"{model.ngeom} geoms, {model.nu} actuators"
    )
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    import numpy as np

    from exo_pantoe_sim.body import reference, validation
    from exo_pantoe_sim.body.errors import BodyParameterError, RunEndedError
    from exo_pantoe_sim.body.sim import BodySim, walk

    p = _params(args)
    if args.gait:
        gait = reference.load(path=args.gait)
    else:
        # the gait shipped for this speed if there is one (1.1, 0.9, 1.3), else the 1.1 m/s gait
        # time-scaled (docs/wearer.md); each the foot case's (and the strength's) own where one
        # is shipped
        try:
            base = reference.load(args.speed, foot_case=args.foot_case, strength=p["strength"])
        except BodyParameterError:
            base = reference.load(1.1, foot_case=args.foot_case, strength=p["strength"])
        gait = (
            base if abs(args.speed - base.speed) < 1e-9 else reference.time_scaled(base, args.speed)
        )
    sim = BodySim(p, gait, foot_case=args.foot_case)
    try:
        trace = walk(sim, int(args.strides * gait.n * 1.1))
    except RunEndedError as exc:
        print(f"validation: {exc}")
        return 1
    again = walk(BodySim(p, gait, foot_case=args.foot_case), int(args.strides * gait.n * 1.1))
    same = all(
        np.array_equal(a, b)
        for a, b in ((trace.q, again.q), (trace.tau, again.tau), (trace.grf, again.grf))
    )
    result = validation.evaluate(trace, p, p["tick"])
    result.rows.append(validation.Row("rerun bit-identical (1 = yes)", float(same), 1.0, 1.0, "-"))
    text = (
        f"speed {gait.speed} m/s, strides 4-20, measured mean speed {result.mean_speed:.3f} m/s, "
        f"wearer joints' positive work {result.curves['joint_positive_work'][0]:.1f} J/stride"
        f"\n\n{result.table()}\n"
    )
    print(text)
    if args.report:
        Path(args.report).write_text(text)
    return 0 if result.ok else 1


def cmd_find_gait(args: argparse.Namespace) -> int:
    from exo_pantoe_sim.body.find_gait import Settings, StepSettings, find, find_stepped

    p = _params(args)
    if args.settle < 0:
        raise BodyError(f"--settle {args.settle}: must be >= 0 (strides)")
    a, b = args.toe_flat_window
    if not 0.0 <= a < b <= 1.0:
        raise BodyError(f"--toe-flat-window {a} {b}: need 0 <= A < B <= 1 (of the leg's cycle)")
    if not 0.0 <= args.ff_gain <= 1.0:
        raise BodyError(f"--ff-gain {args.ff_gain}: must be in [0, 1]")
    for name, value, low in (
        ("--generations", args.generations, 0),
        ("--workers", args.workers, 1),
        ("--popsize", 4 if args.popsize is None else args.popsize, 4),
    ):
        if value < low:
            raise BodyError(f"{name} {value}: must be >= {low}")
    if args.sigma0 is not None and not 0.0 < args.sigma0 <= 10.0:
        raise BodyError(f"--sigma0 {args.sigma0}: must be in (0, 10] (decision units)")
    if not 0.0 < args.toe_flat_max_pf <= 90.0:
        raise BodyError(f"--toe-flat-max-pf {args.toe_flat_max_pf}: must be in (0, 90] deg")
    settings = Settings(
        settle=args.settle,
        toe_flat=args.toe_flat,
        toe_flat_window=(a, b),
        toe_flat_max_pf_deg=args.toe_flat_max_pf,
        cop_bound=args.cop_bound,
        ff_gain=args.ff_gain,
    )
    if args.strides is not None:
        settings = dataclasses.replace(settings, strides=args.strides)
    if args.foot_case != DEFAULT_FOOT_CASE and not args.optimise:
        raise BodyError(
            f"--foot-case {args.foot_case}: only with --optimise (the learning search walks "
            f"{DEFAULT_FOOT_CASE})"
        )
    for flag, changed in (
        ("--start-from", args.start_from is not None),
        ("--walk-strides", args.walk_strides is not None),
        ("--speed-cutoff", args.speed_cutoff is not None),
        ("--sigma0", args.sigma0 is not None),
    ):
        if changed and not args.optimise:
            raise BodyError(f"{flag}: only with --optimise (it sets the optimisation's search)")
    if args.optimise:  # the search's settings are refused before any walk
        from exo_pantoe_sim.body.optimise_gait import Objective
        from exo_pantoe_sim.body.reference import ReferenceGait

        objective = Objective(
            walk_strides=Objective.walk_strides if args.walk_strides is None else args.walk_strides,
            foot_case=args.foot_case,
            speed_cutoff=args.speed_cutoff,
        )
        start = None
        if args.start_from is not None:
            try:
                text = Path(args.start_from).read_text()
            except OSError as exc:
                raise BodyError(f"--start-from {args.start_from}: cannot read it ({exc})") from exc
            start = ReferenceGait.from_csv(text)
    if args.base_speed is not None:
        from exo_pantoe_sim.body import reference

        if not args.optimise:
            raise BodyError("--base-speed: only with --optimise (it names the search's start)")
        # the gait this foot and strength walk at the base speed (a weak ankle's, a foot's own)
        name = reference.shipped_name(args.base_speed, args.foot_case, p["strength"])
        gait = reference.load(args.base_speed, foot_case=args.foot_case, strength=p["strength"])
        if abs(gait.speed - args.speed) > 1e-9 or gait.n != round(args.stride_time / p["tick"]):
            gait = reference.time_scaled(gait, args.speed, args.stride_time, name=name)
    elif args.stepped:
        steps = StepSettings(
            settle=args.settle if args.settle > 0 else StepSettings.settle,
            objective=args.objective,
        )
        gait = find_stepped(p, args.speed, args.stride_time, settings=settings, steps=steps)
    else:
        gait = find(p, args.speed, args.stride_time, settings=settings)
    if args.optimise:
        from exo_pantoe_sim.body.optimise_gait import Search, optimise

        search = Search(
            generations=args.generations,
            sigma0=Search.sigma0 if args.sigma0 is None else args.sigma0,
            seed=args.seed,
            popsize=args.popsize,
            workers=args.workers,
        )
        gait, res = optimise(p, gait, search=search, objective=objective, start=start)
        print(
            f"optimised: objective {res.history[0]:.4g} -> {res.value:.4g}, "
            f"{res.evaluations} evaluations"
        )
    Path(args.out).write_text(gait.to_csv())
    print(f"wrote {args.out}")
    return 0


def cmd_filmstrip(args: argparse.Namespace) -> int:
    from exo_pantoe_sim.body import reference
    from exo_pantoe_sim.body.filmstrip import StickFigure, draw_filmstrip, draw_gif, record_stride

    p = _params(args)
    gait = reference.load(1.1, args.gait)
    weight = p["body_mass"] * p["gravity"]
    figure = StickFigure(p)
    strip = record_stride(p, gait, args.stride, args.instants)
    draw_filmstrip(figure, [strip], weight, Path(args.out))
    print(f"wrote {args.out}: exo stride {args.stride}, {args.instants} instants")
    if args.gif:
        frames = draw_gif(
            figure, record_stride(p, gait, args.stride, args.gif_frames), weight, Path(args.gif)
        )
        print(f"wrote {args.gif}: {frames} frames")
    return 0


def cmd_predict_fig11(args: argparse.Namespace) -> int:
    from exo_pantoe_sim.fig11_prediction import predict, report

    print(report(predict()))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="exo-pantoe-sim",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser(
        "predict-fig11", help="the device's prediction for Fig. 11 (no run)"
    ).set_defaults(fn=cmd_predict_fig11)
    for name, fn, text in (
        ("model", cmd_model, "write the MJCF of the body"),
        ("validate", cmd_validate, "walk and print the validation table"),
        ("find-gait", cmd_find_gait, "search a reference gait"),
        ("filmstrip", cmd_filmstrip, "draw one stride of the body"),
    ):
        sp = sub.add_parser(name, help=text)
        sp.set_defaults(fn=fn)
        sp.add_argument("--body", default=None, help="body file (default: the packaged body.yaml)")
        sp.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="override a body-file value",
        )
        if name in ("model", "validate", "find-gait"):
            sp.add_argument(
                "--foot-case",
                choices=FOOT_CASES,
                default=DEFAULT_FOOT_CASE,
                help="the exo foot's mechanism (default active_toe; find-gait: with --optimise, "
                "the foot the optimisation's body walks on)",
            )
        if name == "model":
            sp.add_argument("--out", required=True, help="MJCF file to write")
        elif name == "validate":
            sp.add_argument(
                "--speed",
                type=float,
                default=1.1,
                help="m/s (its shipped gait: 1.1, 0.9, 1.3; others: the 1.1 gait time-scaled)",
            )
            sp.add_argument("--strides", type=int, default=21)
            sp.add_argument(
                "--gait",
                default=None,
                help="gait file (default: the shipped one, the foot case's own if shipped)",
            )
            sp.add_argument("--report", default=None, help="also write the table here")
        elif name == "filmstrip":
            sp.add_argument("--out", required=True, help="PNG to write")
            sp.add_argument("--gif", default=None, help="also animate the stride into this GIF")
            sp.add_argument("--gait", default=None, help="gait file (default: the shipped one)")
            sp.add_argument("--stride", type=int, default=3, help="exo stride, from 0")
            sp.add_argument("--instants", type=int, default=8, help="sticks in the PNG")
            sp.add_argument("--gif-frames", type=int, default=40, help="frames of the GIF")
        else:
            sp.add_argument("--out", required=True)
            sp.add_argument("--speed", type=float, default=1.1)
            sp.add_argument("--stride-time", type=float, default=1.149)
            sp.add_argument(
                "--strides",
                type=int,
                default=None,
                help="learning strides (0: the start only; default: the shipped gait's)",
            )
            sp.add_argument(
                "--settle",
                type=int,
                default=0,
                help="strides walked on each new gait before the one learned from (default 0; "
                "with --stepped: before its objective stride, default 2)",
            )
            sp.add_argument(
                "--toe-flat",
                action="store_true",
                help="start from the trailing foot's toe-flat terminal stance (body/chain.py)",
            )
            sp.add_argument(
                "--toe-flat-window",
                type=float,
                nargs=2,
                default=(0.25, 0.66),
                metavar=("A", "B"),
                help="of the leg's cycle, where the chain is solved (default 0.25 0.66)",
            )
            sp.add_argument(
                "--toe-flat-max-pf",
                type=float,
                default=90.0,
                help="bound on the solve's ankle plantarflexion change [deg] (default 90)",
            )
            sp.add_argument(
                "--cop-bound",
                action="store_true",
                help="the start's ankle feedforward bounded by a centre of pressure on the sole",
            )
            sp.add_argument(
                "--ff-gain",
                type=float,
                default=0.0,
                help="feedforward += gain x the mean PD feedback torque (default 0)",
            )
            sp.add_argument(
                "--objective",
                choices=("power", "axis_power", "force"),
                default="power",
                help="the stepped search's objective (find_gait.OBJECTIVES; default power)",
            )
            sp.add_argument(
                "--stepped",
                action="store_true",
                help="step size per iteration on the orbit-measured objective (find_stepped)",
            )
            sp.add_argument(
                "--optimise",
                action="store_true",
                help="correct the found gait by trajectory optimisation (optimise_gait.py)",
            )
            sp.add_argument(
                "--base-speed",
                type=float,
                default=None,
                help="with --optimise: start from the gait shipped for this speed, retimed to "
                "--speed and --stride-time (instead of a learning search)",
            )
            sp.add_argument("--generations", type=int, default=60, help="CMA-ES generations")
            sp.add_argument(
                "--sigma0",
                type=float,
                default=None,
                help="CMA-ES initial step in decision units (default 0.5; a warm start may "
                "resume near its search's last step)",
            )
            sp.add_argument(
                "--start-from",
                default=None,
                metavar="FILE",
                help="with --optimise: start CMA-ES from the decision vector of this earlier "
                "search's gait file (same base and layout; a warm start)",
            )
            sp.add_argument(
                "--walk-strides",
                type=int,
                default=None,
                help="with --optimise: strides of the objective's walk (default 9; its range "
                "and speed hinges and --speed-cutoff see all of them)",
            )
            sp.add_argument(
                "--speed-cutoff",
                type=float,
                default=None,
                metavar="RAD_S",
                help="with --optimise: a walk whose exo ankle passes this speed counts as ended "
                "there (the device's 8 rad/s limit less the bare-vs-stack gap; default none)",
            )
            sp.add_argument("--seed", type=int, default=1, help="CMA-ES seed")
            sp.add_argument("--workers", type=int, default=2, help="processes (each a walk)")
            sp.add_argument(
                "--popsize", type=int, default=None, help="CMA-ES lambda (default 4 + 3 ln n)"
            )
    args = ap.parse_args(argv)
    try:
        return int(args.fn(args))
    except BodyError as exc:
        print(f"exo-pantoe-sim: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
