#!/usr/bin/env bash
# Build the ROS nodes and the examples (release, `ros` feature) and refresh
# the catkin-style folder roslaunch and rostest take them from:
#
#   devel/.catkin                      empty marker: a catkin workspace
#   devel/lib/task_space_control/NAME  -> ../../../build/release/NAME
#                                         (examples: ../../../build/release/examples/NAME)
#
# `source setup.bash` puts devel/ on CMAKE_PREFIX_PATH; roslaunch and rosrun
# look in <ws>/lib/<pkg>/ of such workspaces, so `<node pkg="task_space_control"
# type="sim_node">` and `rosrun task_space_control sim_node` run the binary
# built here. Cargo's target folder is build/ (.cargo/config.toml), which
# rosrun's search of the package folder skips: it finds each node once, never
# a stale build/debug one.
#
#   scripts/build_ros.sh                  the release build
#   scripts/build_ros.sh --profile ci     the build scripts/test.sh tests (the
#                                         links then point into <target>/ci/)
#   scripts/build_ros.sh --devel DIR      the links in DIR/lib/task_space_control/
#                                         instead (a catkin workspace's devel
#                                         space, whose .catkin is catkin's: it is
#                                         left alone; CMakeLists.txt does this)
#   scripts/build_ros.sh --features mujoco
#                                         the nodes with the MuJoCo engine too
#                                         (after scripts/install_mujoco.sh and
#                                         `source setup.bash`)
#
# <target> is $CARGO_TARGET_DIR, or build/ in the repository (with another
# one the links are absolute).
# Extra arguments go to cargo (for example --locked or -j1).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# A relative CARGO_TARGET_DIR is relative to the caller's folder, as for cargo.
target="${CARGO_TARGET_DIR:-$repo/build}"
case "$target" in
  /*) ;;
  *) target="$PWD/$target" ;;
esac
export CARGO_TARGET_DIR="$target"
caller_dir="$PWD"
cd "$repo"

# Cargo prints one JSON line per artifact on stdout; compiler messages still
# go to the terminal. The executables built are exactly the binaries to link.
# The profile: release unless the arguments name one (--profile NAME,
# --profile=NAME); its binaries are in <target>/NAME (release: release).
profile=release
profile_args=(--release)
devel="$repo/devel"
own_devel=1
args=()
while [ "$#" -gt 0 ]; do
  case "$1" in
    --devel) devel="${2:?build_ros.sh: --devel needs a folder}"; own_devel=0; shift 2; continue ;;
    --devel=*) devel="${1#--devel=}"; own_devel=0; shift; continue ;;
  esac
  args+=("$1")
  shift
done
case "$devel" in
  /*) ;;
  *) devel="$caller_dir/$devel" ;;
esac
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[i]}" in
    --profile) profile="${args[i + 1]:?build_ros.sh: --profile needs a name}"; profile_args=() ;;
    --profile=*) profile="${args[i]#--profile=}"; profile_args=() ;;
    --release|-r) profile_args=() ;;
  esac
done
[ "$profile" = dev ] && profile=debug

json="$(cargo build "${profile_args[@]}" --features ros --bins --examples \
  --message-format=json-render-diagnostics ${args[@]+"${args[@]}"})"

executables="$(printf '%s\n' "$json" \
  | grep -o '"executable":"[^"]*"' \
  | sed -e 's/^"executable":"//' -e 's/"$//' \
  | sort -u)"
if [ -z "$executables" ]; then
  echo "build_ros.sh: cargo reported no executables" >&2
  exit 1
fi

lib="$devel/lib/task_space_control"
mkdir -p "$lib"
if [ "$own_devel" = 1 ]; then
  : > "$devel/.catkin"
fi
# Drop the links of an earlier build (a binary may have been renamed).
find "$lib" -maxdepth 1 -type l -delete

while IFS= read -r exe; do
  name="$(basename "$exe")"
  # Its path in the target folder: release/NAME, or release/examples/NAME.
  in_target="$profile/$name"
  [ "$exe" -ef "$target/$profile/examples/$name" ] && in_target="$profile/examples/$name"
  if [ "$own_devel" = 1 ] && [ "$target" -ef "$repo/build" ] && [ "$exe" -ef "$target/$in_target" ]; then
    ln -s "../../../build/$in_target" "$lib/$name"
  else
    ln -s "$exe" "$lib/$name"
  fi
  echo "linked $lib/$name"
done <<< "$executables"
