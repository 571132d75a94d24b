"""rosbag2 `metadata.yaml` (version 9, storage `mcap`): build, write atomically, read back.

The recorder writes it at start (zero counts, so the directory is recognisably a bag from the
first second) and rewrites it on close with true counts; `exo-pantoe-bag repair` rewrites it
from a scan. Provenance (scenario, parameters, seed, clock, git commit) goes into `custom_data`,
which rosbag2 defines as a string -> string map: non-string values are stored as JSON.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .errors import NotABagError

METADATA_FILE = "metadata.yaml"
VERSION = 9

# What the recorder subscribes with, in rosbag2 v9's list form (what `ros2 bag` writes).
RECORDER_QOS_DICT: dict[str, Any] = {
    "history": "keep_last",
    "depth": 2000,
    "reliability": "reliable",
    "durability": "volatile",
    "deadline": {"sec": 9223372036, "nsec": 854775807},
    "lifespan": {"sec": 9223372036, "nsec": 854775807},
    "liveliness": "automatic",
    "liveliness_lease_duration": {"sec": 9223372036, "nsec": 854775807},
    "avoid_ros_namespace_conventions": False,
}


@dataclass
class TopicInfo:
    name: str
    type: str
    count: int = 0
    type_hash: str = ""
    qos: list[dict[str, Any]] = field(default_factory=lambda: [dict(RECORDER_QOS_DICT)])


def custom_data(provenance: Mapping[str, Any]) -> dict[str, str]:
    """Provenance as rosbag2 custom_data: every value a string (JSON for non-strings)."""
    return {
        str(k): v if isinstance(v, str) else json.dumps(v, sort_keys=True)
        for k, v in provenance.items()
    }


def build(
    storage_file: str,
    topics: list[TopicInfo],
    start_ns: int,
    end_ns: int,
    provenance: Mapping[str, Any],
) -> dict[str, Any]:
    count = sum(t.count for t in topics)
    duration = max(0, end_ns - start_ns) if count else 0
    start = start_ns if count else 0
    return {
        "rosbag2_bagfile_information": {
            "version": VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": t.qos,
                        "type_description_hash": t.type_hash,
                    },
                    "message_count": t.count,
                }
                for t in topics
            ],
            # MCAP chunk compression is internal to the storage file: rosbag2 reports none here.
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [storage_file],
            "files": [
                {
                    "path": storage_file,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": count,
                }
            ],
            "custom_data": custom_data(provenance) or None,
            "ros_distro": "jazzy",
        }
    }


class _NoAliasDumper(yaml.SafeDumper):
    """Repeated mappings written out in full: rosbag2's yaml-cpp reader expects no anchors."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def dump_yaml(doc: Any) -> str:
    return yaml.dump(doc, Dumper=_NoAliasDumper, default_flow_style=False, sort_keys=False)


def write_yaml_atomic(path: Path, doc: Mapping[str, Any]) -> None:
    """Write then rename, so a reader (or a crash) never sees half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(dump_yaml(dict(doc)))
    os.replace(tmp, path)


def write(bag_dir: Path, doc: Mapping[str, Any]) -> None:
    write_yaml_atomic(bag_dir / METADATA_FILE, doc)


def read(bag_dir: Path) -> dict[str, Any]:
    """The `rosbag2_bagfile_information` mapping; NotABagError naming what is missing."""
    path = bag_dir / METADATA_FILE
    if not path.is_file():
        raise NotABagError(f"{bag_dir}: not a rosbag2 directory (no {METADATA_FILE})")
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise NotABagError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(doc, dict) or "rosbag2_bagfile_information" not in doc:
        raise NotABagError(f"{path}: no 'rosbag2_bagfile_information' mapping")
    info = doc["rosbag2_bagfile_information"]
    if not isinstance(info, dict):
        raise NotABagError(f"{path}: 'rosbag2_bagfile_information' is not a mapping")
    return info


def provenance(info: Mapping[str, Any]) -> dict[str, Any]:
    """custom_data decoded back (JSON values parsed where they parse)."""
    out: dict[str, Any] = {}
    for k, v in (info.get("custom_data") or {}).items():
        try:
            out[k] = json.loads(v) if isinstance(v, str) and v[:1] in "[{0123456789-tfn" else v
        except json.JSONDecodeError:
            out[k] = v
    return out
