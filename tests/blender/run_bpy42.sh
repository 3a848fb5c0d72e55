#!/usr/bin/env bash
# Blender tests in official Blender 4.2 LTS, the `bpy` module from the Python package index, in a
# cached virtual environment of the Python 3.11 that wheel needs. Installs the extension zip (the
# core as a wheel); the CLI runs the legacy zip. Called by scripts/test.sh (SURFSYNTH_BUILD_DIR).
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
BPY_VERSION=${SURFSYNTH_BPY_VERSION:-4.2.23}
VENV=${SURFSYNTH_BPY_VENV:-$HOME/.cache/surfsynth/bpy-$BPY_VERSION}

if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import bpy, pytest" 2>/dev/null; then
  PYTHON311=""
  for p in python3.11 /root/.pyenv/versions/3.11.*/bin/python3.11 /usr/bin/python3.11; do
    if command -v "$p" >/dev/null 2>&1; then PYTHON311=$(command -v "$p"); break; fi
  done
  if [ -z "$PYTHON311" ]; then echo "run_bpy42: no Python 3.11 found for bpy $BPY_VERSION"; exit 1; fi
  echo "run_bpy42: creating $VENV (bpy==$BPY_VERSION, pytest)"
  mkdir -p "$(dirname "$VENV")"
  "$PYTHON311" -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q "bpy==$BPY_VERSION" pytest
fi

export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
scripts/package.sh >/dev/null

VERSION=$(sed -n 's/^project(surfsynth VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
HOME_DIR=$(mktemp -d /tmp/surfsynth-bpy42.XXXXXX)
trap 'rm -rf "$HOME_DIR"' EXIT
export BLENDER_USER_RESOURCES=$HOME_DIR/blender
export SURFSYNTH_ADDON_KIND=extension
export SURFSYNTH_ADDON_ZIP=$ROOT/dist/surfsynth-$VERSION.zip
export SURFSYNTH_LEGACY_ZIP=$ROOT/dist/surfsynth-legacy-$VERSION.zip

echo "== Blender tests: bpy $("$VENV/bin/python" -c 'import bpy; print(bpy.app.version_string)' 2>/dev/null | tail -1), extension"
"$VENV/bin/python" -m pytest -q -p no:cacheprovider --basetemp="$HOME_DIR/pytest" "$ROOT/tests/blender" "$@"
