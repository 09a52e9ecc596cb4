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
failed_names=()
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
    failed_names+=("$name")
  fi
done

# The failures again at the end, where a log's tail shows them: each failed
# test's name and the failure text of its JUnit results.
for name in "${failed_names[@]}"; do
  echo "=== FAILED: $name"
  shopt -s nullglob
  for xml in "$homes/$name"/test_results/*/*.xml; do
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
done

echo "rostest: $passed passed, $failed failed"
if [ "$failed" -gt 0 ] || [ "$passed" -eq 0 ]; then
  exit 1
fi
