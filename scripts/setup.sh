#!/usr/bin/env bash
# Installs the build and test dependencies from Debian's packages when any is missing.
# Idempotent and non-interactive; needs root (or sudo) only when something must be installed.
set -euo pipefail
PACKAGES=(build-essential cmake ninja-build libopenmesh-dev libeigen3-dev libtbb-dev pybind11-dev
          libgtest-dev googletest python3-numpy python3-pytest python3-pil python3-dev python3-venv
          python3-openimageio)  # OpenImageIO: EXR maps in the material tests (Blender reads EXR itself)
# Steps add their own: tests/blender/run_blender34.sh "blender xvfb xauth", scripts/fuzz.sh
# "clang-16 libclang-rt-16-dev" (libFuzzer; clang 16 is the first to capture structured bindings).
PACKAGES+=(${SURFSYNTH_EXTRA_PACKAGES:-})
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
# One install at a time (scripts/test.sh prefetches in the background): wait for the other, not fail.
exec 9>/tmp/surfsynth-setup.lock
flock 9
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
