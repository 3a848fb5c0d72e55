#!/usr/bin/env bash
# The one test command: installs what is missing (apt, non-interactive, idempotent), builds, and runs
# every test suite (GoogleTest via ctest, pytest on the binding, the Blender tests when present).
# Usage: scripts/test.sh            (build dir: build/, override with SURFSYNTH_BUILD_DIR)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${SURFSYNTH_BUILD_DIR:-$ROOT/build}
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH   # Debian's python3 first, not a pyenv shim

scripts/setup.sh

JOBS=$(nproc)
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPython_EXECUTABLE=/usr/bin/python3.11 -DSURFSYNTH_BUILD_TESTS=ON
cmake --build "$BUILD" -j "$JOBS"

status=0
echo "== C++ tests (ctest)"
ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" || status=1

if [ "${SURFSYNTH_SANITIZE_TESTS:-1}" != 0 ]; then
  # The C++ suite again in an AddressSanitizer + UndefinedBehaviorSanitizer build (leaks checked too).
  echo "== C++ tests with ASan + UBSan"
  cmake -S "$ROOT" -B "$BUILD-asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSURFSYNTH_SANITIZE=ON \
    -DSURFSYNTH_BUILD_PYTHON=OFF -DSURFSYNTH_BUILD_TESTS=ON >/dev/null
  cmake --build "$BUILD-asan" -j "$JOBS" --target surfsynth_tests
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "$BUILD-asan/tests/surfsynth_tests" --gtest_brief=1 || status=1
fi

echo "== Python tests (pytest)"
set +e
SURFSYNTH_PYTHONPATH="$BUILD/python" /usr/bin/python3 -m pytest -q -p no:cacheprovider "$ROOT/tests/python"
rc=$?
set -e
# pytest exits 5 when it collected no tests: that is not a failure of the code under test.
if [ $rc -ne 0 ] && [ $rc -ne 5 ]; then status=1; fi

if [ -d "$ROOT/tests/blender" ]; then
  echo "== Blender tests"
  for t in "$ROOT"/tests/blender/run_*.sh; do
    [ -e "$t" ] || continue
    SURFSYNTH_BUILD_DIR="$BUILD" bash "$t" || status=1
  done
fi

if [ $status -eq 0 ]; then echo "== all tests passed"; else echo "== SOME TESTS FAILED"; fi
exit $status
