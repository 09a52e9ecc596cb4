#!/usr/bin/env bash
# The long fuzzing run: every property of tests/integration/fuzz.rs with PROPTEST_CASES
# cases (default 20000; `cargo test` runs 64-256 each). A failure prints the
# minimal failing input and exits non-zero.
#
#   scripts/fuzz.sh              # 20000 cases per property
#   PROPTEST_CASES=1000 scripts/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export PROPTEST_CASES="${PROPTEST_CASES:-20000}"
echo "fuzz: ${PROPTEST_CASES} cases per property"
start=$(date +%s)
cargo test --release --test integration -- fuzz:: --test-threads="${FUZZ_THREADS:-1}" "$@"
echo "fuzz: ${PROPTEST_CASES} cases per property passed in $(( $(date +%s) - start )) s"
