"""`exo-pantoe-detect`: run the gait-phase detector offline over a CSV or a recorded bag.

    exo-pantoe-detect samples.csv --body-mass 75 -o events.csv
    exo-pantoe-detect bags/run1 --params params/gait_phase_detector.yaml
    exo-pantoe-detect bags/run1 --score

Writes `time_s,event,stride` (events HS, FF, MS, HO, TO; time = the attributed time); with
--detail also the time each event was recognised and the fallback rule, if any. The same core
and the same tick pairing as the node, so the events equal those of a live or lockstep run
over the same samples. --score (a simulated run's bag) compares the events with the bag's
true ones (/exo/sim/ground_truth, gait_phase/scoring.py): per event the true count, missed and
false detections, and the timing error of the attributed and of the recognition time.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from pathlib import Path

from .detector import DetectedEvent, DetectorInput, GaitPhaseDetector
from .errors import GaitPhaseError
from .events import Event
from .offline import guess_sensor_set, read_bag, read_csv, read_truth_events, write_events
from .params import DetectorParams, detector_values, load_yaml
from .scoring import EventScore, score


def detect(
    samples: Iterable[DetectorInput], params: DetectorParams
) -> tuple[list[DetectedEvent], GaitPhaseDetector]:
    """Every event the detector finds in `samples` (the node's core loop, without ROS)."""
    det = GaitPhaseDetector(params)
    events: list[DetectedEvent] = []
    for s in samples:
        events.extend(det.update(s).events)
    return events, det


def format_scores(scores: dict[Event, EventScore]) -> str:
    """The scores as a table: per event true count, missed, false, |error| median and p95 of
    the attributed time and of the recognition time [ms]."""
    lines = [
        "event | true | missed | false | stamp median ms | stamp p95 ms | "
        "detect median ms | detect p95 ms"
    ]
    for ev, sc in scores.items():
        s = sc.summary()
        lines.append(
            f"{ev.name:>5} | {sc.truth:4d} | {sc.missed:6d} | {sc.false:5d} | "
            f"{1e3 * s['stamp_median']:15.1f} | {1e3 * s['stamp_p95']:12.1f} | "
            f"{1e3 * s['detect_median']:16.1f} | {1e3 * s['detect_p95']:13.1f}"
        )
    return "\n".join(lines)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="exo-pantoe-detect", description=__doc__.split("\n")[0])
    ap.add_argument("input", type=Path, help="a .csv of samples, a rosbag2 directory or a .mcap")
    ap.add_argument("-o", "--output", type=Path, help="events CSV (default: stdout)")
    ap.add_argument("--body-mass", type=float, metavar="KG", help="wearer's body mass [kg]")
    ap.add_argument("--sensor-set", choices=("fsr3", "load_cell"), help="default: from the input")
    ap.add_argument("--params", metavar="YAML", help="a gait_phase_detector params file")
    ap.add_argument("--toe", action="store_true", help="bag: also pair /exo/toe/sea_state")
    ap.add_argument("--detail", action="store_true", help="add detected_time_s and fallback")
    ap.add_argument(
        "--score", action="store_true", help="bag: score the events against its ground truth"
    )
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        values = detector_values(load_yaml(args.params)) if args.params else {}
        is_csv = args.input.suffix.lower() == ".csv"
        if args.score and is_csv:
            raise GaitPhaseError("--score needs a bag (its /exo/sim/ground_truth), not a CSV")
        samples: Iterable[DetectorInput]
        if is_csv:
            samples, columns = read_csv(args.input)
            values.setdefault("sensor_set", guess_sensor_set(columns))
        else:
            samples = read_bag(args.input, use_toe=args.toe)
        if args.body_mass is not None:
            values["body_mass"] = args.body_mass
        if args.sensor_set is not None:
            values["sensor_set"] = args.sensor_set
        params = DetectorParams.from_mapping(values)
        events, det = detect(samples, params)
        text = write_events(args.output, events, detail=args.detail)
        scores = ""
        if args.score:
            scores = format_scores(score(events, read_truth_events(args.input)))
    except (GaitPhaseError, ValueError) as exc:
        print(f"exo-pantoe-detect: error: {exc}", file=sys.stderr)
        return 2
    if args.output is None:
        sys.stdout.write(text)
    if scores:
        print(scores)
    c = det.counts
    summary = ", ".join(f"{k} {v}" for k, v in c.events.items())
    print(
        f"exo-pantoe-detect: {c.samples} samples, sensor set {params.sensor_set}, "
        f"body mass {params.body_mass:g} kg: {summary}; faults {c.faults or 'none'}; "
        f"fallbacks {c.fallbacks or 'none'}; final phase {det.phase.name}"
        + (f" ({det.reason})" if det.reason else ""),
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
