"""Messages -> YAML-like text, field selection, parameter dumps; pure (no rclpy).

Works on any rosidl-generated message (duck-typed through `get_fields_and_field_types()`),
so it is tested with stand-in classes and with real message classes alike.
"""

from __future__ import annotations

import array
import math
import re
from collections.abc import Mapping
from typing import Any

import yaml

from .errors import BadValueError

_INDEX = re.compile(r"\[(\d+)\]")


def to_plain(obj: Any) -> Any:
    """A message as nested dicts (field order kept), lists and python scalars."""
    fields = getattr(obj, "get_fields_and_field_types", None)
    if callable(fields):
        return {name: _field(getattr(obj, name), kind) for name, kind in fields().items()}
    if isinstance(obj, bytes | bytearray):
        return list(obj)
    if isinstance(obj, array.array | list | tuple):
        return [to_plain(v) for v in obj]
    tolist = getattr(obj, "tolist", None)  # numpy arrays (fixed-size fields) and numpy scalars
    if callable(tolist):
        return to_plain(tolist())
    return obj


def _field(value: Any, kind: str) -> Any:
    # A single `byte` field (e.g. DiagnosticStatus.level) is a 1-byte `bytes` in python: a number.
    if kind in ("octet", "byte") and isinstance(value, bytes) and len(value) == 1:
        return value[0]
    return to_plain(value)


def select(plain: Any, path: str, type_name: str = "message", stop_at_lists: bool = False) -> Any:
    """The value at `path` ("header.stamp.sec", "position[0]" or "position.0").

    `stop_at_lists` checks only the field names up to the first list (used on an empty,
    default-built message before any real one arrives); it then returns None.
    """
    parts = [p for p in _INDEX.sub(r".\1", path).split(".") if p]
    if not parts:
        raise BadValueError(f"--field {path!r}: empty field path")
    current = plain
    walked: list[str] = []
    for part in parts:
        if isinstance(current, Mapping):
            if part not in current:
                where = ".".join(walked) or type_name
                choices = ", ".join(current) or "none"
                raise BadValueError(
                    f"--field {path!r}: no field {part!r} in {where} (fields: {choices})"
                )
            current = current[part]
        elif isinstance(current, list):
            if stop_at_lists:
                return None
            if not part.isdigit() or int(part) >= len(current):
                where = ".".join(walked)
                raise BadValueError(
                    f"--field {path!r}: {where} is a list of {len(current)}; "
                    f"index {part!r} is not in 0..{len(current) - 1}"
                )
            current = current[int(part)]
        else:
            where = ".".join(walked)
            raise BadValueError(f"--field {path!r}: {where} is a {type(current).__name__}")
        walked.append(part)
    return current


class _Dumper(yaml.SafeDumper):
    """Block style, field order kept, floats printed the way python prints them."""


def _represent_float(dumper: yaml.SafeDumper, value: float) -> yaml.ScalarNode:
    if math.isnan(value):
        text = ".nan"
    elif math.isinf(value):
        text = ".inf" if value > 0 else "-.inf"
    else:
        text = repr(value)
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(float, _represent_float)


def to_yaml(plain: Any) -> str:
    """YAML text of a plain value (as `ros2 topic echo` prints a message), no trailing newline."""
    text = yaml.dump(
        plain, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=10**9
    ).rstrip("\n")
    return text.removesuffix("\n...").removesuffix("...").rstrip("\n")


def nest(flat: Mapping[str, Any]) -> dict[str, Any]:
    """{"a.b": 1, "a.c": 2, "d": 3} -> {"a": {"b": 1, "c": 2}, "d": 3} (as parameter files nest)."""
    out: dict[str, Any] = {}
    for name in sorted(flat):
        *heads, leaf = name.split(".")
        level = out
        for head in heads:
            nxt = level.setdefault(head, {})
            if not isinstance(nxt, dict):
                # "a" and "a.b" both exist: keep the dotted name flat.
                level = {}
                break
            level = nxt
        else:
            level[leaf] = flat[name]
            continue
        out[name] = flat[name]
    return out


def params_yaml(node: str, values: Mapping[str, Any]) -> str:
    """A `--params-file` document: `<node>: {ros__parameters: {...}}`."""
    plain = {k: to_plain(v) for k, v in values.items()}  # tuples, array.array -> lists
    return to_yaml({node.lstrip("/"): {"ros__parameters": nest(plain)}})


def flatten(nested: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """The inverse of `nest`: {"a": {"b": 1}} -> {"a.b": 1}."""
    out: dict[str, Any] = {}
    for key, value in nested.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def params_from_yaml(text: str, node: str, source: str = "params file") -> dict[str, Any]:
    """The flat parameters a `--params-file` document gives `node` (`/**` entries included)."""
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise BadValueError(f"{source}: not valid YAML: {exc}") from exc
    if not isinstance(doc, Mapping):
        raise BadValueError(f"{source}: expected `<node>: {{ros__parameters: ...}}` at the top")
    base = node.lstrip("/")
    keys = [k for k in ("/**", base, "/" + base) if k in doc]
    if not keys:
        found = ", ".join(str(k) for k in doc) or "none"
        raise BadValueError(f"{source}: no entry for node {base} (entries: {found})")
    out: dict[str, Any] = {}
    for key in keys:  # node-specific entries override /** ones
        entry = doc[key]
        if not isinstance(entry, Mapping) or not isinstance(entry.get("ros__parameters"), Mapping):
            raise BadValueError(f"{source}: {key}: expected a ros__parameters mapping")
        out.update(flatten(entry["ros__parameters"]))
    return out
