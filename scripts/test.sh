#!/usr/bin/env bash
# The project's test command (the README's, and what CI runs):
#
#   scripts/test.sh
#
# 1. installs what the tests need on a fresh Debian 12 machine: Debian's ROS 1
#    packages and a font for the plots (apt-get, as root or through sudo),
#    example-robot-data, the UR5's meshes and the Panda (pip), and the
#    MuJoCo library (pip, scripts/install_mujoco.sh) for the `mujoco` feature;
# 2. gates: `cargo fmt --check`; clippy on every target with warnings as
#    errors, and the docs with rustdoc's warnings as errors, each without
#    and with the `ros` feature;
# 3. runs every Rust test (dynamics against Pinocchio fixtures, identities,
#    the lab's claims, the runner, the nodes' logic), which need no ROS;
# 4. links the ROS nodes of that same build (scripts/build_ros.sh; rosrun
#    must find each once), runs every rostest in tests/ros/
#    (scripts/run_rostests.sh: three side by side, then the rate checks
#    alone) and, beside the first ones, a 60 s soak of the realtime pair
#    (scripts/soak.sh: no non-finite value, both nodes up to the end);
# 5. builds a clone of HEAD in a fresh catkin workspace with catkin_make
#    and runs ur5_launch.test from its devel space (scripts/catkin_test.sh).
#
# Steps 3 to 5 share one build: the `ci` profile of Cargo.toml (release's
# opt-level for this crate, without what only the benchmarks need; the same
# results bit for bit) with the `ros` and `mujoco` features. The gates of
# step 2 use that profile too, so their build scripts and proc macros serve
# step 3. A failed gate or test does not stop the run: everything runs, and
# the exit status says whether all passed. At the end it prints each phase's
# time and outcome.
#
# TSC_SKIP_ROS=1 skips steps 4 and 5 and the ROS part of steps 1-3 (the build is
# then without `ros`). With CI=true, a test that needs example-robot-data
# fails when it is missing instead of skipping.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

ros=1
[ "${TSC_SKIP_ROS:-0}" = 1 ] && ros=0
profile=(--profile ci)
# MuJoCo (the `mujoco` feature, the second engine) is in every build that
# tests: its library comes from scripts/install_mujoco.sh (pip).
features=(--features mujoco)
[ "$ros" = 1 ] && features=(--features ros,mujoco)

# Phases: `check NAME CMD...` runs one; its time and outcome go in the
# table printed at the end (on any exit). A failed check does not stop the
# run: the gates, the tests and the rostests all run and the exit status
# is non-zero if any failed. `must NAME CMD...` is a phase that the rest
# needs: its failure ends the run.
phase_names=()
phase_secs=()
phase_cpu=()
phase_results=()
failures=()
# cpu_now sets $cpu to the CPU seconds (user + system) of every child
# process that has ended so far: `times` of this shell (run in it, not in a
# $(...) subshell, whose count starts at zero). On a machine shared with other work, a phase's CPU time
# says what it costs, its wall time what it took there.
times_file="$(mktemp "${TMPDIR:-/tmp}/test_sh_times.XXXXXX")"
cpu=0
cpu_now() {
  times >"$times_file"
  cpu="$(awk 'NR == 2 { split($1, u, /[ms]/); split($2, s, /[ms]/); printf "%.0f\n", u[1] * 60 + u[2] + s[1] * 60 + s[2] }' "$times_file")"
}
check() {
  local name=$1 t0=$SECONDS c0 rc=0
  shift
  cpu_now
  c0=$cpu
  echo "=== $name"
  "$@" || rc=$?
  phase_names+=("$name")
  phase_secs+=($((SECONDS - t0)))
  cpu_now
  phase_cpu+=($((cpu - c0)))
  if [ "$rc" -eq 0 ]; then
    phase_results+=(ok)
  else
    phase_results+=("FAILED ($rc)")
    failures+=("$name")
    echo "test.sh: $name FAILED (exit status $rc)" >&2
  fi
  return "$rc"
}
must() {
  check "$@" || exit 1
}
print_phase_times() {
  local status=$? i
  echo "=== phase times, load average $(uptime | sed 's/.*load average: //') (1, 5, 15 min), $(nproc) cores"
  echo "  wall s   CPU s  result       phase"
  for i in "${!phase_names[@]}"; do
    printf '%8d %7d  %-11s  %s\n' "${phase_secs[i]}" "${phase_cpu[i]}" "${phase_results[i]}" "${phase_names[i]}"
  done
  cpu_now
  printf '%8d %7d  total\n' "$SECONDS" "$cpu"
  rm -f "$times_file"
  if [ "${#failures[@]}" -gt 0 ]; then
    local list
    printf -v list '%s; ' "${failures[@]}"
    echo "test.sh: FAILED: ${list%; }"
  elif [ "$status" -ne 0 ]; then
    echo "test.sh: FAILED (exit status $status)"
  fi
}
trap print_phase_times EXIT

# (A function run by `check` is in an `||` list, where `set -e` does not
# act: each step says itself when it fails.)
install_system_packages() {
  if [ "$ros" = 1 ]; then
    scripts/install_ros_deps.sh || return
  fi
  if ! dpkg-query -W -f='${db:Status-Status}\n' fonts-dejavu-core 2>/dev/null | grep -qx installed; then
    local sudo=()
    [ "$(id -u)" -ne 0 ] && sudo=(sudo)
    "${sudo[@]}" apt-get update -qq || true
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends fonts-dejavu-core || \
      echo "test.sh: fonts-dejavu-core not installed; plots will have no text" >&2
  fi
}
must "installing system packages" install_system_packages

# example-robot-data (pip): the Panda tests read its URDF; the UR5 mesh
# tests and tests/ros/meshes.test, ur_description's UR5 meshes.
robot_data() {
  EXAMPLE_ROBOT_DATA="$(scripts/install_robot_data.sh)" && export EXAMPLE_ROBOT_DATA
}
must "example-robot-data (pip)" robot_data

# The MuJoCo library (pip wheel) that the `mujoco` feature links, and where
# the test binaries and the nodes load it from.
mujoco_lib() {
  MUJOCO_DYNAMIC_LINK_DIR="$(scripts/install_mujoco.sh)" && export MUJOCO_DYNAMIC_LINK_DIR || return
  export LD_LIBRARY_PATH="$MUJOCO_DYNAMIC_LINK_DIR${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
}
must "MuJoCo library (pip)" mujoco_lib

must "cargo fetch" cargo fetch --locked

check "cargo fmt --check" cargo fmt --check || true
# The gates build with the profile the tests use: what they compile in full
# (build scripts, proc macros) cargo test then takes as it is.
check "cargo clippy --all-targets -D warnings" cargo clippy --locked "${profile[@]}" --all-targets -- -D warnings || true
check "cargo clippy --all-targets ${features[*]} -D warnings" cargo clippy --locked "${profile[@]}" --all-targets "${features[@]}" -- -D warnings || true
check "cargo doc -D warnings" env RUSTDOCFLAGS="-D warnings" cargo doc --locked "${profile[@]}" --no-deps || true
check "cargo doc ${features[*]} -D warnings" env RUSTDOCFLAGS="-D warnings" cargo doc --locked "${profile[@]}" --no-deps "${features[@]}" || true

cargo_test() {
  cargo test --locked --no-fail-fast "${profile[@]}" "${features[@]}" && return 0
  # A proptest failure appends its seed to tests/proptest-regressions/:
  # shown here, where a CI log keeps it, for the line to be committed.
  git --no-pager diff -- tests/proptest-regressions || true
  return 1
}
check "cargo test (profile ci${features[*]:+, ${features[*]}})" cargo_test || true

if [ "$ros" = 0 ]; then
  echo "test.sh: TSC_SKIP_ROS=1, ROS tests skipped"
  [ "${#failures[@]}" -eq 0 ]
  exit
fi

# The nodes and examples cargo test has just built (the same profile and
# features: nothing is compiled again), linked for roslaunch.
must "linking the ROS nodes (scripts/build_ros.sh)" scripts/build_ros.sh --locked "${profile[@]}" --features mujoco

# rosrun from the repository finds each node once, the link in devel/ (a
# second copy in the package folder makes it ask which one to run).
rosrun_once() {
  local n got rc=0
  for n in sim_node controller_node task_space_control; do
    got="$(bash -c 'source setup.bash 2>/dev/null && rosrun --prefix echo task_space_control "$1" </dev/null' _ "$n" 2>&1)"
    if [ "$got" != "$repo/devel/lib/task_space_control/$n" ]; then
      echo "rosrun task_space_control $n: wanted $repo/devel/lib/task_space_control/$n, got: $got"
      rc=1
    fi
  done
  return "$rc"
}
check "rosrun finds each node once" rosrun_once || true

# The soak runs beside the rostests that run side by side (its pass/fail
# checks are of values and of the nodes staying up, not of timing; its
# cycle figures are reported with the load average), and the rate checks
# among the rostests wait for it to end.
soak_duration="${TSC_SOAK_DURATION:-60}"
soak_log="$(mktemp "${TMPDIR:-/tmp}/test_sh_soak.XXXXXX")"
env DURATION="$soak_duration" scripts/soak.sh >"$soak_log" 2>&1 &
soak_pid=$!
check "rostest (and the soak, beside the side-by-side ones)" \
  env TSC_ROSTEST_AFTER_PID="$soak_pid" scripts/run_rostests.sh || true
soak() {
  local rc=0
  wait "$soak_pid" || rc=$?
  cat "$soak_log"
  rm -f "$soak_log"
  return "$rc"
}
check "soak, $soak_duration s (its result)" soak || true

# A catkin workspace as a user makes one (a clone of HEAD, catkin_make,
# devel/setup.bash, ur5_launch.test from there), its Cargo build in this
# run's target folder with the same profile and features: only this crate
# is compiled again (the clone's sources), and nothing after this step
# uses the build.
check "catkin workspace (scripts/catkin_test.sh)" \
  env TSC_CATKIN_PROFILE=ci TSC_CATKIN_FEATURES=mujoco TSC_CATKIN_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/build}" \
  scripts/catkin_test.sh || true

[ "${#failures[@]}" -eq 0 ]
