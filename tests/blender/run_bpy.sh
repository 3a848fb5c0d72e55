#!/usr/bin/env bash
# Blender tests in official Blenders, the `bpy` modules of the Python package index: 4.2 LTS, 4.5 LTS
# and 5.0 (CPython 3.11) and 5.3 (CPython 3.13), each in a cached virtual environment of the Python
# its wheel needs. Installs the linux-x64 extension zip (the core as wheels); the CLI runs the legacy
# zip. A runtime whose Python is not on this machine is skipped with a line that says so.
# Called by scripts/test.sh (SURFSYNTH_PACKAGED=1: dist/ is already up to date).
# Usage: tests/blender/run_bpy.sh [pytest args]   (--prepare: only make the virtual environments)   (SURFSYNTH_BPY_VERSIONS="4.2.23 5.3.1" runs fewer;
# the versions in SURFSYNTH_BPY_SMOKE run only the smoke set: registration, the extension installed
# by the CLI with a bake, an operator bake; scripts/test.sh sets it to keep CI's time)
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
VERSIONS=${SURFSYNTH_BPY_VERSIONS:-4.2.23 4.5.18 5.0.1 5.3.1}
SMOKE=" ${SURFSYNTH_BPY_SMOKE:-} "
SMOKE_TESTS=(tests/blender/test_register.py
             tests/blender/test_cli.py::test_extension_zip_installed_as_blender_installs_it
             tests/blender/test_operator.py::test_bake_on_mesh_without_uv_map)
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
PREPARE=0
if [ "${1:-}" = --prepare ]; then PREPARE=1; shift; fi
[ "${SURFSYNTH_PACKAGED:-0}" = 1 ] || [ $PREPARE = 1 ] || scripts/package.sh >/dev/null
VERSION=$(sed -n 's/^project(surfsynth VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)

python_for() {  # the CPython a bpy version is built for: 5.1 and later 3.13, before 3.11
  case "$1" in 4.*|5.0.*) echo 3.11 ;; *) echo 3.13 ;; esac
}

find_python() {
  local want=$1 p
  for p in "python$want" /root/.pyenv/versions/"$want".*/bin/"python$want" "/usr/bin/python$want"; do
    if command -v "$p" >/dev/null 2>&1 && "$p" -c "import venv, ensurepip" 2>/dev/null; then command -v "$p"; return; fi
  done
}

status=0
for BPY_VERSION in $VERSIONS; do
  PYTHON_VERSION=$(python_for "$BPY_VERSION")
  VENV=${SURFSYNTH_CACHE:-$HOME/.cache/surfsynth}/bpy-$BPY_VERSION
  if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import bpy, pytest" 2>/dev/null; then
    PYTHON=$(find_python "$PYTHON_VERSION")
    if [ -z "$PYTHON" ]; then
      echo "== Blender tests: bpy $BPY_VERSION SKIPPED: it needs CPython $PYTHON_VERSION, which this machine does not have"
      continue
    fi
    echo "run_bpy: creating $VENV (bpy==$BPY_VERSION, pytest) with $PYTHON"
    rm -rf "$VENV"
    "$PYTHON" -m venv "$VENV"
    "$VENV/bin/python" -m pip install -q "bpy==$BPY_VERSION" pytest
  fi
  [ $PREPARE = 1 ] && continue
  HOME_DIR=$(mktemp -d /tmp/surfsynth-bpy.XXXXXX)
  export BLENDER_USER_RESOURCES=$HOME_DIR/blender
  export SURFSYNTH_ADDON_KIND=extension
  export SURFSYNTH_ADDON_ZIP=$ROOT/dist/surfsynth-$VERSION-linux-x64.zip
  export SURFSYNTH_LEGACY_ZIP=$ROOT/dist/surfsynth-legacy-$VERSION.zip
  TESTS=("$ROOT/tests/blender")
  KIND_OF_RUN="the suite"
  if [[ "$SMOKE" == *" $BPY_VERSION "* ]]; then TESTS=("${SMOKE_TESTS[@]/#/$ROOT/}"); KIND_OF_RUN="the smoke set"; fi
  echo "== Blender tests: bpy $("$VENV/bin/python" -c 'import bpy; print(bpy.app.version_string)' 2>/dev/null | tail -1) (CPython $PYTHON_VERSION), extension, $KIND_OF_RUN"
  "$VENV/bin/python" -m pytest -q -p no:cacheprovider --basetemp="$HOME_DIR/pytest" "${TESTS[@]}" "$@" || status=1
  rm -rf "$HOME_DIR"
done
exit $status
