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

# A test that fails is run once more (TSC_ROSTEST_TRIES=1 turns this off):
# several of them check timing on 2 shared cores, where a load spike can
# cost a rate check. A test that passes only on its second try counts as
# passed and is named at the end, with the first try's failure.
tries="${TSC_ROSTEST_TRIES:-2}"

passed=0
failed=0
failed_names=()
retried_names=()
for t in "${tests[@]}"; do
  name="$(basename "$t" .test)"
  home="$homes/$name"
  rm -rf "$home" "$home".try*
  echo "=== rostest $name"
  if [ ! -f "$t" ]; then
    echo "--- $name: FAILED (no such file: $t)"
    failed=$((failed + 1))
    failed_names+=("$name")
    continue
  fi
  ok=0
  for try in $(seq 1 "$tries"); do
    if [ "$try" -gt 1 ]; then
      mv "$home" "$home.try$((try - 1))"
      echo "=== rostest $name, try $try"
    fi
    mkdir -p "$home"
    start=$SECONDS
    if ROS_HOME="$home" rostest "$t"; then
      echo "--- $name: passed ($((SECONDS - start)) s)"
      ok=1
      break
    fi
    echo "--- $name: FAILED ($((SECONDS - start)) s); logs and results in $home"
  done
  if [ "$ok" = 1 ]; then
    passed=$((passed + 1))
    [ -d "$home.try1" ] && retried_names+=("$name")
  else
    failed=$((failed + 1))
    failed_names+=("$name")
  fi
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
