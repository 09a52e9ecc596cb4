#!/usr/bin/env bash
# The project's test command (the README's, and what CI runs):
#
#   scripts/test.sh
#
# 1. installs what the tests need on a fresh Debian 12 machine: Debian's ROS 1
#    packages and a font for the plots (apt-get, as root or through sudo),
#    and example-robot-data, the UR5's meshes (pip);
# 2. runs every Rust test (dynamics against Pinocchio fixtures, identities,
#    the lab's claims, the runner), which need no ROS;
# 3. builds the ROS nodes, runs every rostest in tests/ros/ and a 60 s soak
#    of the realtime pair (scripts/soak.sh: no non-finite value, both nodes
#    up to the end).
#
# TSC_SKIP_ROS=1 skips step 3 (and the ROS part of step 1).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

echo "=== installing system packages"
if [ "${TSC_SKIP_ROS:-0}" != 1 ]; then
  scripts/install_ros_deps.sh
fi
if ! dpkg-query -W -f='${db:Status-Status}\n' fonts-dejavu-core 2>/dev/null | grep -qx installed; then
  sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq || true
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends fonts-dejavu-core || \
    echo "test.sh: fonts-dejavu-core not installed; plots will have no text" >&2
fi

# example-robot-data (pip): the Panda tests read its URDF; tests/ur5_meshes.rs
# and tests/ros/meshes.test, ur_description's UR5 meshes.
export EXAMPLE_ROBOT_DATA="$(scripts/install_robot_data.sh)"

echo "=== cargo test (release)"
cargo test --release --locked

if [ "${TSC_SKIP_ROS:-0}" = 1 ]; then
  echo "test.sh: TSC_SKIP_ROS=1, ROS tests skipped"
  exit 0
fi

echo "=== building the ROS nodes"
scripts/build_ros.sh --locked

echo "=== rostest"
scripts/run_rostests.sh

echo "=== soak, 60 s"
DURATION="${TSC_SOAK_DURATION:-60}" scripts/soak.sh
