"""The body file: load, validate every number against its range, derive the segments.

The YAML (data/body.yaml) holds `{value, unit, source}` per key in groups; the ranges are the
ParamSpec list below (common/params.py, the stack's one validation path). Unknown keys, missing
keys, an entry without a source and out-of-range values are refused with a message naming the
key and its allowed range. Derived quantities (segment masses, lengths, inertias, contact
layout) are pure functions of the validated values.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from exo_pantoe_control.common.errors import ParameterError
from exo_pantoe_control.common.params import ParamSpec, check_all
from exo_pantoe_sim.body.errors import BodyParameterError


def _f(name: str, default: float, lo: float, hi: float, text: str) -> ParamSpec:
    return ParamSpec(name, default, text, min=lo, max=hi)


FRACTION = (0.0, 1.0)
SPECS: tuple[ParamSpec, ...] = (
    _f("body_mass", 75.0, 30.0, 200.0, "body mass [kg]"),
    _f("height", 1.74, 1.2, 2.2, "body height [m]"),
    _f("gravity", 9.81, 9.7, 9.9, "gravity [m/s^2]"),
    *(
        _f(f"{seg}_{kind}", 0.5, lo, hi, f"{seg} {kind}")
        for seg in ("hat", "thigh", "shank")
        for kind, (lo, hi) in (
            ("mass_fraction", (0.01, 0.8)),
            ("length_fraction", (0.1, 0.4)),
            ("com_fraction", (0.2, 0.8)),
            ("gyration_fraction", (0.1, 0.6)),
        )
    ),
    _f("foot_mass_fraction", 0.0145, 0.005, 0.03, "foot mass / body mass"),
    _f("foot_com_fraction", 0.5, 0.2, 0.8, "foot COM along ankle -> toe joint"),
    _f("foot_gyration_fraction", 0.475, 0.1, 0.8, "foot radius of gyration / ankle-toe length"),
    _f("toe_mass_fraction_of_foot", 0.1, 0.02, 0.3, "toe mass / foot mass"),
    _f("pelvis_tilt_offset_deg", 9.0, -20.0, 20.0, "S1 pelvis frame ahead of the HAT axis [deg]"),
    _f("foot_length", 0.265, 0.18, 0.32, "heel end to toe tip [m]"),
    _f("toe_length", 0.079, 0.03, 0.12, "toe joint to toe tip [m]"),
    _f("ankle_from_heel", 0.068, 0.02, 0.12, "ankle joint from the heel end [m]"),
    _f("ankle_height", 0.083, 0.04, 0.12, "ankle joint above the sole [m]"),
    _f("device_mass", 1.2, 0.0, 5.0, "device mass without battery [kg]"),
    _f("battery_mass", 0.5, 0.0, 3.0, "battery mass [kg]"),
    _f("device_shank_share", 0.6, *FRACTION, "share of the device mass on the shank"),
    _f("device_shank_com_from_knee", 0.75, *FRACTION, "device COM on the shank from the knee"),
    _f("device_shank_forward", -0.05, -0.1, 0.1, "device COM ahead of the shank axis [m]"),
    _f("battery_com_from_knee", 0.25, *FRACTION, "battery COM on the shank from the knee"),
    _f("device_foot_com_from_heel", 0.1, 0.0, 0.3, "foot-plate device COM from the heel [m]"),
    _f("device_foot_height", 0.03, 0.0, 0.1, "foot-plate device COM above the sole [m]"),
    _f("contact_spacing", 0.025, 0.005, 0.025, "largest gap between sole contact points [m]"),
    _f("contact_radius", 0.005, 0.001, 0.02, "contact sphere radius [m]"),
    _f("friction", 1.0, 0.2, 2.0, "foot-ground friction coefficient"),
    _f("contact_timeconst", 0.012, 0.002, 0.05, "contact solref time constant [s]"),
    _f("contact_dampratio", 1.0, 0.2, 2.0, "contact solref damping ratio"),
    _f("heel_region_end", 0.07, 0.02, 0.12, "heel sensor region end from the heel [m]"),
    _f("forefoot_region_start", 0.12, 0.05, 0.2, "forefoot sensor region start [m]"),
    _f("hip_min_deg", -30.0, -60.0, 0.0, "hip extension limit [deg]"),
    _f("hip_max_deg", 100.0, 30.0, 140.0, "hip flexion limit [deg]"),
    _f("knee_min_deg", 0.0, -10.0, 10.0, "knee extension limit [deg]"),
    _f("knee_max_deg", 120.0, 70.0, 160.0, "knee flexion limit [deg]"),
    _f("exo_ankle_min_deg", -16.0, -40.0, 0.0, "exo ankle dorsiflexion limit [deg]"),
    _f("exo_ankle_max_deg", 27.0, 10.0, 60.0, "exo ankle plantarflexion limit [deg]"),
    _f("ankle_min_deg", -30.0, -60.0, 0.0, "ankle dorsiflexion limit [deg]"),
    _f("ankle_max_deg", 40.0, 10.0, 60.0, "ankle plantarflexion limit [deg]"),
    _f("exo_toe_min_deg", 0.0, -30.0, 0.0, "exo toe plantarflexion limit [deg]"),
    _f("exo_toe_max_deg", 90.0, 20.0, 90.0, "exo toe dorsiflexion limit [deg]"),
    _f("toe_min_deg", -20.0, -40.0, 0.0, "toe plantarflexion limit [deg]"),
    _f("toe_max_deg", 60.0, 20.0, 90.0, "toe dorsiflexion limit [deg]"),
    _f("armature", 0.002, 0.0, 0.05, "added joint inertia [kg m^2]"),
    _f("strength", 1.0, 0.0, 1.5, "exo-side ankle torque capacity x this (injured ankle)"),
    *(
        _f(f"{j}_{kind}", 1.0, lo, hi, f"{j} {kind}")
        for j in ("hip", "knee", "ankle", "toe")
        for kind, (lo, hi) in (
            ("max_torque", (1.0, 500.0)),
            ("stiffness", (0.0, 5000.0)),
            ("damping", (0.0, 200.0)),
        )
    ),
    _f("trunk_balance_stiffness", 0.0, 0.0, 5000.0, "stance-hip trunk balance [N m/rad]"),
    _f("trunk_balance_damping", 0.0, 0.0, 500.0, "stance-hip trunk balance [N m s/rad]"),
    *(
        _f(f"guide_{axis}_{kind}", 1.0, 0.0, hi, f"pelvis guide {axis} {kind}")
        for axis, his in (("x", (1e5, 1e4)), ("z", (1e5, 1e4)), ("pitch", (1e4, 1e3)))
        for kind, hi in zip(("stiffness", "damping"), his, strict=True)
    ),
    _f("tick", 0.001, 1e-4, 0.005, "control tick [s]"),
    ParamSpec("substeps", 1, "MuJoCo steps per tick", min=1, max=20),
)
SPEC_BY_NAME = {s.name: s for s in SPECS}
DEFAULT_FILE = "body.yaml"


@dataclass(frozen=True)
class Entry:
    value: float
    unit: str
    source: str


class BodyParams(Mapping[str, float]):
    """Validated body-file values by key (`p["hip_stiffness"]`), with their unit and source."""

    def __init__(self, entries: Mapping[str, Entry]) -> None:
        missing = sorted(set(SPEC_BY_NAME) - set(entries))
        if missing:
            raise BodyParameterError(f"body file: missing key(s) {missing}")
        unknown = sorted(set(entries) - set(SPEC_BY_NAME))
        if unknown:
            raise BodyParameterError(
                f"body file: unknown key(s) {unknown}; allowed: {sorted(SPEC_BY_NAME)}"
            )
        values: dict[str, Any] = {}
        for name, e in entries.items():
            if not e.source.strip():
                raise BodyParameterError(f"{name}: every number needs a source")
            spec = SPEC_BY_NAME[name]
            values[name] = int(e.value) if isinstance(spec.default, int) else e.value
            if isinstance(spec.default, int) and e.value != int(e.value):
                raise BodyParameterError(f"{name}: expected an integer, got {e.value!r}")
        try:
            check_all(SPECS, values)
        except ParameterError as exc:
            raise BodyParameterError(str(exc)) from exc
        self._entries = dict(entries)
        self._values = values
        self._check_geometry()

    def __getitem__(self, key: str) -> float:
        return self._values[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def entry(self, key: str) -> Entry:
        return self._entries[key]

    def with_values(self, **changes: float) -> BodyParams:
        """A validated copy with some values changed (source marked as an override)."""
        entries = dict(self._entries)
        for k, v in changes.items():
            if k not in entries:
                raise BodyParameterError(f"unknown body key {k!r}; allowed: {sorted(entries)}")
            entries[k] = Entry(float(v), entries[k].unit, "override")
        return BodyParams(entries)

    def _check_geometry(self) -> None:
        if self["toe_length"] >= self["foot_length"] - self["ankle_from_heel"]:
            raise BodyParameterError(
                "toe_length must be shorter than the ankle-to-toe-tip distance "
                f"({self['foot_length'] - self['ankle_from_heel']:.3f} m), got {self['toe_length']}"
            )
        if not self["heel_region_end"] < self["forefoot_region_start"] < self.toe_joint_from_heel:
            raise BodyParameterError(
                "need heel_region_end < forefoot_region_start < toe joint "
                f"({self.toe_joint_from_heel:.3f} m from the heel)"
            )

    # ---- derived geometry and inertia --------------------------------------------------
    @property
    def toe_joint_from_heel(self) -> float:
        return self["foot_length"] - self["toe_length"]

    def segment_length(self, seg: str) -> float:
        return self[f"{seg}_length_fraction"] * self["height"]

    def segment_mass(self, seg: str) -> float:
        """[kg] hat, thigh, shank, rearfoot, toe (wearer only, no device)."""
        m = self["body_mass"]
        if seg in ("hat", "thigh", "shank"):
            return self[f"{seg}_mass_fraction"] * m
        foot = self["foot_mass_fraction"] * m
        toe = self["toe_mass_fraction_of_foot"] * foot
        return toe if seg == "toe" else foot - toe

    @property
    def foot_axis_length(self) -> float:
        """Winter's foot length (malleolus -> MT head) as Table I's ankle -> toe joint line."""
        return math.hypot(self.toe_joint_from_heel - self["ankle_from_heel"], self["ankle_height"])

    def segment_inertia(self, seg: str) -> float:
        """Sagittal moment of inertia about the segment COM [kg m^2]."""
        if seg in ("hat", "thigh", "shank"):
            rg = self[f"{seg}_gyration_fraction"] * self.segment_length(seg)
            return self.segment_mass(seg) * rg**2
        foot_mass = self["foot_mass_fraction"] * self["body_mass"]
        if seg == "rearfoot":
            # Winter's whole-foot inertia, scaled by the rearfoot's share of the mass
            rg = self["foot_gyration_fraction"] * self.foot_axis_length
            return foot_mass * rg**2 * (self.segment_mass("rearfoot") / foot_mass)
        return self.segment_mass("toe") * self["toe_length"] ** 2 / 12.0  # uniform rod

    def contact_points(self, part: str) -> list[float]:
        """Contact-point positions [m from the heel end] on the rearfoot or the toe.

        Evenly spaced, heel end to toe joint (rearfoot) and just past the toe joint to the toe
        tip (toe), each gap <= contact_spacing.
        """
        gap = self["contact_spacing"]
        tj = self.toe_joint_from_heel
        if part == "rearfoot":
            n = math.ceil(tj / gap - 1e-9)
            return [tj * i / n for i in range(n + 1)]
        n = math.ceil(self["toe_length"] / gap - 1e-9)
        return [tj + self["toe_length"] * i / n for i in range(1, n + 1)]

    @property
    def total_mass(self) -> float:
        return self["body_mass"] + self["device_mass"] + self["battery_mass"]


def _entries_from_yaml(doc: Any, origin: str) -> dict[str, Entry]:
    if not isinstance(doc, dict):
        raise BodyParameterError(f"{origin}: expected a mapping of groups")
    out: dict[str, Entry] = {}
    for group, items in doc.items():
        if not isinstance(items, dict):
            raise BodyParameterError(f"{origin}: group {group!r} must be a mapping")
        for key, raw in items.items():
            if not (isinstance(raw, dict) and {"value", "unit", "source"} <= set(raw)):
                raise BodyParameterError(f"{key}: expected {{value, unit, source}}, got {raw!r}")
            value = raw["value"]
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise BodyParameterError(f"{key}: expected a number, got {value!r}")
            if key in out:
                raise BodyParameterError(f"{key}: given twice")
            out[key] = Entry(float(value), str(raw["unit"]), str(raw["source"] or ""))
    return out


def load(path: str | Path | None = None, **overrides: float) -> BodyParams:
    """The body file at `path` (default: the packaged data/body.yaml), with overrides."""
    if path is None:
        text = resources.files("exo_pantoe_sim.body").joinpath("data", DEFAULT_FILE).read_text()
        origin = DEFAULT_FILE
    else:
        text = Path(path).read_text()
        origin = str(path)
    params = BodyParams(_entries_from_yaml(yaml.safe_load(text), origin))
    return params.with_values(**overrides) if overrides else params
