#!/usr/bin/env bash
# Run the package's rostests and summarise.
#
#   scripts/run_rostests.sh                 every tests/ros/*.test
#   scripts/run_rostests.sh FILE.test ...   only these
#
# Build the nodes first (scripts/build_ros.sh). Each test runs with its own,
# freshly emptied ROS_HOME, <target>/rostest/<name>/ (or $TSC_ROSTEST_HOME/<name>/),
# which keeps its logs, its JUnit XML under test_results/ and rostest's
# output (rostest.out); and rostest gives each run a master of its own on a
# free port. So TSC_ROSTEST_JOBS tests (default 3) run side by side, each
# one's output printed whole when it ends. The tests that check rates or
# wall-clock delays (the list `alone` below) run afterwards one at a time,
# with nothing beside them: on 2 shared cores a neighbour costs them their
# timing. TSC_ROSTEST_JOBS=1 runs every test alone. With
# TSC_ROSTEST_AFTER_PID set, the tests that run alone wait until that
# process has ended (scripts/test.sh runs the soak beside the others); with
# TSC_ROSTEST_PAUSE_PID set, that process and all it started are stopped
# while a failed test runs again (scripts/test.sh: its background builds).
#
# The last line printed is
#   rostest: N passed, M failed
# and the exit status is non-zero when M > 0 or no test ran.
set -uo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# Checks of the 1 kHz rate, of missed commands, of delays in wall-clock
# time: these run alone.
alone=(realtime watchdog master_restart sim_restart sim_refuses_steps bad_inputs diagnostics)

tests=()
if [ "$#" -gt 0 ]; then
  for t in "$@"; do
    tests+=("$(cd "$(dirname "$t")" && pwd)/$(basename "$t")")
  done
else
  shopt -s nullglob
  tests=("$repo"/tests/ros/*.test)
  shopt -u nullglob
fi

# shellcheck source=../setup.bash
source "$repo/setup.bash"

target="${CARGO_TARGET_DIR:-$repo/build}"
case "$target" in
  /*) ;;
  *) target="$PWD/$target" ;;
esac
homes="${TSC_ROSTEST_HOME:-$target/rostest}"
jobs="${TSC_ROSTEST_JOBS:-3}"
case "$jobs" in
  ''|*[!0-9]*|0) echo "run_rostests.sh: TSC_ROSTEST_JOBS must be a positive whole number, got '$jobs'" >&2; exit 2 ;;
esac

# The failure text of the JUnit results under a test's ROS_HOME.
failure_text() {
  shopt -s nullglob
  for xml in "$1"/test_results/*/*.xml; do
    python3 - "$xml" <<'PY' || true
import sys
import xml.etree.ElementTree as ET
try:
    root = ET.parse(sys.argv[1]).getroot()
except Exception as e:
    print(f"  (cannot read {sys.argv[1]}: {e})")
    sys.exit(0)
for case in root.iter("testcase"):
    for bad in list(case.findall("failure")) + list(case.findall("error")):
        text = (bad.get("message") or "") + "\n" + (bad.text or "")
        lines = [l for l in text.strip().splitlines() if l.strip()]
        print(f"  {case.get('name')}: " + "\n  ".join(lines[-25:]))
PY
  done
  shopt -u nullglob
}

# A test that fails is run once more, alone (TSC_ROSTEST_TRIES=1 turns this
# off): several of them check timing on 2 shared cores, where a load spike
# can cost a rate check. A test that passes only on a later try counts as
# passed and is named at the end, with the first try's failure.
tries="${TSC_ROSTEST_TRIES:-2}"

passed=0
failed=0
failed_names=()
retried_names=()

# start NAME FILE TRY: one rostest run in the background, its output in
# <home>/rostest.out, its exit status and seconds in <home>/rostest.rc; its
# pid in $started. An earlier try's folder is kept as <home>.try<N>.
started=
start() {
  local name=$1 t=$2 try=$3 home="$homes/$1"
  if [ "$try" -gt 1 ]; then
    mv "$home" "$home.try$((try - 1))"
  fi
  mkdir -p "$home"
  (
    s=$SECONDS
    ROS_HOME="$home" rostest "$t" >"$home/rostest.out" 2>&1
    echo "$? $((SECONDS - s))" >"$home/rostest.rc"
  ) &
  started=$!
}

# report NAME TRY: prints a finished run's output and result; status 0 if
# it passed.
report() {
  local name=$1 try=$2 home="$homes/$1" rc secs
  read -r rc secs <"$home/rostest.rc" || { rc=1; secs=?; }
  if [ "$try" -gt 1 ]; then
    echo "=== rostest $name, try $try"
  else
    echo "=== rostest $name"
  fi
  cat "$home/rostest.out"
  if [ "$rc" = 0 ]; then
    echo "--- $name: passed ($secs s)"
    return 0
  fi
  echo "--- $name: FAILED ($secs s); logs and results in $home"
  return 1
}

# The result of a test that is done (passed, or failed its last try).
settle() {
  local name=$1 ok=$2
  if [ "$ok" = 1 ]; then
    passed=$((passed + 1))
    [ -d "$homes/$name.try1" ] && retried_names+=("$name")
  else
    failed=$((failed + 1))
    failed_names+=("$name")
  fi
}

# The tests side by side, then the ones that run alone (and every retry).
side=()
solo=()
declare -A path_of=()
for t in "${tests[@]}"; do
  name="$(basename "$t" .test)"
  path_of[$name]="$t"
  rm -rf "${homes:?}/$name" "$homes/$name".try*
  if [ ! -f "$t" ]; then
    echo "--- $name: FAILED (no such file: $t)"
    settle "$name" 0
    continue
  fi
  if [ "$jobs" -gt 1 ] && [[ " ${alone[*]} " != *" $name "* ]]; then
    side+=("$t")
  else
    solo+=("$t 1")
  fi
done

# Waits until one of the running tests ends (its rostest.rc is written),
# then reports it; a failed one is queued for its next try, alone.
declare -A running=()
reap_one() {
  local pid name
  while true; do
    for pid in "${!running[@]}"; do
      name="${running[$pid]}"
      if [ -f "$homes/$name/rostest.rc" ]; then
        wait "$pid" 2>/dev/null
        unset "running[$pid]"
        if report "$name" 1; then
          settle "$name" 1
        elif [ "$tries" -gt 1 ]; then
          solo+=("${path_of[$name]} 2")
        else
          settle "$name" 0
        fi
        return
      fi
    done
    sleep 1
  done
}
for t in "${side[@]}"; do
  while [ "${#running[@]}" -ge "$jobs" ]; do
    reap_one
  done
  start "$(basename "$t" .test)" "$t" 1
  running[$started]="$(basename "$t" .test)"
done
while [ "${#running[@]}" -gt 0 ]; do
  reap_one
done

# Another run beside the side-by-side tests (scripts/test.sh: the soak)
# ends before the ones that run alone start.
if [ -n "${TSC_ROSTEST_AFTER_PID:-}" ] && [ "${#solo[@]}" -gt 0 ]; then
  if kill -0 "$TSC_ROSTEST_AFTER_PID" 2>/dev/null; then
    echo "run_rostests.sh: waiting for process $TSC_ROSTEST_AFTER_PID to end before the tests that run alone"
  fi
  while kill -0 "$TSC_ROSTEST_AFTER_PID" 2>/dev/null; do
    sleep 1
  done
fi

# TSC_ROSTEST_PAUSE_PID: a process (scripts/test.sh: its background job
# of builds at the idle scheduling class) that, with everything it started,
# is stopped (SIGSTOP) while a failed test runs again and continued after:
# the retry then has the cores to itself.
paused=()
tree_of() {
  local child
  echo "$1"
  for child in $(ps -o pid= --ppid "$1" 2>/dev/null); do
    tree_of "$child"
  done
}
pause_others() {
  local pid
  paused=()
  [ -n "${TSC_ROSTEST_PAUSE_PID:-}" ] && kill -0 "$TSC_ROSTEST_PAUSE_PID" 2>/dev/null || return 0
  # Stopped from the top, so none of them starts a process meanwhile.
  for pid in $(tree_of "$TSC_ROSTEST_PAUSE_PID"); do
    kill -STOP "$pid" 2>/dev/null && paused+=("$pid")
  done
  echo "run_rostests.sh: ${#paused[@]} processes of $TSC_ROSTEST_PAUSE_PID stopped during the retry"
}
resume_others() {
  local pid
  for pid in "${paused[@]}"; do
    kill -CONT "$pid" 2>/dev/null || true
  done
  paused=()
}
trap resume_others EXIT

for entry in "${solo[@]}"; do
  t="${entry% *}"
  try="${entry##* }"
  name="$(basename "$t" .test)"
  ok=0
  while [ "$try" -le "$tries" ]; do
    [ "$try" -gt 1 ] && pause_others
    start "$name" "$t" "$try"
    wait "$started"
    resume_others
    if report "$name" "$try"; then
      ok=1
      break
    fi
    try=$((try + 1))
  done
  settle "$name" "$ok"
done

# What went wrong, again at the end where a log's tail shows it.
for name in "${retried_names[@]}"; do
  echo "=== passed on a later try: $name; the first try failed:"
  failure_text "$homes/$name.try1"
done
for name in "${failed_names[@]}"; do
  echo "=== FAILED: $name"
  failure_text "$homes/$name"
done

echo "rostest: $passed passed, $failed failed"
if [ "$failed" -gt 0 ] || [ "$passed" -eq 0 ]; then
  exit 1
fi
