"""Rewrite the wheel builder's paths in the venv's CMake exports (ENVIRONMENT.md trap 1).

The ROS 2 Jazzy wheels' `share/*/cmake/*.cmake` files name the builder's Python include dir and
its numpy include dir; CMake then refuses the imported targets. We point them at this venv's own
directories. Idempotent: a second run finds nothing to change.
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

import numpy

BUILDER_INCLUDE = "/opt/python/cp311-cp311/include/python3.11"
BUILDER_PURELIB = "/opt/python/cp311-cp311/lib/python3.11/site-packages"


def main(venv: Path) -> int:
    include = sysconfig.get_path("include")
    purelib = sysconfig.get_path("purelib")
    if not Path(numpy.get_include()).is_dir():
        print(
            f"fix_cmake_exports: numpy include dir missing: {numpy.get_include()}", file=sys.stderr
        )
        return 1
    changed = 0
    for path in (venv / "share").glob("*/cmake/*.cmake"):
        text = path.read_text()
        new = text.replace(BUILDER_INCLUDE, include).replace(BUILDER_PURELIB, purelib)
        if new != text:
            path.write_text(new)
            changed += 1
    print(f"fix_cmake_exports: rewrote {changed} CMake export file(s) under {venv / 'share'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else sys.prefix)))
