#!/usr/bin/env bash
# Idempotent setup: a CPython 3.11 venv with the pinned dependencies, then the CMake-export
# rewrite of ENVIRONMENT.md trap 1. A hash of the requirement files is stamped into the venv, so a
# second run installs nothing.
set -eo pipefail
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv"
stamp="$venv/.exo_pantoe_stamp"
want=$(cat "$root/requirements.txt" "$root/constraints.txt" "$root/tools/bootstrap.sh" "$root/tools/fix_cmake_exports.py" | sha256sum | cut -d' ' -f1)

if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  exit 0
fi
py=$(command -v python3.11 || true)
if [ -z "$py" ]; then
  echo "bootstrap: python3.11 is required (the ROS 2 Jazzy wheels are cp311 only)" >&2
  exit 1
fi
if [ ! -x "$venv/bin/python" ]; then
  echo "bootstrap: creating $venv with $py"
  "$py" -m venv "$venv"
fi
echo "bootstrap: installing pinned dependencies (about a minute on a cold cache)"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  -r "$root/requirements.txt" -c "$root/constraints.txt" 2>&1 \
  | { grep -v "is ignored: it is neither a file nor a directory" || true; }
"$venv/bin/python" "$root/tools/fix_cmake_exports.py" "$venv"
echo "$want" > "$stamp"
echo "bootstrap: done"
