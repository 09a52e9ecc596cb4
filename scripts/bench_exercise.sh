#!/usr/bin/env bash
# Time one whole 5 s exercise (5000 steps at 1 ms) of 2.1 and 3.6: the Rust
# crate in-process (cargo bench --bench exercise: preset build + run, log in
# memory) next to a Python + Pinocchio loop of the same exercise
# (tests/fixtures/locosim_replay.py --time, the replay the tests compare
# against), in the same run, and print a Markdown table:
#   exercise | Rust ms | Python+Pinocchio ms | speed-up
# The goal is a speed-up of at least 20.
#
# Usage: scripts/bench_exercise.sh            (from anywhere)
# Environment:
#   SKIP_RUST=1       do not run cargo bench (reuse the criterion results already there)
#   PY_REPEAT=N       Python runs per exercise, the best is kept (default 5)
#   PYTHON            interpreter with Pinocchio (pin==4.1.0); default python3
#   CARGO_TARGET_DIR  honoured (default: <repo>/target)
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
PYTHON="${PYTHON:-python3}"
PY_REPEAT="${PY_REPEAT:-5}"
EXERCISES="2.1 3.6"

TARGET_DIR="${CARGO_TARGET_DIR:-$REPO/target}"
case "$TARGET_DIR" in /*) ;; *) TARGET_DIR="$PWD/$TARGET_DIR" ;; esac

# ---------------------------------------------------------------- Rust
if [ "${SKIP_RUST:-0}" != 1 ]; then
  echo ">> cargo bench --bench exercise -- --noplot" >&2
  (cd "$REPO" && CARGO_TARGET_DIR="$TARGET_DIR" cargo bench --bench exercise -- --noplot >&2)
fi

# ---------------------------------------------------------------- Python
if ! "$PYTHON" -c "import pinocchio" 2>/dev/null; then
  echo ">> pinocchio not importable: pip install -r tests/fixtures/requirements.txt" >&2
  exit 1
fi
echo ">> $PYTHON tests/fixtures/locosim_replay.py --time --repeat $PY_REPEAT $EXERCISES" >&2
# shellcheck disable=SC2086
PY_OUT="$("$PYTHON" "$REPO/tests/fixtures/locosim_replay.py" --time --repeat "$PY_REPEAT" $EXERCISES)"

# ---------------------------------------------------------------- table
"$PYTHON" - "$TARGET_DIR/criterion/exercise" "$PY_OUT" $EXERCISES <<'EOF'
import json, os, platform, sys

crit_dir, py_out, names = sys.argv[1], sys.argv[2], sys.argv[3:]
py_ms = {}
for line in py_out.splitlines():
    parts = line.split()
    if len(parts) == 2:
        py_ms[parts[0]] = float(parts[1])

def rust_ms(name):
    path = os.path.join(crit_dir, name, "new", "estimates.json")
    try:
        with open(path) as f:
            est = json.load(f)
    except (OSError, ValueError):
        return None
    for key in ("median", "mean"):
        if key in est and "point_estimate" in est[key]:
            return float(est[key]["point_estimate"]) * 1e-6
    return None

cpu = platform.processor() or platform.machine()
try:
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
except OSError:
    pass

try:
    import pinocchio, numpy
    versions = f"Pinocchio {pinocchio.__version__}, numpy {numpy.__version__}"
except ImportError:
    versions = "Pinocchio ?"
print(f"UR5, one 5 s exercise (5000 steps); CPU: {cpu}; Python {platform.python_version()}, {versions}")
print("Rust: criterion median of preset build + run (log in memory); Python: best of the replay's runs")
print()
print("| exercise | Rust ms | Python+Pinocchio ms | speed-up |")
print("|---|---:|---:|---:|")
fmt = lambda x: "–" if x is None else f"{x:.2f}"
for n in names:
    r, p = rust_ms(n), py_ms.get(n)
    ratio = f"{p / r:.1f}×" if r and p else "–"
    print(f"| {n} | {fmt(r)} | {fmt(p)} | {ratio} |")
EOF
