#!/usr/bin/env bash
# Run the package's rostests one after another and summarise.
#
#   scripts/run_rostests.sh                 every tests/ros/*.test
#   scripts/run_rostests.sh FILE.test ...   only these
#
# Build the nodes first (scripts/build_ros.sh). Each test runs with its own,
# freshly emptied ROS_HOME, <target>/rostest/<name>/ (or $TSC_ROSTEST_HOME/<name>/),
# which keeps its logs and its JUnit XML under test_results/. Tests never run in
# parallel: rostest runs would overwrite each other's results, and rate checks
# fail on a loaded machine. The last line printed is
#   rostest: N passed, M failed
# and the exit status is non-zero when M > 0 or no test ran.
set -uo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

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

target="${CARGO_TARGET_DIR:-$repo/target}"
case "$target" in
  /*) ;;
  *) target="$PWD/$target" ;;
esac
homes="${TSC_ROSTEST_HOME:-$target/rostest}"

passed=0
failed=0
for t in "${tests[@]}"; do
  name="$(basename "$t" .test)"
  home="$homes/$name"
  rm -rf "$home"
  mkdir -p "$home"
  echo "=== rostest $name"
  if [ ! -f "$t" ]; then
    echo "--- $name: FAILED (no such file: $t)"
    failed=$((failed + 1))
    continue
  fi
  start=$SECONDS
  if ROS_HOME="$home" rostest "$t"; then
    echo "--- $name: passed ($((SECONDS - start)) s)"
    passed=$((passed + 1))
  else
    echo "--- $name: FAILED ($((SECONDS - start)) s); logs and results in $home"
    failed=$((failed + 1))
  fi
done

echo "rostest: $passed passed, $failed failed"
if [ "$failed" -gt 0 ] || [ "$passed" -eq 0 ]; then
  exit 1
fi
