#!/usr/bin/env bash
# Install the Debian 12 packages the ROS side of task_space_control needs:
# roslaunch/rostest/rospy, the message definitions rosrust_msg builds from,
# robot_state_publisher, and the command-line tools the tests use.
#
#   scripts/install_ros_deps.sh          core (build the nodes, launch, rostest)
#   scripts/install_ros_deps.sh --rviz   core + RViz, joint_state_publisher_gui and
#                                        the headless display and screenshot tools
#                                        scripts/rviz_screenshot.sh uses
#
# Idempotent: when every package is already installed it does nothing;
# otherwise it runs apt-get update, then apt-get install. Runs apt-get through
# sudo when not root.
set -euo pipefail

core=(
  python3-roslaunch python3-rosmaster python3-rostest python3-rosunit
  python3-rospy python3-rosparam python3-rostopic python3-rosnode
  ros-std-msgs ros-geometry-msgs ros-sensor-msgs ros-visualization-msgs
  ros-rosgraph-msgs
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs
  python3-visualization-msgs
  ros-robot-state-publisher
  # panda.launch: the locked fingers added for the display (panda_launch.test)
  joint-state-publisher
  # `rostopic hz /tf` and tf message introspection
  ros-tf2-msgs python3-tf2-msgs
  # dynamic_reconfigure: the messages the nodes' servers are built from, and
  # the reference client (dynparam, dynamic_reconfigure.client) the tests use
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  # `dynparam list` (it finds the servers through rosservice)
  python3-rosservice
)
rviz_extras=(
  rviz joint-state-publisher-gui
  # headless display, screenshots, software OpenGL, a font for RViz's labels
  xvfb x11-apps imagemagick libgl1-mesa-dri fonts-dejavu-core
)

usage() {
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
}

packages=("${core[@]}")
for arg in "$@"; do
  case "$arg" in
    --rviz) packages+=("${rviz_extras[@]}") ;;
    -h|--help) usage; exit 0 ;;
    *) echo "install_ros_deps.sh: unknown option $arg" >&2; usage >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${db:Status-Status}\n' "$p" 2>/dev/null | grep -qx installed; then
    missing+=("$p")
  fi
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install_ros_deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo=()
if [ "$(id -u)" -ne 0 ]; then
  sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
echo "install_ros_deps.sh: installing ${missing[*]}"
"${sudo[@]}" apt-get update
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${missing[@]}"
