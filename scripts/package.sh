#!/usr/bin/env bash
# Packages the Blender add-on for every platform of scripts/package/platforms.py, all built on this
# Linux host by cross-compiling with Zig (scripts/package/*.py say how and why):
#   dist/wheels/surfsynth-<ver>-cp3XX-cp3XX-<tag>.whl  the native core per platform and CPython (3.11, 3.13)
#   dist/surfsynth-<ver>-<platform>.zip  extension (Blender 4.2+), one each for linux-x64, windows-x64,
#                                        macos-x64, macos-arm64, with the wheels of both CPythons
#   dist/surfsynth-legacy-<ver>.zip      legacy add-on (Blender 3.4 - 4.1, and the CLI): the Linux and
#                                        Windows cores of both CPythons vendored
# Usage: scripts/package.sh     (SURFSYNTH_PLATFORMS=linux-x64,windows-x64 builds fewer; the build
#        environment, the sources and the cross-built libraries are kept in ~/.cache/surfsynth)
#        scripts/package.sh --prepare   only makes the build environment and downloads the sources
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
PLATFORMS=${SURFSYNTH_PLATFORMS:-linux-x64,windows-x64,macos-x64,macos-arm64}
CACHE=${SURFSYNTH_CACHE:-$HOME/.cache/surfsynth}
SURFSYNTH_EXTRA_PACKAGES="ccache" scripts/setup.sh

# The build environment, pinned: the wheel backend, pybind11, Zig's C/C++ compiler, auditwheel.
BUILD_ENV=$CACHE/build-env
REQUIREMENTS="scikit-build-core==1.2.1 pybind11==3.1.0 ziglang==0.14.1 auditwheel==6.8.2"
if [ "$(cat "$BUILD_ENV/requirements.txt" 2>/dev/null)" != "$REQUIREMENTS" ]; then
  echo "package: creating the build environment in $BUILD_ENV"
  rm -rf "$BUILD_ENV"
  /usr/bin/python3 -m venv "$BUILD_ENV"
  # shellcheck disable=SC2086
  "$BUILD_ENV/bin/python" -m pip install -q $REQUIREMENTS
  echo "$REQUIREMENTS" > "$BUILD_ENV/requirements.txt"
fi

if [ "${1:-}" = --prepare ]; then
  "$BUILD_ENV/bin/python" -c "import sys; sys.path.insert(0, 'scripts/package'); import sources
for name in sources.SOURCES: sources.tarball(name)"
  exit 0
fi

rm -rf dist/wheels
"$BUILD_ENV/bin/python" scripts/package/build_wheels.py dist/wheels --platforms "$PLATFORMS"
"$BUILD_ENV/bin/python" scripts/package/addon_zips.py dist --platforms "$PLATFORMS"
