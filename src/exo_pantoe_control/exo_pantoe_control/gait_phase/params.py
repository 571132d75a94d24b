"""Detector parameters: one spec list drives the dataclass, the node's declarations and the YAML.

Forces are given as fractions of body weight (BW = body_mass * g) so one file fits wearers of
any mass; durations that depend on cadence are fractions of the running stride time, each with
an absolute floor so the very first strides (no history yet) are still guarded.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from ..common.params import ParamSpec, validate
from .errors import DetectorParameterError

G = 9.80665  # standard gravity [m/s^2]
SENSOR_SETS: tuple[str, ...] = ("fsr3", "load_cell")

SPECS: tuple[ParamSpec, ...] = (
    ParamSpec("body_mass", 75.0, "wearer's body mass [kg]", 20.0, 250.0),
    ParamSpec(
        "sensor_set",
        "fsr3",
        "fsr3: heel/forefoot/toe FSRs (+ankle angle); load_cell: total vertical load + ankle angle",
        choices=SENSOR_SETS,
    ),
    ParamSpec("contact_on_bw", 0.05, "foot load that starts contact (HS) [BW]", 0.005, 0.5),
    ParamSpec(
        "contact_off_bw", 0.01, "foot load below which the foot is off (TO) [BW]", 0.002, 0.5
    ),
    ParamSpec("heel_on_bw", 0.05, "heel load that counts as heel loaded [BW]", 0.005, 0.5),
    ParamSpec("heel_off_bw", 0.02, "heel load below which the heel is off (HO) [BW]", 0.002, 0.5),
    ParamSpec("forefoot_on_bw", 0.05, "forefoot load that marks foot flat (FF) [BW]", 0.005, 0.8),
    ParamSpec("forefoot_off_bw", 0.025, "forefoot hysteresis release level [BW]", 0.002, 0.8),
    ParamSpec(
        "valley_margin_bw", 0.03, "rise above the load valley that confirms MS [BW]", 0.002, 0.5
    ),
    ParamSpec(
        "load_filter_hz",
        25.0,
        "low-pass cut-off of the load used for the MS valley [Hz]",
        1.0,
        500.0,
    ),
    ParamSpec(
        "angle_filter_hz", 15.0, "low-pass cut-off of the ankle angle and its rate [Hz]", 1.0, 500.0
    ),
    ParamSpec(
        "ff_angle_margin",
        0.01,
        "load cell: drop from the loading-response plantarflexion peak that confirms FF [rad]",
        0.0005,
        0.2,
    ),
    ParamSpec(
        "ho_rise_fraction",
        0.5,
        "no heel signal: HO once the load regained this share of its drop from the loading"
        " peak to the MS valley",
        0.05,
        1.0,
    ),
    ParamSpec(
        "fallback_ms_percent",
        30.0,
        "no valley found: MS at this point of the stride (S1 normative ~30 %) [%]",
        5.0,
        60.0,
    ),
    ParamSpec(
        "fallback_ho_percent",
        39.0,
        "no heel signal and no valley: HO at this point of the stride (S1 ~39 %) [%]",
        5.0,
        60.0,
    ),
    ParamSpec(
        "extrapolate_onset",
        True,
        "attribute HS and FF to the load onset extrapolated below the threshold",
        choices=(True, False),
    ),
    ParamSpec(
        "confirm_time",
        0.002,
        "time a threshold crossing must persist before it counts [s]",
        0.0,
        0.05,
    ),
    ParamSpec(
        "min_phase_fraction", 0.03, "minimum time in each stance phase [stride fraction]", 0.0, 0.2
    ),
    ParamSpec(
        "min_phase_time",
        0.015,
        "absolute floor of the minimum time in a stance phase [s]",
        0.0,
        0.5,
    ),
    ParamSpec(
        "min_swing_fraction", 0.15, "minimum swing time before a new HS [stride fraction]", 0.0, 0.5
    ),
    ParamSpec("min_swing_time", 0.08, "absolute floor of the minimum swing time [s]", 0.0, 1.0),
    ParamSpec(
        "initial_stride_time",
        1.1,
        "stride time assumed before any stride is measured [s]",
        0.3,
        5.0,
    ),
    ParamSpec("stride_average_count", 3, "strides in the running stride-time average", 1, 50),
    ParamSpec(
        "min_stride_time",
        0.3,
        "shorter HS-to-HS intervals are not used for the average [s]",
        0.05,
        5.0,
    ),
    ParamSpec(
        "max_stride_time",
        4.0,
        "longer HS-to-HS intervals are not used for the average [s]",
        0.5,
        30.0,
    ),
    ParamSpec(
        "stall_strides",
        3.0,
        "no event for this many average strides -> UNKNOWN [strides]",
        1.0,
        100.0,
    ),
    ParamSpec("stall_min_time", 3.0, "absolute floor of the stall timeout [s]", 0.5, 600.0),
    ParamSpec(
        "stuck_time",
        0.5,
        "a loaded force or the angle unchanged this long -> stuck [s]",
        0.01,
        60.0,
    ),
    ParamSpec(
        "stuck_tolerance", 0.0, "change smaller than this counts as no change [N or rad]", 0.0, 10.0
    ),
    ParamSpec("max_load_bw", 4.0, "readings above this are out of range [BW]", 1.0, 20.0),
    ParamSpec("min_load_bw", -0.3, "readings below this are out of range [BW]", -5.0, 0.0),
)


@dataclass(frozen=True)
class DetectorParams:
    body_mass: float = 75.0
    sensor_set: str = "fsr3"
    contact_on_bw: float = 0.05
    contact_off_bw: float = 0.01
    heel_on_bw: float = 0.05
    heel_off_bw: float = 0.02
    forefoot_on_bw: float = 0.05
    forefoot_off_bw: float = 0.025
    valley_margin_bw: float = 0.03
    load_filter_hz: float = 25.0
    angle_filter_hz: float = 15.0
    ff_angle_margin: float = 0.01
    ho_rise_fraction: float = 0.5
    fallback_ms_percent: float = 30.0
    fallback_ho_percent: float = 39.0
    extrapolate_onset: bool = True
    confirm_time: float = 0.002
    min_phase_fraction: float = 0.03
    min_phase_time: float = 0.015
    min_swing_fraction: float = 0.15
    min_swing_time: float = 0.08
    initial_stride_time: float = 1.1
    stride_average_count: int = 3
    min_stride_time: float = 0.3
    max_stride_time: float = 4.0
    stall_strides: float = 3.0
    stall_min_time: float = 3.0
    stuck_time: float = 0.5
    stuck_tolerance: float = 0.0
    max_load_bw: float = 4.0
    min_load_bw: float = -0.3

    def __post_init__(self) -> None:
        errors = check(self.as_dict())
        if errors:
            raise DetectorParameterError("; ".join(errors))

    @property
    def body_weight(self) -> float:
        """[N]"""
        return self.body_mass * G

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> DetectorParams:
        """Validated parameters; unknown names and bad values raise DetectorParameterError."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise DetectorParameterError(
                f"{unknown[0]}: unknown detector parameter (known: {', '.join(sorted(known))})"
            )
        errors = validate(SPECS, values)
        if errors:
            raise DetectorParameterError("; ".join(errors))
        coerced: dict[str, Any] = {
            k: float(v) if isinstance(v, int) and isinstance(getattr(cls, k), float) else v
            for k, v in values.items()
        }
        return cls(**coerced)


def check(values: Mapping[str, Any]) -> list[str]:
    """Range errors plus the cross-field rules (hysteresis must open downwards)."""
    errors = validate(SPECS, values)
    if errors:
        return errors
    pairs = (
        ("contact_off_bw", "contact_on_bw"),
        ("heel_off_bw", "heel_on_bw"),
        ("forefoot_off_bw", "forefoot_on_bw"),
        ("min_stride_time", "max_stride_time"),
        ("fallback_ms_percent", "fallback_ho_percent"),
    )
    for lo, hi in pairs:
        if lo in values and hi in values and values[lo] >= values[hi]:
            errors.append(f"{lo}: {values[lo]!r} must be below {hi} ({values[hi]!r})")
    return errors


NODE_NAME = "gait_phase_detector"


def detector_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """The detector's own entries of a mapping that also holds node parameters."""
    names = {s.name for s in SPECS}
    return {k: v for k, v in values.items() if k in names}


def load_yaml(path: str) -> dict[str, Any]:
    """`ros__parameters` of the gait_phase_detector entry of a params YAML file."""
    import yaml

    try:
        with open(path) as fh:
            doc = yaml.safe_load(fh) or {}
    except OSError as exc:
        raise DetectorParameterError(f"{path}: cannot read ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise DetectorParameterError(f"{path}: not valid YAML ({exc})") from exc
    entry = doc.get(NODE_NAME, doc.get(f"/{NODE_NAME}")) if isinstance(doc, dict) else None
    if not isinstance(entry, dict) or not isinstance(entry.get("ros__parameters"), dict):
        raise DetectorParameterError(f"{path}: no {NODE_NAME}: ros__parameters: mapping")
    return dict(entry["ros__parameters"])
