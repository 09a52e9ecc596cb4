#!/usr/bin/env bash
# Start a launch file that opens RViz on a virtual X display and save a
# screenshot of the whole screen.
#
#   scripts/rviz_screenshot.sh LAUNCH_FILE OUT.png [roslaunch args...]
#   scripts/rviz_screenshot.sh launch/visualize.launch shot.png test_joints:=true
#   scripts/rviz_screenshot.sh launch/ur5.launch shot.png mode:=realtime
#   scripts/rviz_screenshot.sh launch/ur5.launch shot.png meshes:=false
# (the UR5 has ur_description's meshes when setup.bash finds
# example-robot-data, the primitives otherwise or with meshes:=false)
#
# Environment: TSC_SHOT_WAIT  seconds between start and screenshot (default 12)
#              TSC_SHOT_SIZE  screen size (default 1280x800)
#              TSC_SHOT_CMD   a shell command run on the launch's master after
#                             TSC_SHOT_WAIT (e.g. a rostopic pub moving the
#                             target handle); the screenshot follows
#                             TSC_SHOT_AFTER seconds later (default 2)
# Needs the extras of `scripts/install_ros_deps.sh --rviz` and, for launch
# files starting the nodes, scripts/build_ros.sh. Runs its own master on a
# free port and its own Xvfb, so it does not disturb a running ROS graph.
set -euo pipefail

if [ "$#" -lt 2 ]; then
  sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
launch="$1"
out="$2"
shift 2
wait_s="${TSC_SHOT_WAIT:-12}"
size="${TSC_SHOT_SIZE:-1280x800}"

for tool in Xvfb import roslaunch; do
  if ! command -v "$tool" > /dev/null; then
    echo "rviz_screenshot.sh: $tool not found; run scripts/install_ros_deps.sh --rviz" >&2
    exit 1
  fi
done
if [ ! -f "$launch" ]; then
  echo "rviz_screenshot.sh: no such launch file: $launch" >&2
  exit 1
fi
launch="$(cd "$(dirname "$launch")" && pwd)/$(basename "$launch")"
mkdir -p "$(dirname "$out")"
out="$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=../setup.bash
source "$repo/setup.bash"

work="$(mktemp -d "${TMPDIR:-/tmp}/rviz_screenshot.XXXXXX")"
xvfb_pid=""
launch_pid=""
cleanup() {
  if [ -n "$launch_pid" ] && kill -0 "$launch_pid" 2> /dev/null; then
    kill -INT "$launch_pid" 2> /dev/null || true
    for _ in $(seq 50); do
      kill -0 "$launch_pid" 2> /dev/null || break
      sleep 0.2
    done
    kill -KILL "$launch_pid" 2> /dev/null || true
  fi
  if [ -n "$xvfb_pid" ]; then
    kill "$xvfb_pid" 2> /dev/null || true
    wait "$xvfb_pid" 2> /dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# A free X display number and a free TCP port for the master.
display=99
while [ -e "/tmp/.X11-unix/X$display" ] || [ -e "/tmp/.X$display-lock" ]; do
  display=$((display + 1))
done
port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"

Xvfb ":$display" -screen 0 "${size}x24" -nolisten tcp > "$work/xvfb.log" 2>&1 &
xvfb_pid=$!
for _ in $(seq 50); do
  [ -e "/tmp/.X11-unix/X$display" ] && break
  sleep 0.1
done
if ! kill -0 "$xvfb_pid" 2> /dev/null; then
  echo "rviz_screenshot.sh: Xvfb did not start:" >&2
  cat "$work/xvfb.log" >&2
  exit 1
fi

export DISPLAY=":$display"
export ROS_MASTER_URI="http://localhost:$port"
export ROS_HOME="$work/ros_home"
# Software OpenGL: works on machines without a GPU.
export LIBGL_ALWAYS_SOFTWARE=1

roslaunch -p "$port" "$launch" "$@" > "$work/roslaunch.log" 2>&1 &
launch_pid=$!

sleep "$wait_s"
if ! kill -0 "$launch_pid" 2> /dev/null; then
  echo "rviz_screenshot.sh: roslaunch exited early:" >&2
  tail -n 40 "$work/roslaunch.log" >&2
  exit 1
fi
if [ -n "${TSC_SHOT_CMD:-}" ]; then
  bash -c "$TSC_SHOT_CMD"
  sleep "${TSC_SHOT_AFTER:-2}"
fi
import -window root "$out"
echo "rviz_screenshot.sh: saved $out"
