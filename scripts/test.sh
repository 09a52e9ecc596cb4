#!/usr/bin/env bash
# The project's test command (the README's, and what CI runs):
#
#   scripts/test.sh
#
# 1. installs what the tests need on a fresh Debian 12 machine: Debian's ROS 1
#    packages and a font for the plots (apt-get, as root or through sudo),
#    example-robot-data, the UR5's meshes and the Panda (pip), and the
#    MuJoCo library (pip, scripts/install_mujoco.sh) for the `mujoco` feature;
# 2. `cargo fmt --check`;
# 3. runs every Rust test (dynamics against Pinocchio fixtures, identities,
#    the lab's claims, the runner, the nodes' logic), which need no ROS;
# 4. links the ROS nodes of that same build (scripts/build_ros.sh; rosrun
#    must find each once), runs every rostest in tests/ros/
#    (scripts/run_rostests.sh: three side by side, then the rate checks
#    alone) and, beside the first ones, a 60 s soak of the realtime pair
#    (scripts/soak.sh: no non-finite value, both nodes up to the end);
# 5. beside the tests of steps 3 and 4, in a background job at the idle
#    scheduling class (it takes a core only when they leave one free):
#    builds a clone of HEAD in a fresh catkin workspace with catkin_make,
#    then the gates: clippy on every target with warnings as errors, and
#    the docs with rustdoc's warnings as errors, each without and with the
#    `ros` feature; after the rostests, runs ur5_launch.test and the other
#    checks from the workspace's devel space (scripts/catkin_test.sh).
#
# Steps 3 to 5 share one build: the `ci` profile of Cargo.toml (release's
# opt-level for this crate, without what only the benchmarks need; the same
# results bit for bit) with the `ros` and `mujoco` features. The gates use
# that profile too, and take the build scripts and proc macros of step 3 as
# they are; the catkin build starts from a copy of that build, so it
# compiles only the clone's crate. A failed gate or test does not stop the
# run: everything runs, and the exit status says whether all passed. At the
# end it prints each phase's time and outcome (a background phase's time
# overlaps the tests').
#
# TSC_SKIP_ROS=1 skips step 4, the catkin workspace and the ROS part of the
# rest (the build is then without `ros`; the gates run after cargo test).
# With CI=true, a test that needs example-robot-data fails when it is
# missing instead of skipping.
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
# record NAME SECONDS CPU-SECONDS STATUS: one row of the table.
record() {
  phase_names+=("$1")
  phase_secs+=("$2")
  phase_cpu+=("$3")
  if [ "$4" -eq 0 ]; then
    phase_results+=(ok)
  else
    phase_results+=("FAILED ($4)")
    failures+=("$1")
    echo "test.sh: $1 FAILED (exit status $4)" >&2
  fi
}
check() {
  local name=$1 t0=$SECONDS c0 rc=0
  shift
  cpu_now
  c0=$cpu
  echo "=== $name"
  "$@" || rc=$?
  cpu_now
  record "$name" $((SECONDS - t0)) $((cpu - c0)) "$rc"
  return "$rc"
}
must() {
  check "$@" || exit 1
}
# kill_tree PID: the process and everything it started, children first.
kill_tree() {
  local child
  for child in $(ps -o pid= --ppid "$1" 2>/dev/null); do
    kill_tree "$child"
  done
  kill "$1" 2>/dev/null || true
}
beside_pid=
beside_dir=
print_phase_times() {
  local status=$? i
  # A run ended early (a `must` phase failed, or an interrupt) leaves no
  # background build behind.
  if [ -n "$beside_pid" ] && kill -0 "$beside_pid" 2>/dev/null; then
    kill_tree "$beside_pid"
  fi
  [ -n "$beside_dir" ] && rm -rf "$beside_dir"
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

cargo_test() {
  cargo test --locked --no-fail-fast "${profile[@]}" "${features[@]}" && return 0
  # A proptest failure appends its seed to tests/proptest-regressions/:
  # shown here, where a CI log keeps it, for the line to be committed.
  git --no-pager diff -- tests/proptest-regressions || true
  return 1
}
check "cargo test: the build (profile ci${features[*]:+, ${features[*]}})" \
  cargo test --locked --no-run "${profile[@]}" "${features[@]}" || true

# The gates, with the profile the tests use: the build scripts and proc
# macros they need in full are cargo test's, taken as they are.
clippy_plain() { cargo clippy --locked "${profile[@]}" --all-targets -- -D warnings; }
clippy_features() { cargo clippy --locked "${profile[@]}" --all-targets "${features[@]}" -- -D warnings; }
# The docs without features take the examples too: an example turns the
# dev-dependencies on, so the features are the clippy run's, and rustdoc
# takes its dependencies' checks instead of checking them again.
doc_plain() { env RUSTDOCFLAGS="-D warnings" cargo doc --locked "${profile[@]}" --no-deps --lib --examples; }
doc_features() { env RUSTDOCFLAGS="-D warnings" cargo doc --locked "${profile[@]}" --no-deps "${features[@]}"; }
gates=("cargo clippy --all-targets -D warnings" clippy_plain
  "cargo clippy --all-targets ${features[*]} -D warnings" clippy_features
  "cargo doc --lib --examples -D warnings" doc_plain
  "cargo doc ${features[*]} -D warnings" doc_features)

# From here on, beside the tests and the rostests, in one background job at
# the idle scheduling class (SCHED_IDLE: a core only when no other process
# wants it, so the tests, the rostests' nodes and their rate checks keep
# theirs; nice 19 where chrt cannot set it), the builds that need no ROS
# graph: the catkin workspace's catkin_make and the gates. Each is a phase
# of the table; its output is printed after the rostests.
target="${CARGO_TARGET_DIR:-$repo/build}"
case "$target" in
  /*) ;;
  *) target="$PWD/$target" ;;
esac
beside_dir="$(mktemp -d "${TMPDIR:-/tmp}/test_sh_beside.XXXXXX")"
catkin_ws="$beside_dir/catkin_ws"
# A catkin workspace as a user makes one (a clone of HEAD, catkin_make),
# its Cargo build in a copy of this run's target folder (the same profile
# and features): only this crate is compiled again (the clone's sources),
# and the binaries the rostests run stay as they are. The workspace's
# devel/ links into the copy; both go at the end of the run.
catkin_build() {
  mkdir -p "$beside_dir/cargo" && cp -a "$target/ci" "$beside_dir/cargo/" || return
  env TSC_CATKIN_STEP=build TSC_CATKIN_WS="$catkin_ws" TSC_CATKIN_PROFILE=ci TSC_CATKIN_FEATURES=mujoco \
    TSC_CATKIN_TARGET_DIR="$beside_dir/cargo" scripts/catkin_test.sh
}
# beside_job NAME FUNC ...: runs each FUNC in order, its output in
# <beside_dir>/<i>.out, "status seconds cpu-seconds" in <i>.rc.
beside_job() {
  local i=0 t0 c0 rc
  times_file="$beside_dir/times"
  chrt --idle -p 0 "$BASHPID" 2>/dev/null || renice -n 19 -p "$BASHPID" >/dev/null 2>&1 || true
  while [ "$#" -gt 0 ]; do
    printf '%s\n' "$1" >"$beside_dir/$i.name"
    t0=$SECONDS
    cpu_now
    c0=$cpu
    rc=0
    "$2" >"$beside_dir/$i.out" 2>&1 </dev/null || rc=$?
    cpu_now
    echo "$rc $((SECONDS - t0)) $((cpu - c0))" >"$beside_dir/$i.rc"
    i=$((i + 1))
    shift 2
  done
}
# collect_beside: waits for the job, prints each phase's output and adds it
# to the table (its wall time overlaps the tests').
collect_beside() {
  local f i name rc secs c
  wait "$beside_pid" || true
  beside_pid=
  for f in "$beside_dir"/*.name; do
    [ -e "$f" ] || continue
    i="$(basename "$f" .name)"
    name="$(cat "$f")"
    echo "=== $name (beside the tests)"
    cat "$beside_dir/$i.out" 2>/dev/null || true
    read -r rc secs c <"$beside_dir/$i.rc" 2>/dev/null || { rc=1; secs=0; c=0; }
    record "$name (beside the tests)" "$secs" "$c" "$rc"
  done
}

if [ "$ros" = 1 ]; then
  beside_job "catkin workspace: catkin_make of a clone (scripts/catkin_test.sh)" catkin_build "${gates[@]}" &
  beside_pid=$!
fi

check "cargo test: the tests" cargo_test || true

if [ "$ros" = 0 ]; then
  for ((i = 0; i < ${#gates[@]}; i += 2)); do
    check "${gates[i]}" "${gates[i + 1]}" || true
  done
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
soak_log="$beside_dir/soak.log"
env DURATION="$soak_duration" scripts/soak.sh >"$soak_log" 2>&1 &
soak_pid=$!
check "rostest (and the soak, beside the side-by-side ones)" \
  env TSC_ROSTEST_AFTER_PID="$soak_pid" TSC_ROSTEST_PAUSE_PID="$beside_pid" scripts/run_rostests.sh || true
soak() {
  local rc=0
  wait "$soak_pid" || rc=$?
  cat "$soak_log"
  return "$rc"
}
check "soak, $soak_duration s (its result)" soak || true

collect_beside

# The catkin workspace's checks, from its devel space alone: the package,
# each node found once, rosrun, ur5_launch.test.
check "catkin workspace: the checks (scripts/catkin_test.sh)" \
  env TSC_CATKIN_STEP=checks TSC_CATKIN_WS="$catkin_ws" TSC_CATKIN_FEATURES=mujoco scripts/catkin_test.sh || true

[ "${#failures[@]}" -eq 0 ]
