"""Offline inputs for the detector: a CSV of samples or a recorded bag. Pure (no rclpy).

CSV: a header with `time_s` plus any of CSV_COLUMNS (SI units; empty cell = NaN). Bag: a
rosbag2 directory or .mcap with /exo/foot_sensors and /exo/ankle/sea_state (/exo/toe/sea_state
optional), decoded with rosbags from the schemas the recorder embeds, and paired by tick
exactly as the node pairs them live.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..common import topics
from .detector import DetectedEvent, DetectorInput
from .errors import OfflineInputError
from .events import Event
from .pairing import TickPairer

CSV_COLUMNS = {
    "heel_n": "heel",
    "forefoot_n": "forefoot",
    "toe_n": "toe",
    "vertical_load_n": "vertical_load",
    "ankle_angle_rad": "ankle_angle",
    "toe_angle_rad": "toe_angle",
}
OPTIONAL_COLUMNS = ("tick",)


def read_csv(path: Path) -> tuple[list[DetectorInput], list[str]]:
    """Samples and the data columns present; errors name the line and column."""
    try:
        fh = path.open(newline="")
    except OSError as exc:
        raise OfflineInputError(f"{path}: cannot open ({exc.strerror})") from exc
    with fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise OfflineInputError(f"{path}: empty file (expected a header with time_s)") from None
        if "time_s" not in header:
            raise OfflineInputError(f"{path}: no time_s column (header: {','.join(header)})")
        allowed = {"time_s", *CSV_COLUMNS, *OPTIONAL_COLUMNS}
        for h in header:
            if h not in allowed:
                raise OfflineInputError(
                    f"{path}: unknown column {h!r}; allowed: time_s, {', '.join(CSV_COLUMNS)}, tick"
                )
        if len(set(header)) != len(header):
            raise OfflineInputError(f"{path}: a column appears twice in the header")
        samples = []
        for line_no, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise OfflineInputError(
                    f"{path}:{line_no}: {len(row)} cells, the header has {len(header)}"
                )
            values: dict[str, Any] = {}
            tick = line_no - 2
            for name, raw_cell in zip(header, row, strict=True):
                cell = raw_cell.strip()
                try:
                    x = float(cell) if cell else math.nan
                except ValueError:
                    raise OfflineInputError(
                        f"{path}:{line_no}: column {name}: {cell!r} is not a number"
                    ) from None
                if name == "time_s":
                    values["time"] = x
                elif name == "tick":
                    if not x.is_integer() or x < 0:
                        raise OfflineInputError(
                            f"{path}:{line_no}: column tick: {cell!r} is not a tick (integer >= 0)"
                        )
                    tick = int(x)
                else:
                    values[CSV_COLUMNS[name]] = x
            samples.append(DetectorInput(tick=tick, **values))
    return samples, [h for h in header if h in CSV_COLUMNS]


def guess_sensor_set(columns: list[str]) -> str:
    """fsr3 when heel and forefoot forces are given, else load_cell with load + ankle angle."""
    if "heel_n" in columns and "forefoot_n" in columns:
        return "fsr3"
    if "vertical_load_n" in columns and "ankle_angle_rad" in columns:
        return "load_cell"
    raise OfflineInputError(
        "the CSV needs heel_n and forefoot_n (sensor set fsr3) or vertical_load_n and "
        f"ankle_angle_rad (sensor set load_cell); it has: {', '.join(columns) or 'none'}"
    )


def _stamp(msg: Any) -> float:
    return float(msg.header.stamp.sec) + 1e-9 * float(msg.header.stamp.nanosec)


def foot_forces(msg: Any) -> tuple[float, float, float, float]:
    """(heel, forefoot, toe, vertical_load) of a FootSensors message [N]."""
    return (
        float(msg.heel_force),
        float(msg.forefoot_force),
        float(msg.toe_force),
        float(msg.vertical_load),
    )


def read_bag(path: Path, use_toe: bool = False) -> Iterator[DetectorInput]:
    """Paired samples of a bag, in recorded order."""
    from rosbags.highlevel import AnyReader
    from rosbags.highlevel.anyreader import AnyReaderError

    if not path.exists():
        raise OfflineInputError(f"{path}: no such file or directory")
    streams = ("foot", "ankle", "toe") if use_toe else ("foot", "ankle")
    pairer = TickPairer(streams)
    try:
        with AnyReader([path]) as reader:
            joints = {topics.SEA_STATE[j]: j for j in streams if j != "foot"}
            wanted = {topics.FOOT_SENSORS: "foot", **joints}
            conns = [c for c in reader.connections if c.topic in wanted]
            present = {c.topic for c in conns}
            missing = [t for t in wanted if t not in present]
            if missing:
                raise OfflineInputError(
                    f"{path}: topic {missing[0]} is not in the bag "
                    f"(it has: {', '.join(sorted({c.topic for c in reader.connections}))})"
                )
            for conn, _t, raw in reader.messages(connections=conns):
                msg: Any = reader.deserialize(raw, conn.msgtype)
                stream = wanted[conn.topic]
                if stream == "foot":
                    out = pairer.foot(int(msg.tick), _stamp(msg), foot_forces(msg))
                else:
                    out = pairer.joint(stream, int(msg.tick), float(msg.joint_angle))
                if out is not None:
                    yield out
    except AnyReaderError as exc:
        raise OfflineInputError(_unreadable(path, exc)) from exc


def read_truth_events(path: Path) -> list[tuple[Event, float]]:
    """The simulator's true events in a bag, (event, time [s]) in order: each at its
    `event_time` (a late-confirmed mid-stance keeps its own, earlier time); a bag recorded
    before that field existed gives the tick's stamp."""
    from rosbags.highlevel import AnyReader
    from rosbags.highlevel.anyreader import AnyReaderError

    if not path.exists():
        raise OfflineInputError(f"{path}: no such file or directory")
    out: list[tuple[Event, float]] = []
    try:
        with AnyReader([path]) as reader:
            conns = [c for c in reader.connections if c.topic == topics.GROUND_TRUTH]
            if not conns:
                raise OfflineInputError(
                    f"{path}: topic {topics.GROUND_TRUTH} is not in the bag (only a simulated run "
                    "records the true events)"
                )
            for conn, _t, raw in reader.messages(connections=conns):
                msg: Any = reader.deserialize(raw, conn.msgtype)
                if not msg.event:
                    continue
                t = float(getattr(msg, "event_time", math.nan))
                out.append((Event(int(msg.event)), t if math.isfinite(t) else _stamp(msg)))
    except AnyReaderError as exc:
        raise OfflineInputError(_unreadable(path, exc)) from exc
    return out


def _unreadable(path: Path, exc: Exception) -> str:
    """Why rosbags cannot read the bag, in the words exo-pantoe-energy and exo-pantoe-bag use
    (a truncated MCAP file: run `exo-pantoe-bag repair`), from the project's own reader."""
    from exo_pantoe_control.recording.errors import BagError
    from exo_pantoe_control.recording.reader import Bag

    try:
        with Bag(path):
            pass
    except BagError as why:
        return str(why)
    return f"{path}: not a readable bag ({exc})"


def write_events(path: Path | None, events: list[DetectedEvent], detail: bool = False) -> str:
    """CSV `time_s,event,stride` (+ detected_time_s,fallback with detail); returns the text."""
    lines = ["time_s,event,stride" + (",detected_time_s,fallback" if detail else "")]
    for e in events:
        row = f"{e.time:.6f},{e.event.name},{e.stride}"
        if detail:
            row += f",{e.detected_time:.6f},{e.fallback}"
        lines.append(row)
    text = "\n".join(lines) + "\n"
    if path is not None:
        try:
            path.write_text(text)
        except OSError as exc:
            raise OfflineInputError(f"{path}: cannot write ({exc.strerror})") from exc
    return text
