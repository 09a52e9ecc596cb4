#!/usr/bin/env bash
# Install the Debian 12 packages of the dependencies package.xml names:
# the message definitions rosrust_msg builds from, roslaunch, rostest,
# robot_state_publisher, dynamic_reconfigure and the rest.
#
#   scripts/install_ros_deps.sh          core (build the nodes, launch, rostest)
#   scripts/install_ros_deps.sh --rviz   core + RViz, joint_state_publisher_gui and
#                                        the headless display and screenshot tools
#                                        scripts/rviz_screenshot.sh uses
#   scripts/install_ros_deps.sh --check  only check that package.xml and the
#                                        table below agree
#
# Every dependency in package.xml has a row in the table below, and every
# row is a dependency of package.xml: the script stops with an error naming
# the one that has no match. Idempotent: when every package is already
# installed it does nothing; otherwise it runs apt-get update, then apt-get
# install. Runs apt-get through sudo when not root.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# package.xml's name -> the Debian 12 packages that provide it (the message
# definitions for the build and the Python modules for rospy; "" for one
# that does not come from Debian).
declare -A debian=(
  # catkin_make (a catkin workspace; CMakeLists.txt runs cargo); catkin
  # pulls cmake, and its top-level CMakeLists.txt enables C and C++, so
  # cmake needs the compilers; make runs the build
  [catkin]="catkin g++ make"
  [std_msgs]="ros-std-msgs python3-std-msgs"
  [geometry_msgs]="ros-geometry-msgs python3-geometry-msgs"
  [sensor_msgs]="ros-sensor-msgs python3-sensor-msgs"
  [visualization_msgs]="ros-visualization-msgs python3-visualization-msgs"
  [rosgraph_msgs]="ros-rosgraph-msgs python3-rosgraph-msgs"
  # the .msg/.srv files (Debian ships them in this -dev package) and the
  # Python client with dynparam
  [dynamic_reconfigure]="libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure"
  # /diagnostics: the .msg files and the Python module for rospy
  [diagnostic_msgs]="ros-diagnostic-msgs python3-diagnostic-msgs"
  [roslaunch]="python3-roslaunch"
  [rosbash]="rosbash"
  [robot_state_publisher]="ros-robot-state-publisher"
  [joint_state_publisher]="joint-state-publisher"
  [rospy]="python3-rospy"
  [roslib]="python3-roslib"
  [tf2_msgs]="ros-tf2-msgs python3-tf2-msgs"
  [rviz]="rviz"
  [joint_state_publisher_gui]="joint-state-publisher-gui"
  [python_qt_binding]="python3-python-qt-binding"
  # pip: scripts/install_robot_data.sh
  [example_robot_descriptions]=""
  [rostest]="python3-rostest"
  [rosunit]="python3-rosunit"
  [rosgraph]="python3-rosgraph"
  [rosmaster]="python3-rosmaster"
  [rosservice]="python3-rosservice"
  # rostopic echo, rosparam get, rosnode: what the rostests run as a user
  [rostopic]="python3-rostopic"
  [rosparam]="python3-rosparam"
  [rosnode]="python3-rosnode"
  # the rosdiagnostic Python module (Debian ships no command for it:
  # scripts/rosdiagnostic runs it) and the dateutil it imports
  [rosdiagnostic]="rosdiagnostic python3-dateutil"
  [python3-rospkg]="python3-rospkg"
  [python3-yaml]="python3-yaml"
)
# The dependencies installed only with --rviz (RViz and the GUI sliders).
rviz_deps=(rviz joint_state_publisher_gui python_qt_binding)
# Not dependencies of the package: the headless display, screenshots,
# software OpenGL and a font for RViz's labels (scripts/rviz_screenshot.sh).
rviz_tools=(xvfb x11-apps imagemagick libgl1-mesa-dri fonts-dejavu-core)

usage() {
  sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'
}

rviz=0
check_only=0
for arg in "$@"; do
  case "$arg" in
    --rviz) rviz=1 ;;
    --check) check_only=1 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "install_ros_deps.sh: unknown option $arg" >&2; usage >&2; exit 2 ;;
  esac
done

# The dependencies package.xml names (<depend>, <build_depend>,
# <exec_depend>, <test_depend>, ...), one per line. Parsed as XML, as
# roslaunch and rospack parse it: a malformed package.xml stops here.
deps="$(python3 - "$repo/package.xml" <<'PY'
import sys
import xml.etree.ElementTree as ET
try:
    root = ET.parse(sys.argv[1]).getroot()
except ET.ParseError as e:
    sys.exit(f"install_ros_deps.sh: {sys.argv[1]} is not well-formed XML: {e}")
for name in sorted({d.text.strip() for d in root if d.tag.endswith("depend") and d.text}):
    print(name)
PY
)"
if [ -z "$deps" ]; then
  echo "install_ros_deps.sh: no dependency found in $repo/package.xml" >&2
  exit 1
fi
bad=0
while IFS= read -r dep; do
  if [ -z "${debian[$dep]+set}" ]; then
    echo "install_ros_deps.sh: package.xml depends on $dep, which has no row in this script's table" >&2
    bad=1
  fi
done <<< "$deps"
for dep in "${!debian[@]}"; do
  if ! grep -qx -- "$dep" <<< "$deps"; then
    echo "install_ros_deps.sh: the table has a row for $dep, which package.xml does not depend on" >&2
    bad=1
  fi
done
[ "$bad" = 0 ] || exit 1
if [ "$check_only" = 1 ]; then
  echo "install_ros_deps.sh: package.xml's $(wc -l <<< "$deps") dependencies and the table agree"
  exit 0
fi

packages=()
while IFS= read -r dep; do
  if [ "$rviz" = 0 ] && [[ " ${rviz_deps[*]} " == *" $dep "* ]]; then
    continue
  fi
  # shellcheck disable=SC2206 # a row is a space-separated list
  packages+=(${debian[$dep]})
done <<< "$deps"
if [ "$rviz" = 1 ]; then
  packages+=("${rviz_tools[@]}")
fi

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
