# Source this file (from any folder) to get a shell where
#   roslaunch task_space_control ur5.launch
#   rostest task_space_control smoke.test
# work with Debian 12's ROS 1 packages (no /opt/ros, no catkin build).
# Build the nodes first with scripts/build_ros.sh.
#
# It sets, keeping anything that is already set unless said otherwise:
#   ROS_PACKAGE_PATH   this repository prepended (Debian's rospkg adds /usr/share)
#   CMAKE_PREFIX_PATH  <target>/devel prepended: the catkin-style folder whose
#                      lib/task_space_control/ links to the release binaries
#   ROS_MASTER_URI     http://localhost:11311 if unset
#   ROS_HOSTNAME       localhost, unless ROS_IP or ROS_HOSTNAME is set, so that
#                      nodes advertise the loopback address
#   ROS_HOME           <target>/ros_home if unset (logs, test results)
#   TSC_MESHES         true when example-robot-data is installed (found by
#                      scripts/install_robot_data.sh --print; nothing is
#                      installed here), its parent `share` folder then also on
#                      ROS_PACKAGE_PATH so package://example_robot_descriptions
#                      resolves; false otherwise. The launch files' `meshes`
#                      arg defaults to it: the UR5 drawn with ur_description's
#                      meshes (urdf/ur5_meshes.urdf) or with primitives
#                      (urdf/ur5.urdf). Set TSC_MESHES=false before sourcing
#                      to keep the primitives.
#   EXAMPLE_ROBOT_DATA the example-robot-data folder, when it is installed
#                      (as scripts/test.sh sets it): the Panda presets'
#                      `urdf: ${EXAMPLE_ROBOT_DATA}/...` resolve for the nodes,
#                      panda.launch and the rostests
#   MUJOCO_DYNAMIC_LINK_DIR, LD_LIBRARY_PATH
#                      when the MuJoCo library is installed (found by
#                      scripts/install_mujoco.sh --print; nothing is
#                      installed here): its folder, which `cargo build
#                      --features mujoco` links against and what it built
#                      loads libmujoco.so from at run time (prepended to
#                      LD_LIBRARY_PATH); a MUJOCO_DYNAMIC_LINK_DIR already
#                      set is kept
# <target> is $CARGO_TARGET_DIR if set, else build/ in this repository (as
# .cargo/config.toml sets it); the nodes' links are in devel/ here.
# shellcheck shell=bash

if [ -z "${BASH_VERSION:-}" ]; then
  echo "setup.bash: source this file from bash" >&2
  return 1 2>/dev/null || exit 1
fi
if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  echo "setup.bash: source this file ('source setup.bash'), do not run it" >&2
  exit 1
fi

_tsc_repo="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
_tsc_target="${CARGO_TARGET_DIR:-$_tsc_repo/build}"
case "$_tsc_target" in
  /*) ;;
  *) _tsc_target="$PWD/$_tsc_target" ;;
esac

# Prepend $2 to the colon-separated variable named $1 unless already there.
_tsc_prepend() {
  local current="${!1:-}"
  case ":$current:" in
    *":$2:"*) ;;
    *) export "$1=$2${current:+:$current}" ;;
  esac
}

_tsc_prepend ROS_PACKAGE_PATH "$_tsc_repo"
_tsc_prepend CMAKE_PREFIX_PATH "$_tsc_repo/devel"

if _tsc_robot_data="$("$_tsc_repo/scripts/install_robot_data.sh" --print 2> /dev/null)" && [ -n "$_tsc_robot_data" ]; then
  _tsc_prepend ROS_PACKAGE_PATH "$(dirname "$_tsc_robot_data")"
  export EXAMPLE_ROBOT_DATA="${EXAMPLE_ROBOT_DATA:-$_tsc_robot_data}"
  export TSC_MESHES="${TSC_MESHES:-true}"
else
  if [ "${TSC_MESHES:-false}" != false ]; then
    echo "setup.bash: example-robot-data is not installed (scripts/install_robot_data.sh installs it); TSC_MESHES=false, the UR5 is drawn with primitives" >&2
  fi
  export TSC_MESHES=false
fi

if _tsc_mujoco="$("$_tsc_repo/scripts/install_mujoco.sh" --print 2> /dev/null)" && [ -n "$_tsc_mujoco" ]; then
  export MUJOCO_DYNAMIC_LINK_DIR="${MUJOCO_DYNAMIC_LINK_DIR:-$_tsc_mujoco}"
  _tsc_prepend LD_LIBRARY_PATH "$MUJOCO_DYNAMIC_LINK_DIR"
fi

export ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  export ROS_HOSTNAME=localhost
fi
export ROS_HOME="${ROS_HOME:-$_tsc_target/ros_home}"

if [ ! -x "$_tsc_repo/devel/lib/task_space_control/sim_node" ]; then
  echo "setup.bash: the ROS nodes are not built yet; run $_tsc_repo/scripts/build_ros.sh" >&2
fi

unset -f _tsc_prepend
unset _tsc_repo _tsc_target _tsc_robot_data _tsc_mujoco
