#!/usr/bin/env bash
# Compare the Rust dynamics benchmarks (cargo bench --bench dynamics) with
# Pinocchio's C++ implementation of the same operations on the UR5 (6 joints)
# and on the Franka Panda of example-robot-data (9 joints: 7 revolute, 2
# prismatic fingers; installed by scripts/install_robot_data.sh), and print a
# Markdown table per arm (operation | Rust ns | Pinocchio C++ ns | ratio) and
# one of how each side's cost grows from 6 to 9 joints.
#
# Usage: scripts/bench_compare.sh            (from anywhere)
# Environment:
#   NATIVE=1      add -march=native to the C++ build and RUSTFLAGS=-Ctarget-cpu=native
#                 to cargo (default: neither, so both sides use the baseline ISA)
#   SKIP_RUST=1   do not run cargo bench (reuse the criterion results already there)
#   SKIP_CPP=1    do not build/run the C++ bench (reuse the last result)
#   PYTHON        python interpreter with (or to receive) Pinocchio; default python3
#   CARGO_TARGET_DIR  honoured (default: <repo>/build). The C++ build goes to
#                 $CARGO_TARGET_DIR/bench_pinocchio; NATIVE=1 Rust builds to
#                 $CARGO_TARGET_DIR/native, so neither flavour rebuilds the other.
#
# Needs: g++, python3 with pip; installs pin==4.1.0 (+ Eigen and urdfdom headers
# as cmeel wheels) with pip if they are missing.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
PYTHON="${PYTHON:-python3}"
NATIVE="${NATIVE:-0}"

# Target dir, absolute (cargo resolves a relative one against the cwd, so do the same).
TARGET_DIR="${CARGO_TARGET_DIR:-$REPO/build}"
case "$TARGET_DIR" in /*) ;; *) TARGET_DIR="$PWD/$TARGET_DIR" ;; esac
# NATIVE=1 builds go elsewhere, so switching back and forth rebuilds nothing.
if [ "$NATIVE" = 1 ]; then
  SUFFIX=-native
  RUST_TARGET_DIR="$TARGET_DIR/native"
else
  SUFFIX=
  RUST_TARGET_DIR="$TARGET_DIR"
fi
BUILD="$TARGET_DIR/bench_pinocchio"
mkdir -p "$BUILD"

OPS="fk_frame_jacobian jdot_qdot crba rnea aba nle gravity all_terms"
URDF="$REPO/urdf/ur5.urdf"
# The Panda: read from the installed example-robot-data (never copied here).
EXAMPLE_ROBOT_DATA="$("$REPO/scripts/install_robot_data.sh")"
export EXAMPLE_ROBOT_DATA
PANDA_URDF="$EXAMPLE_ROBOT_DATA/robots/panda_description/urdf/panda.urdf"

# ---------------------------------------------------------------- Pinocchio
cmeel_prefix() {
  "$PYTHON" - <<'EOF'
import os, pinocchio
p = os.path.dirname(os.path.abspath(pinocchio.__file__))
while os.path.basename(p) != "cmeel.prefix":
    parent = os.path.dirname(p)
    if parent == p:
        raise SystemExit("cannot find cmeel.prefix above " + pinocchio.__file__)
    p = parent
print(p)
EOF
}

run_cpp() {
  if ! "$PYTHON" -c "import pinocchio" 2>/dev/null; then
    echo ">> pinocchio not importable: pip install -r tests/fixtures/requirements.txt" >&2
    "$PYTHON" -m pip install -r "$REPO/tests/fixtures/requirements.txt" >&2
  fi
  local prefix
  prefix="$(cmeel_prefix)"
  if [ ! -f "$prefix/include/eigen3/Eigen/Core" ] || [ ! -f "$prefix/include/urdfdom_headers/urdf_model/model.h" ]; then
    echo ">> Eigen / urdfdom headers missing: pip install -r scripts/bench_pinocchio/requirements.txt" >&2
    "$PYTHON" -m pip install -r "$HERE/bench_pinocchio/requirements.txt" >&2
  fi
  local pin_version
  pin_version="$("$PYTHON" -c "import pinocchio; print(pinocchio.__version__)")"

  # Same defines as Pinocchio's exported CMake targets (they fix the layout of
  # the joint variant, which must match the prebuilt parser library).
  local cxx="${CXX:-g++}"
  local flags=(-O3 -DNDEBUG -std=c++17)
  # With AVX/AVX-512 enabled Eigen stops trusting malloc's 16-byte alignment and
  # frees with its own aligned allocator, so freeing the Eigen vectors that the
  # prebuilt (SSE2) parser library allocated inside pinocchio::Model crashes.
  # Keep the prebuilt library's allocation rules; the code is vectorised anyway.
  if [ "$NATIVE" = 1 ]; then
    flags+=(-march=native -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
  fi
  flags+=(
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
    -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
    -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0
    -I"$prefix/include" -I"$prefix/include/eigen3"
    -I"$prefix/include/urdfdom" -I"$prefix/include/urdfdom_headers"
  )
  local libs=(-L"$prefix/lib" -Wl,-rpath,"$prefix/lib"
    -lpinocchio_parsers -lpinocchio_default -lurdfdom_model)

  local exe="$BUILD/bench$SUFFIX" stamp="$BUILD/bench$SUFFIX.flags"
  local want="$cxx ${flags[*]} ${libs[*]} pin=$pin_version"
  if [ ! -x "$exe" ] || [ "$HERE/bench_pinocchio/bench.cpp" -nt "$exe" ] \
    || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo ">> compiling the Pinocchio bench (a few minutes: Pinocchio is header-heavy)" >&2
    if ! "$cxx" "${flags[@]}" "$HERE/bench_pinocchio/bench.cpp" -o "$exe.tmp" "${libs[@]}" \
      >"$BUILD/compile$SUFFIX.log" 2>&1; then
      grep -E "error" "$BUILD/compile$SUFFIX.log" | head -n 40 >&2 || true
      echo ">> compilation failed, full log: $BUILD/compile$SUFFIX.log" >&2
      exit 1
    fi
    mv "$exe.tmp" "$exe"
    echo "$want" >"$stamp"
  fi
  echo ">> running the Pinocchio C++ bench (UR5, Panda)" >&2
  "$exe" "$URDF" ee_link >"$BUILD/pinocchio$SUFFIX.json"
  "$exe" "$PANDA_URDF" panda_hand_tcp >"$BUILD/pinocchio_panda$SUFFIX.json"
}

# ---------------------------------------------------------------- Rust
run_rust() {
  if [ ! -f "$REPO/benches/dynamics.rs" ]; then
    echo ">> benches/dynamics.rs does not exist yet: skipping the Rust side" >&2
    return 0
  fi
  echo ">> cargo bench --bench dynamics -- --noplot" >&2
  (
    cd "$REPO"
    export CARGO_TARGET_DIR="$RUST_TARGET_DIR"
    if [ "$NATIVE" = 1 ]; then
      RUSTFLAGS="${RUSTFLAGS:+$RUSTFLAGS }-Ctarget-cpu=native" cargo bench --bench dynamics -- --noplot >&2
    else
      cargo bench --bench dynamics -- --noplot >&2
    fi
  ) || echo ">> cargo bench failed: the Rust column will be empty or stale" >&2
}

[ "${SKIP_RUST:-0}" = 1 ] || run_rust
[ "${SKIP_CPP:-0}" = 1 ] || run_cpp

# ---------------------------------------------------------------- table
"$PYTHON" - "$RUST_TARGET_DIR/criterion" "$BUILD/pinocchio$SUFFIX.json" "$BUILD/pinocchio_panda$SUFFIX.json" "$NATIVE" $OPS <<'EOF'
import json, os, platform, sys

crit_dir, pin_json, pin_panda_json, native, ops = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]

def rust_ns(group, op):
    path = os.path.join(crit_dir, group, op, "new", "estimates.json")
    try:
        with open(path) as f:
            est = json.load(f)
    except (OSError, ValueError):
        return None
    for key in ("median", "mean"):
        if key in est and "point_estimate" in est[key]:
            return float(est[key]["point_estimate"])
    return None

def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}

cpu = platform.processor() or platform.machine()
try:
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
except OSError:
    pass

fmt = lambda x: "–" if x is None else f"{x:.1f}"
div = lambda a, b: f"{a / b:.2f}" if a is not None and b else "–"
arms = [("UR5 (6 joints), frame ee_link", "dynamics", load(pin_json)),
        ("Panda (9 joints), frame panda_hand_tcp", "dynamics_panda", load(pin_panda_json))]
print(f"CPU: {cpu}; native: {'yes' if native == '1' else 'no'}; "
      "time per call (Rust: criterion median; C++: median of batches)")
times = {}
for title, group, pin in arms:
    print()
    print(title)
    print()
    print("| operation | Rust ns | Pinocchio C++ ns | ratio (Rust/Pinocchio) |")
    print("|---|---:|---:|---:|")
    for op in ops:
        r, p = rust_ns(group, op), pin.get(op)
        times[(group, op)] = (r, p)
        print(f"| {op} | {fmt(r)} | {fmt(p)} | {div(r, p)} |")
print()
print("Growth from 6 to 9 joints (Panda time / UR5 time)")
print()
print("| operation | Rust | Pinocchio C++ |")
print("|---|---:|---:|")
for op in ops:
    (r6, p6), (r9, p9) = times[("dynamics", op)], times[("dynamics_panda", op)]
    print(f"| {op} | {div(r9, r6)} | {div(p9, p6)} |")
EOF
