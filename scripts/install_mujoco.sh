#!/usr/bin/env bash
# Install the MuJoCo C library that the `mujoco` cargo feature links against,
# from the `mujoco` wheel on PyPI, and print the folder that holds it:
#
#   scripts/install_mujoco.sh            install if missing, print the library folder
#   scripts/install_mujoco.sh --print    print the library folder only (exit 1 if not installed)
#
# The crate mujoco-rs names the MuJoCo version it is written for in its own
# version (`+mj-X.Y.Z` in Cargo.toml); the wheel of that version ships
# libmujoco.so.X.Y.Z and its headers inside the Python package. The wheel is
# installed (without its Python dependencies: only the C library is used)
# into a venv of its own, by default
#
#   ${XDG_CACHE_HOME:-$HOME/.cache}/task_space_control/mujoco-X.Y.Z
#
# (MUJOCO_VENV picks another folder), and the library folder printed is
# <venv>/lib: libmujoco.so and libmujoco.so.X.Y.Z there are links to the
# wheel's library. With it
#
#   export MUJOCO_DYNAMIC_LINK_DIR=<folder>    (cargo build --features mujoco)
#   export LD_LIBRARY_PATH=<folder>            (running what was built)
#
# which `source setup.bash` does when the library is installed. Nothing is
# downloaded at build time and nothing of the wheel is copied into this
# repository. Running it again does nothing but print the folder.
#
# PYTHON picks the interpreter that makes the venv (default: /usr/bin/python3).
set -euo pipefail

version="3.17.0"
python="${PYTHON:-/usr/bin/python3}"
venv="${MUJOCO_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/task_space_control/mujoco-$version}"
lib="$venv/lib"

installed() {
  [ -e "$lib/libmujoco.so.$version" ] && [ -e "$lib/libmujoco.so" ]
}

if [ "${1:-}" = "--print" ]; then
  installed || exit 1
  echo "$lib"
  exit 0
fi
if [ $# -gt 0 ]; then
  echo "install_mujoco.sh: unknown argument '$1' (usage: install_mujoco.sh [--print])" >&2
  exit 2
fi

if ! installed; then
  if [ ! -x "$venv/bin/python" ]; then
    echo "install_mujoco.sh: $python -m venv $venv" >&2
    "$python" -m venv "$venv" >&2
  fi
  echo "install_mujoco.sh: pip install --no-deps mujoco==$version" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps "mujoco==$version" >&2
  so="$("$venv/bin/python" - "$version" <<'PY'
import glob, os, sys, sysconfig
version = sys.argv[1]
for base in {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}:
    hits = glob.glob(os.path.join(base, "mujoco", "libmujoco.so." + version))
    if hits:
        print(hits[0])
        sys.exit(0)
sys.exit(1)
PY
)" || { echo "install_mujoco.sh: installed, but no mujoco/libmujoco.so.$version in the venv's site-packages" >&2; exit 1; }
  # <venv>/lib also holds the venv's python3.X/; the links sit beside it.
  ln -sfn "$so" "$lib/libmujoco.so.$version"
  ln -sfn "libmujoco.so.$version" "$lib/libmujoco.so"
fi
echo "$lib"
