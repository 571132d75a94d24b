"""Message -> YAML text, field selection and parameter dumps (pure)."""

from __future__ import annotations

import array
import math
from typing import Any, ClassVar

import pytest
import yaml

from exo_pantoe_control.ctl_cmds.errors import BadValueError
from exo_pantoe_control.ctl_cmds.msgyaml import (
    flatten,
    nest,
    params_from_yaml,
    params_yaml,
    select,
    to_plain,
    to_yaml,
)


class _Fake:
    """A stand-in for a rosidl message: fields in declaration order."""

    _fields: ClassVar[dict[str, str]] = {}

    def __init__(self, **kw: Any) -> None:
        for k, v in kw.items():
            setattr(self, k, v)

    @classmethod
    def get_fields_and_field_types(cls) -> dict[str, str]:
        return dict(cls._fields)


class Stamp(_Fake):
    _fields: ClassVar[dict[str, str]] = {"sec": "int32", "nanosec": "uint32"}


class Header(_Fake):
    _fields: ClassVar[dict[str, str]] = {"stamp": "builtin_interfaces/Time", "frame_id": "string"}


class Sample(_Fake):
    _fields: ClassVar[dict[str, str]] = {
        "header": "std_msgs/Header",
        "seq": "uint64",
        "position": "sequence<double>",
        "torque": "double",
        "names": "sequence<string>",
    }


def _sample() -> Sample:
    return Sample(
        header=Header(stamp=Stamp(sec=3, nanosec=500), frame_id="ankle"),
        seq=7,
        position=array.array("d", [0.1, -0.2]),
        torque=math.nan,
        names=[],
    )


def test_to_plain_keeps_field_order_and_converts_arrays() -> None:
    plain = to_plain(_sample())
    assert list(plain) == ["header", "seq", "position", "torque", "names"]
    assert plain["header"] == {"stamp": {"sec": 3, "nanosec": 500}, "frame_id": "ankle"}
    assert plain["position"] == [0.1, -0.2]
    assert isinstance(plain["position"], list)


def test_to_yaml_reads_back() -> None:
    text = to_yaml(to_plain(_sample()))
    assert text.splitlines()[0] == "header:"
    assert "  frame_id: ankle" in text.splitlines()
    assert "torque: .nan" in text.splitlines()
    assert "names: []" in text.splitlines()
    back = yaml.safe_load(text)
    assert back["position"] == [0.1, -0.2]
    assert math.isnan(back["torque"])
    assert not text.endswith("\n")


def test_to_yaml_scalar() -> None:
    assert to_yaml(0.1) == "0.1"
    assert to_yaml(7) == "7"
    assert to_yaml("ankle") == "ankle"


def test_real_message_class() -> None:
    from sensor_msgs.msg import JointState

    msg = JointState(name=["ankle", "toe"], position=[0.1, 0.2])
    msg.header.stamp.sec = 4
    plain = to_plain(msg)
    assert plain["name"] == ["ankle", "toe"]
    assert plain["position"] == [0.1, 0.2]
    assert select(plain, "header.stamp.sec") == 4
    assert yaml.safe_load(to_yaml(plain))["velocity"] == []


def test_single_byte_field_is_a_number() -> None:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    msg = DiagnosticArray(status=[DiagnosticStatus(level=DiagnosticStatus.ERROR, name="loop")])
    plain = to_plain(msg)
    assert plain["status"][0]["level"] == 2
    assert "- level: 2" in to_yaml(plain).splitlines()


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ("seq", 7),
        ("header.stamp.sec", 3),
        ("header.frame_id", "ankle"),
        ("position[1]", -0.2),
        ("position.0", 0.1),
        ("header", {"stamp": {"sec": 3, "nanosec": 500}, "frame_id": "ankle"}),
    ],
)
def test_select(path: str, expected: object) -> None:
    assert select(to_plain(_sample()), path) == expected


@pytest.mark.parametrize(
    ("path", "match"),
    [
        ("sq", r"no field 'sq' in Sample \(fields: header, seq"),
        ("header.stamp.s", r"no field 's' in header.stamp \(fields: sec, nanosec\)"),
        ("position[2]", r"position is a list of 2; index '2' is not in 0..1"),
        ("seq.x", "seq is a int"),
        ("", "empty"),
    ],
)
def test_select_errors_name_the_field(path: str, match: str) -> None:
    with pytest.raises(BadValueError, match=match):
        select(to_plain(_sample()), path, "Sample")


def test_select_stop_at_lists_checks_names_only() -> None:
    empty = to_plain(Sample(header=None, seq=0, position=[], torque=0.0, names=[]))
    assert select(empty, "position[3]", stop_at_lists=True) is None
    with pytest.raises(BadValueError, match="no field"):
        select(empty, "posiiton[0]", stop_at_lists=True)


def test_nest() -> None:
    assert nest({"a.b": 1, "a.c": 2, "d": 3}) == {"a": {"b": 1, "c": 2}, "d": 3}
    # "x" and "x.y" together cannot nest: the dotted one stays flat.
    assert nest({"x": 1, "x.y": 2}) == {"x": 1, "x.y": 2}


def test_params_yaml_is_a_params_file() -> None:
    text = params_yaml(
        "/ankle_controller",
        {"clock": "lockstep", "gains.k": 2.5, "j": (1, 2), "pose": array.array("d", [0.5])},
    )
    doc = yaml.safe_load(text)
    assert doc == {
        "ankle_controller": {
            "ros__parameters": {
                "clock": "lockstep",
                "gains": {"k": 2.5},
                "j": [1, 2],
                "pose": [0.5],
            }
        }
    }


def test_flatten_inverts_nest() -> None:
    flat = {"a.b": 1, "a.c": [1.0], "d": "x"}
    assert flatten(nest(flat)) == flat


def test_params_from_yaml_round_trips_a_dump() -> None:
    text = params_yaml("/recorder", {"clock": "lockstep", "sim.seed": 3})
    assert params_from_yaml(text, "/recorder") == {"clock": "lockstep", "sim.seed": 3}


def test_params_from_yaml_wildcard_then_node() -> None:
    text = """
/**:
  ros__parameters: {clock: lockstep, use_sim_time: true}
hardware_node:
  ros__parameters: {clock: realtime, rate_hz: 500.0}
"""
    assert params_from_yaml(text, "hardware_node") == {
        "clock": "realtime",
        "use_sim_time": True,
        "rate_hz": 500.0,
    }
    assert params_from_yaml(text, "recorder") == {"clock": "lockstep", "use_sim_time": True}


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("recorder: {ros__parameters: {a: 1}}", r"f.yaml: no entry for node toe_controller"),
        ("- 1", "expected `<node>: {ros__parameters: ...}`"),
        ("toe_controller: {a: 1}", "toe_controller: expected a ros__parameters mapping"),
        ("toe_controller: [", "not valid YAML"),
    ],
)
def test_params_from_yaml_errors(text: str, match: str) -> None:
    with pytest.raises(BadValueError, match=match):
        params_from_yaml(text, "toe_controller", "f.yaml")
