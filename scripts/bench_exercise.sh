#!/usr/bin/env bash
# Time one whole 5 s exercise (5000 steps at 1 ms) of 2.1 and 3.6: the Rust
# crate in-process (cargo bench --bench exercise: preset build + run, log in
# memory) next to a Python + Pinocchio loop of the same exercise
# (tests/fixtures/locosim_replay.py --time, the replay the tests compare
# against), in the same run, and print a Markdown table:
#   exercise | Rust ms | Python+Pinocchio ms | speed-up
# The goal is a speed-up of at least 20.
#
# Then memory: the peak resident set (ru_maxrss) of one process running the
# whole exercise, `task_space_control run EX --out DIR` (preset, run, CSV,
# PNG plots, metrics) next to `locosim_replay.py --out DIR EX` (the Python
# loop, CSV only), each in a fresh process, and what each costs just to
# start (`task_space_control list`; the interpreter importing pinocchio and
# numpy), as a second table:
#   exercise | Rust MB | Python+Pinocchio MB | ratio
#
# Usage: scripts/bench_exercise.sh            (from anywhere)
# Environment:
#   SKIP_RUST=1       do not run cargo bench (reuse the criterion results already there)
#   SKIP_MEMORY=1     skip the memory table
#   PY_REPEAT=N       Python runs per exercise, the best is kept (default 5)
#   PYTHON            interpreter with Pinocchio (pin==4.1.0); default python3
#   CARGO_TARGET_DIR  honoured (default: <repo>/build)
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
PYTHON="${PYTHON:-python3}"
PY_REPEAT="${PY_REPEAT:-5}"
EXERCISES="2.1 3.6"

TARGET_DIR="${CARGO_TARGET_DIR:-$REPO/build}"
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

# ---------------------------------------------------------------- memory
[ "${SKIP_MEMORY:-0}" = 1 ] && exit 0
CLI="$TARGET_DIR/release/task_space_control"
if [ ! -x "$CLI" ]; then
  echo ">> cargo build --release --bin task_space_control" >&2
  (cd "$REPO" && CARGO_TARGET_DIR="$TARGET_DIR" cargo build --release --bin task_space_control >&2)
fi
MEMDIR="$(mktemp -d "${TMPDIR:-/tmp}/bench_memory.XXXXXX")"
trap 'rm -rf "$MEMDIR"' EXIT
# Peak RSS in kB of one command, in a fresh child of a fresh interpreter.
peak_kb() {
  "$PYTHON" -c 'import resource, subprocess, sys
r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
if r.returncode:
    sys.exit("failed (%d): %s" % (r.returncode, " ".join(sys.argv[1:])))
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)' "$@"
}
echo ">> peak RSS: $CLI run / locosim_replay.py --out" >&2
{
  echo "start $(peak_kb "$CLI" list) $(peak_kb "$PYTHON" -c 'import pinocchio, numpy')"
  for ex in $EXERCISES; do
    mkdir -p "$MEMDIR/rust" "$MEMDIR/py"
    echo "$ex $(peak_kb "$CLI" run "$ex" --out "$MEMDIR/rust") $(peak_kb "$PYTHON" "$REPO/tests/fixtures/locosim_replay.py" --out "$MEMDIR/py" "$ex")"
  done
} >"$MEMDIR/rss.txt"
"$PYTHON" - "$MEMDIR/rss.txt" <<'EOF'
import sys
print()
print("Peak resident memory of one process (ru_maxrss), MB:")
print()
print("| exercise | Rust MB | Python+Pinocchio MB | ratio |")
print("|---|---:|---:|---:|")
for line in open(sys.argv[1]):
    name, r, p = line.split()
    r, p = int(r) / 1024, int(p) / 1024
    label = "start-up only (`list` / `import pinocchio, numpy`)" if name == "start" else f"{name}, whole run"
    print(f"| {label} | {r:.1f} | {p:.1f} | {r / p:.2f} |")
EOF
