"""`exo-pantoe-detect`: run the gait-phase detector offline over a CSV or a recorded bag.

    exo-pantoe-detect samples.csv --body-mass 75 -o events.csv
    exo-pantoe-detect bags/run1 --params params/gait_phase_detector.yaml

Writes `time_s,event,stride` (events HS, FF, MS, HO, TO; time = the attributed time); with
--detail also the time each event was recognised and the fallback rule, if any. The same core
and the same tick pairing as the node, so the events equal those of a live or lockstep run
over the same samples.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from pathlib import Path

from .detector import DetectedEvent, DetectorInput, GaitPhaseDetector
from .errors import GaitPhaseError
from .offline import guess_sensor_set, read_bag, read_csv, write_events
from .params import DetectorParams, detector_values, load_yaml


def detect(
    samples: Iterable[DetectorInput], params: DetectorParams
) -> tuple[list[DetectedEvent], GaitPhaseDetector]:
    """Every event the detector finds in `samples` (the node's core loop, without ROS)."""
    det = GaitPhaseDetector(params)
    events: list[DetectedEvent] = []
    for s in samples:
        events.extend(det.update(s).events)
    return events, det


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="exo-pantoe-detect", description=__doc__.split("\n")[0])
    ap.add_argument("input", type=Path, help="a .csv of samples, a rosbag2 directory or a .mcap")
    ap.add_argument("-o", "--output", type=Path, help="events CSV (default: stdout)")
    ap.add_argument("--body-mass", type=float, metavar="KG", help="wearer's body mass [kg]")
    ap.add_argument("--sensor-set", choices=("fsr3", "load_cell"), help="default: from the input")
    ap.add_argument("--params", metavar="YAML", help="a gait_phase_detector params file")
    ap.add_argument("--toe", action="store_true", help="bag: also pair /exo/toe/sea_state")
    ap.add_argument("--detail", action="store_true", help="add detected_time_s and fallback")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        values = detector_values(load_yaml(args.params)) if args.params else {}
        is_csv = args.input.suffix.lower() == ".csv"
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
    except (GaitPhaseError, ValueError) as exc:
        print(f"exo-pantoe-detect: error: {exc}", file=sys.stderr)
        return 2
    if args.output is None:
        sys.stdout.write(text)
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
