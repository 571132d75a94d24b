"""Recorder parameters: the shipped file is valid; bad values are refused by name."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from exo_pantoe_control.common.errors import ParameterError
from exo_pantoe_control.common.params import validate
from exo_pantoe_control.recording.params import SPECS, RecorderParams, parse_provenance, wanted

SHIPPED = Path(__file__).resolve().parents[2] / "src/exo_pantoe_control/params/recorder.yaml"
DEFAULTS = {s.name: s.default for s in SPECS}


def test_shipped_params_are_valid_and_known() -> None:
    values = yaml.safe_load(SHIPPED.read_text())["recorder"]["ros__parameters"]
    assert set(values) <= set(DEFAULTS)
    assert validate(SPECS, values) == []
    p = RecorderParams.from_mapping({**DEFAULTS, **values}, now=0.0)
    assert p.bag_dir == Path("bags/exo_pantoe_19700101_000000")
    assert p.compression == "lz4" and p.log_time == "header"


@pytest.mark.parametrize(
    ("name", "value", "match"),
    [
        ("compression", "gzip", "compression"),
        ("chunk_size", 10, r"chunk_size: 10 is outside the allowed range \[1024"),
        ("bag_name", "a/b", "bag_name"),
        ("topics", ["exo"], "topics"),
        ("provenance", "[1, 2]", "provenance: expected a mapping"),
        ("provenance", "{a: [", "provenance: not valid YAML"),
        ("log_time", "wall", "log_time"),
    ],
)
def test_bad_values_name_the_field(name: str, value: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        RecorderParams.from_mapping({**DEFAULTS, name: value})


def test_topic_prefixes() -> None:
    prefixes = ("/exo", "/joint_states")
    assert wanted("/exo/ankle/sea_state", prefixes)
    assert wanted("/joint_states", prefixes)
    assert not wanted("/exoskeleton", prefixes)
    assert not wanted("/joint_states_raw", prefixes)
    assert wanted("/anything", ("/",))
    assert parse_provenance("") == {}
    assert parse_provenance('{"seed": 3}') == {"seed": 3}
