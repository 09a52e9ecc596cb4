#!/usr/bin/env bash
# The package built as a ROS 1 user builds it: a fresh catkin workspace, a
# clone of this repository's HEAD in its src/, catkin_make (Debian's catkin),
# then, in a shell that has sourced only the workspace's devel/setup.bash:
#
# * rospack finds the package in the workspace's src/;
# * roslaunch's lookup of each node finds exactly one executable, the one
#   catkin_make put in devel/lib/task_space_control/;
# * rosrun runs the command line from there;
# * rostest task_space_control ur5_launch.test brings launch/ur5.launch up
#   (robot_state_publisher, sim_node, controller_node) and checks that they
#   talk.
#
#   scripts/catkin_test.sh
#
# Environment:
#   TSC_CATKIN_PROFILE     the Cargo profile catkin_make builds (default ci)
#   TSC_CATKIN_FEATURES    Cargo features besides `ros` (default none; mujoco
#                          needs MUJOCO_DYNAMIC_LINK_DIR, and LD_LIBRARY_PATH
#                          to run the nodes, as setup.bash sets them)
#   TSC_CATKIN_TARGET_DIR  Cargo's target folder for the build. Default: the
#                          workspace's build/task_space_control/cargo, a
#                          build from nothing, as a user's first catkin_make.
#                          A folder kept between runs builds only what changed;
#                          the repository's own build of the same profile and
#                          features, or a copy of it (scripts/test.sh gives
#                          one), compiles only this crate again (the clone's
#                          sources are new), and its binaries are then the
#                          clone's.
#   TSC_CATKIN_KEEP=1      keep the workspace (its path is printed)
#   TSC_CATKIN_WS          the workspace folder (new or empty for the build;
#                          kept). Default: a new temporary folder
#   TSC_CATKIN_STEP        all (default), build (the clone and catkin_make)
#                          or checks (the checks, in TSC_CATKIN_WS as a
#                          `build` step left it): scripts/test.sh builds
#                          beside the rostests and checks after them
#
# Needs Debian's ROS packages with catkin (scripts/install_ros_deps.sh) and
# cargo. The commits are what is tested: uncommitted changes are not in the
# clone.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
profile="${TSC_CATKIN_PROFILE:-ci}"
features="${TSC_CATKIN_FEATURES:-}"

for tool in catkin_make git cargo rostest rosrun; do
  if ! command -v "$tool" > /dev/null; then
    echo "catkin_test.sh: $tool not found (scripts/install_ros_deps.sh installs Debian's ROS packages and catkin)" >&2
    exit 1
  fi
done

step="${TSC_CATKIN_STEP:-all}"
case "$step" in
  all|build|checks) ;;
  *) echo "catkin_test.sh: TSC_CATKIN_STEP must be all, build or checks, got '$step'" >&2; exit 2 ;;
esac
if [ -n "${TSC_CATKIN_WS:-}" ]; then
  mkdir -p "$TSC_CATKIN_WS"
  ws="$(cd "$TSC_CATKIN_WS" && pwd)"
elif [ "$step" = checks ]; then
  echo "catkin_test.sh: TSC_CATKIN_STEP=checks needs TSC_CATKIN_WS, the workspace a build step made" >&2
  exit 2
else
  ws="$(mktemp -d "${TMPDIR:-/tmp}/tsc_catkin_ws.XXXXXX")"
  if [ "${TSC_CATKIN_KEEP:-0}" = 1 ]; then
    echo "catkin_test.sh: workspace $ws (kept)"
  else
    trap 'rm -rf "$ws"' EXIT
  fi
fi
# What a build step leaves for the checks: catkin_make's time.
built="$ws/catkin_make.done"

# A shell as a user's: none of the project's setup.bash (ROS_PACKAGE_PATH,
# CMAKE_PREFIX_PATH, ROS_HOME) nor a target folder of the repository.
clean_env=(env -u ROS_PACKAGE_PATH -u CMAKE_PREFIX_PATH -u ROS_HOME -u CARGO_TARGET_DIR -u ROS_MASTER_URI
  -u EXAMPLE_ROBOT_DATA -u TSC_MESHES -u PYTHONPATH -u PKG_CONFIG_PATH)
cmake_args=(-DTSC_CARGO_PROFILE="$profile" -DTSC_CARGO_FEATURES="$features")
case ",$features," in
  *,mujoco,*)
    # The MuJoCo library: what the build links and the nodes load.
    if [ -z "${MUJOCO_DYNAMIC_LINK_DIR:-}" ]; then
      echo "catkin_test.sh: TSC_CATKIN_FEATURES has mujoco but MUJOCO_DYNAMIC_LINK_DIR is not set (source setup.bash after scripts/install_mujoco.sh)" >&2
      exit 1
    fi
    ;;
  *) clean_env+=(-u LD_LIBRARY_PATH -u MUJOCO_DYNAMIC_LINK_DIR) ;;
esac
# catkin's CMake runs the python3 on PATH; a pyenv or venv one has no
# catkin_pkg: then Debian's, which has (as a user there would give it).
if ! python3 -c "import catkin_pkg" 2> /dev/null && /usr/bin/python3 -c "import catkin_pkg" 2> /dev/null; then
  cmake_args+=(-DPYTHON_EXECUTABLE=/usr/bin/python3)
fi
if [ -n "${TSC_CATKIN_TARGET_DIR:-}" ]; then
  mkdir -p "$TSC_CATKIN_TARGET_DIR"
  cmake_args+=(-DTSC_CARGO_TARGET_DIR="$(cd "$TSC_CATKIN_TARGET_DIR" && pwd)")
fi

t0=$SECONDS
if [ "$step" != checks ]; then
  if [ -e "$ws/src" ]; then
    echo "catkin_test.sh: $ws already holds a workspace (src/): give an empty or new TSC_CATKIN_WS" >&2
    exit 2
  fi
  git clone --quiet --no-hardlinks "$repo" "$ws/src/task_space_control"
  echo "catkin_test.sh: cloned $(git -C "$ws/src/task_space_control" log -1 --format=%h) into $ws/src"

  t1=$SECONDS
  (cd "$ws" && "${clean_env[@]}" catkin_make "${cmake_args[@]}") > "$ws/catkin_make.log" 2>&1 || {
    tail -n 60 "$ws/catkin_make.log" >&2
    echo "catkin_test.sh: catkin_make failed (the log: $ws/catkin_make.log)" >&2
    exit 1
  }
  build_s=$((SECONDS - t1))
  echo "catkin_test.sh: catkin_make took ${build_s} s (profile $profile, features ros${features:+,$features})"
  echo "$build_s" > "$built"
  [ "$step" = build ] && exit 0
else
  [ -f "$built" ] || { echo "catkin_test.sh: $ws has no finished catkin_make (run the build step first)" >&2; exit 1; }
  read -r build_s < "$built"
fi

t2=$SECONDS
# shellcheck disable=SC2016 # expanded by the inner shell
"${clean_env[@]}" WS="$ws" ROS_HOME="$ws/ros_home" bash -c '
set -eo pipefail
# (the setup.bash of catkin reads unset variables: -u after it.)
source "$WS/devel/setup.bash"
set -u
fail() { echo "catkin_test.sh: $*" >&2; exit 1; }

found="$(rospack find task_space_control)"
[ "$found" = "$WS/src/task_space_control" ] || fail "rospack finds task_space_control at $found, not in the workspace"

for node in sim_node controller_node task_space_control ros_cartesian_impedance; do
  where="$(/usr/bin/python3 -c "import sys, roslib.packages as p; print(\"\n\".join(p.find_node(\"task_space_control\", sys.argv[1])))" "$node")"
  [ "$where" = "$WS/devel/lib/task_space_control/$node" ] || fail "roslaunch would run $node from: ${where:-nowhere} (expected $WS/devel/lib/task_space_control/$node alone)"
  [ -x "$where" ] || fail "$where is not executable"
done
echo "catkin_test.sh: the nodes are in devel/lib/task_space_control, one executable each"

rosrun task_space_control task_space_control --help | grep -q "run" || fail "rosrun task_space_control task_space_control --help printed no usage"
echo "catkin_test.sh: rosrun runs the command line"

mkdir -p "$ROS_HOME"
if ! rostest task_space_control ur5_launch.test > "$WS/rostest.out" 2>&1; then
  tail -n 40 "$WS/rostest.out" >&2
  fail "rostest task_space_control ur5_launch.test failed (output: $WS/rostest.out)"
fi
if grep -qi "multiple executables" "$WS/rostest.out"; then
  fail "roslaunch found more than one executable for a node: $(grep -i "multiple executables" "$WS/rostest.out" | head -1)"
fi
echo "catkin_test.sh: rostest task_space_control ur5_launch.test passed from the devel space"
'
if [ "$step" = checks ]; then
  echo "catkin_test.sh: the checks passed in $((SECONDS - t2)) s (catkin_make took ${build_s} s in the build step)"
else
  echo "catkin_test.sh: passed in $((SECONDS - t0)) s (catkin_make ${build_s} s, checks $((SECONDS - t2)) s)"
fi
