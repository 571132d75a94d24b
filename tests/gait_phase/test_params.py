"""Detector parameters: one spec list, validated with errors naming field and range."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import pytest

from exo_pantoe_control.gait_phase.errors import DetectorParameterError
from exo_pantoe_control.gait_phase.params import (
    SPECS,
    DetectorParams,
    detector_values,
    load_yaml,
)

YAML = (
    Path(__file__).resolve().parents[2] / "src/exo_pantoe_control/params/gait_phase_detector.yaml"
)


def test_specs_and_dataclass_agree():
    specs = {s.name: s.default for s in SPECS}
    defaults = DetectorParams().as_dict()
    assert set(specs) == {f.name for f in fields(DetectorParams)}
    assert specs == defaults


def test_shipped_yaml_holds_every_parameter_at_its_default():
    values = load_yaml(str(YAML))
    det = detector_values(values)
    assert set(det) == {s.name for s in SPECS}
    assert DetectorParams.from_mapping(det) == DetectorParams()
    assert values["heartbeat_ticks"] * 2 < values["phase_stale_ticks"]


@pytest.mark.parametrize(
    ("values", "needle"),
    [
        ({"body_mass": 5.0}, "body_mass: 5.0 is outside the allowed range [20, 250]"),
        ({"sensor_set": "fsr2"}, "sensor_set: 'fsr2' is not one of"),
        ({"contact_on_bw": "high"}, "contact_on_bw: expected float"),
        ({"heel_off_bw": 0.06}, "heel_off_bw: 0.06 must be below heel_on_bw"),
        ({"stuck_time": float("nan")}, "stuck_time: must be finite"),
        ({"stride_average_count": 0}, "stride_average_count: 0 is outside the allowed range"),
        ({"wobble": 1.0}, "wobble: unknown detector parameter"),
    ],
)
def test_bad_values_name_the_field_and_range(values, needle):
    with pytest.raises(DetectorParameterError, match=None) as err:
        DetectorParams.from_mapping(values)
    assert needle in str(err.value)


def test_int_accepted_for_float_fields():
    p = DetectorParams.from_mapping({"body_mass": 80, "sensor_set": "load_cell"})
    assert p.body_mass == 80.0
    assert isinstance(p.body_mass, float)
    assert p.body_weight == pytest.approx(80 * 9.80665)


def test_yaml_without_node_entry_is_refused(tmp_path):
    f = tmp_path / "x.yaml"
    f.write_text("other_node:\n  ros__parameters: {a: 1}\n")
    with pytest.raises(DetectorParameterError, match="gait_phase_detector"):
        load_yaml(str(f))
