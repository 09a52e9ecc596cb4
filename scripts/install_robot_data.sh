#!/usr/bin/env bash
# Install example-robot-data (real robot descriptions with meshes: the UR5 of
# ur_description, the Franka Panda, ...) from PyPI with pip, and print the
# folder that holds it:
#
#   scripts/install_robot_data.sh            install if missing, print <share>/example-robot-data
#   scripts/install_robot_data.sh --print    print the folder only (exit 1 if not installed)
#
# The package installs under the Python's site-packages in
# cmeel.prefix/share/example-robot-data; its package.xml names the ROS package
# `example_robot_descriptions`, so with the parent `share` folder on
# ROS_PACKAGE_PATH, package://example_robot_descriptions/... resolves.
# Nothing of it is copied into this repository.
#
# PYTHON picks the interpreter (default: python3 on PATH).
set -euo pipefail

python="${PYTHON:-python3}"
version="6.0.0"

find_share() {
  "$python" - <<'PY' 2>/dev/null
import os, sys, sysconfig
for base in {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}:
    d = os.path.join(base, "cmeel.prefix", "share", "example-robot-data")
    if os.path.isfile(os.path.join(d, "package.xml")):
        print(d)
        sys.exit(0)
sys.exit(1)
PY
}

if [ "${1:-}" = "--print" ]; then
  find_share
  exit $?
fi

if ! dir="$(find_share)"; then
  echo "install_robot_data.sh: pip install example-robot-data==$version" >&2
  "$python" -m pip install --quiet --disable-pip-version-check "example-robot-data==$version" >&2
  dir="$(find_share)" || { echo "install_robot_data.sh: installed, but cmeel.prefix/share/example-robot-data not found" >&2; exit 1; }
fi
echo "$dir"
