"""Full ROS 2 message definitions (`ros2msg` schema text) for a type name, as rosbag2 embeds them.

rosbag2's MCAP plugin stores, per channel, the type's own `.msg` text followed by each
dependency as `"=" * 80 + "\\nMSG: pkg/Type\\n" + text`. Tools that know nothing of this
project (rosbags, mcap_ros2, Foxglove, PlotJuggler) rebuild the types from that text alone.
The `.msg` files are read from the installed share directories (ament index), so the schema is
exactly what the running stack was built from. Pure: no rclpy.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

from .errors import SchemaError

SEPARATOR = "=" * 80 + "\n"

# The primitive types of the ROS 2 .msg language (rosidl), which have no definition of their own.
PRIMITIVES = frozenset(
    {
        "bool",
        "byte",
        "char",
        "float32",
        "float64",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "string",
        "wstring",
    }
)
_ARRAY_SUFFIX = re.compile(r"\[[^\]]*\]$")
_BOUND = re.compile(r"<=\d+$")


def normalise_type(type_name: str) -> tuple[str, str]:
    """`pkg/msg/Type` or `pkg/Type` -> (pkg, Type); raise SchemaError otherwise."""
    parts = type_name.strip().split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise SchemaError(f"type name {type_name!r}: expected 'pkg/msg/Type' or 'pkg/Type'")


def _default_share(pkg: str) -> Path:
    from ament_index_python.packages import (
        PackageNotFoundError,
        get_package_share_directory,
    )

    try:
        return Path(get_package_share_directory(pkg))
    except PackageNotFoundError:
        raise SchemaError(
            f"package {pkg!r} is not in the ament index (AMENT_PREFIX_PATH); "
            "source install/setup.sh"
        ) from None


ShareLookup = Callable[[str], Path]


def msg_path(type_name: str, share: ShareLookup = _default_share) -> Path:
    pkg, name = normalise_type(type_name)
    path = share(pkg) / "msg" / f"{name}.msg"
    if not path.is_file():
        raise SchemaError(f"type {pkg}/msg/{name}: no definition at {path}")
    return path


def field_types(text: str, pkg: str) -> list[str]:
    """Non-primitive field types (as `pkg/Type`) referenced by one .msg text, in order."""
    out: list[str] = []
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        tokens = line.split()
        if len(tokens) < 2 or "=" in tokens[1] or "=" in tokens[0]:
            continue  # a constant (`uint8 X=1`) or not a field
        base = _BOUND.sub("", _ARRAY_SUFFIX.sub("", tokens[0]))
        if base in PRIMITIVES:
            continue
        if "/" in base:
            dep_pkg, dep_name = normalise_type(base)
        elif base == "Header":  # ROS 1 shorthand, still accepted by rosidl
            dep_pkg, dep_name = "std_msgs", "Header"
        else:
            dep_pkg, dep_name = pkg, base
        out.append(f"{dep_pkg}/{dep_name}")
    return out


def message_definition(type_name: str, share: ShareLookup = _default_share) -> str:
    """The full `ros2msg` schema text of `type_name`, dependencies included (rosbag2 layout)."""
    return _cached_definition(type_name, share)


@lru_cache(maxsize=256)
def _cached_definition(type_name: str, share: ShareLookup) -> str:
    pkg, name = normalise_type(type_name)
    root = msg_path(type_name, share).read_text()
    parts = [root.rstrip("\n") + "\n"]
    seen = {f"{pkg}/{name}"}
    queue = field_types(root, pkg)
    while queue:  # breadth-first, each dependency once, as rosbag2 does
        dep = queue.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        text = msg_path(dep, share).read_text()
        parts.append(f"{SEPARATOR}MSG: {dep}\n{text.rstrip(chr(10))}\n")
        queue.extend(field_types(text, normalise_type(dep)[0]))
    return "".join(parts)


def type_hash(type_name: str, share: ShareLookup = _default_share) -> str:
    """The RIHS01 type hash from the generated type description (`msg/X.json`), or ''."""
    pkg, name = normalise_type(type_name)
    path = share(pkg) / "msg" / f"{name}.json"
    if not path.is_file():
        return ""
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise SchemaError(f"type {pkg}/msg/{name}: unreadable description {path}: {exc}") from exc
    for entry in doc.get("type_hashes", []):
        if entry.get("type_name") == f"{pkg}/msg/{name}":
            return str(entry.get("hash_string", ""))
    return ""


def first_fields(text: str) -> list[tuple[str, str]]:
    """(type, name) of the root message's fields, in order (constants and comments skipped)."""
    root = text.split(SEPARATOR, 1)[0]
    out: list[tuple[str, str]] = []
    for raw in root.splitlines():
        line = raw.split("#", 1)[0].strip()
        tokens = line.split()
        if len(tokens) < 2 or "=" in tokens[1] or "=" in tokens[0]:
            continue
        out.append((tokens[0], tokens[1]))
    return out
