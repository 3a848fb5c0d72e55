#!/usr/bin/env bash
# The one test command: installs what is missing (apt, non-interactive, idempotent), builds, and runs
# every test suite (GoogleTest via ctest, pytest on the binding, the Blender tests when present).
# Usage: scripts/test.sh            (build dir: build/, override with SURFSYNTH_BUILD_DIR)
# Then packages the add-on (scripts/package.sh, for SURFSYNTH_PLATFORMS, default linux-x64 and
# windows-x64; the macOS wheels are built by package.sh's full run), checks the packages, runs the
# C++ suite cross-built for Windows under Wine (and for glibc 2.28, see below), and the Blender suites.
# Skip parts with SURFSYNTH_SANITIZE_TESTS=0 (ASan + UBSan: C++ suite and Python smoke run),
# SURFSYNTH_FUZZ_TESTS=0 (libFuzzer, SURFSYNTH_FUZZ_SECONDS per harness, default 30) or
# SURFSYNTH_CROSS_TESTS=0 (the cross-built C++ suites; SURFSYNTH_CROSS_PLATFORMS, default windows-x64,
# "windows-x64 linux-x64" adds the glibc 2.28 build). SURFSYNTH_BPY_SMOKE (default "4.2.23 4.5.18 5.0.1")
# names the Blender runtimes that run the smoke set instead of the whole suite; "" runs it all.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${SURFSYNTH_BUILD_DIR:-$ROOT/build}
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH   # Debian's python3 first, not a pyenv shim

scripts/setup.sh

# What later steps download (Wine, Blender, clang, the cross builds' environment and sources, the bpy
# runtimes) is fetched in the background while the native code compiles; the packaging waits for it.
(
  SURFSYNTH_EXTRA_PACKAGES="wine wine64 ccache blender xvfb xauth clang-16 libclang-rt-16-dev" scripts/setup.sh
  scripts/package.sh --prepare
  bash tests/blender/run_bpy.sh --prepare
) > "${TMPDIR:-/tmp}/surfsynth-prefetch.log" 2>&1 &
PREFETCH=$!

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
  # Line tables only (-g1): the reports keep file:line, and there is less to compile than with -g.
  # -O2 stays: at -O1 the suite ran 6.4 min instead of about 1.
  cmake -S "$ROOT" -B "$BUILD-asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSURFSYNTH_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
    -DPython_EXECUTABLE=/usr/bin/python3.11 -DSURFSYNTH_BUILD_PYTHON=ON -DSURFSYNTH_BUILD_TESTS=ON >/dev/null
  cmake --build "$BUILD-asan" -j "$JOBS" --target surfsynth_tests _core
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "$BUILD-asan/tests/surfsynth_tests" --gtest_brief=1 || status=1

  # A short Python run on the sanitized module: the bad-input matrix (in one process: a sanitizer
  # report aborts the run), determinism across thread counts and runs, cancel, and small end-to-end
  # runs. The interpreter is not instrumented: the runtimes are preloaded, its leaks not reported.
  echo "== Python smoke run with ASan + UBSan"
  started=$(date +%s)
  set +e
  LD_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so)" \
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  SURFSYNTH_MATRIX_ISOLATE=0 SURFSYNTH_PYTHONPATH="$BUILD-asan/python" /usr/bin/python3 -m pytest -q \
    -p no:cacheprovider "$ROOT/tests/python/test_bad_input.py" \
    "$ROOT/tests/python/test_synthesis.py::test_same_seed_same_texture_any_thread_count" \
    "$ROOT/tests/python/test_synthesis.py::test_cancel_is_prompt_and_leaves_nothing" \
    "$ROOT/tests/python/test_synthesis.py::test_synthesize_on_a_mesh_end_to_end" \
    "$ROOT/tests/python/test_analysis.py" "$ROOT/tests/python/test_bake.py"
  rc=$?
  set -e
  [ $rc -eq 0 ] || status=1
  echo "Python smoke run with ASan + UBSan: $(( $(date +%s) - started )) s"
fi

if [ "${SURFSYNTH_FUZZ_TESTS:-1}" != 0 ]; then
  # libFuzzer (clang): replays the regression inputs, then fuzzes each harness for a short while.
  echo "== Fuzzing (${SURFSYNTH_FUZZ_SECONDS:-30} s per harness)"
  SURFSYNTH_FUZZ_BUILD_DIR="$BUILD-fuzz" scripts/fuzz.sh "${SURFSYNTH_FUZZ_SECONDS:-30}" || status=1
fi

echo "== Python tests (pytest)"
set +e
SURFSYNTH_PYTHONPATH="$BUILD/python" /usr/bin/python3 -m pytest -q -p no:cacheprovider "$ROOT/tests/python"
rc=$?
set -e
# Any non-zero exit fails, 5 ("no tests collected") too: a suite that ran nothing tested nothing.
[ $rc -eq 0 ] || status=1

wait $PREFETCH || { echo "prefetch failed:"; tail -20 "${TMPDIR:-/tmp}/surfsynth-prefetch.log"; status=1; }
echo "== Packaging (scripts/package.sh) and the packages' checks"
export SURFSYNTH_PLATFORMS=${SURFSYNTH_PLATFORMS:-linux-x64,windows-x64}
BUILD_ENV=${SURFSYNTH_CACHE:-$HOME/.cache/surfsynth}/build-env  # made by package.sh
started=$(date +%s)
if scripts/package.sh; then
  echo "packaging: $(( $(date +%s) - started )) s"
  "$BUILD_ENV/bin/python" -m pip install -q pytest
  "$BUILD_ENV/bin/python" -m pytest -q -p no:cacheprovider "$ROOT/tests/package" || status=1
else
  status=1
fi

if [ "${SURFSYNTH_CROSS_TESTS:-1}" != 0 ]; then
  echo "== C++ tests cross-built for ${SURFSYNTH_CROSS_PLATFORMS:-windows-x64} (Windows under Wine)"
  SURFSYNTH_EXTRA_PACKAGES="wine wine64" scripts/setup.sh
  for platform in ${SURFSYNTH_CROSS_PLATFORMS:-windows-x64}; do
    started=$(date +%s)
    "$BUILD_ENV/bin/python" scripts/package/cross_tests.py "$platform" || status=1
    echo "cross tests $platform: $(( $(date +%s) - started )) s"
  done
fi

if [ -d "$ROOT/tests/blender" ]; then
  echo "== Blender tests"
  for t in "$ROOT"/tests/blender/run_*.sh; do
    [ -e "$t" ] || continue
    SURFSYNTH_BPY_SMOKE=${SURFSYNTH_BPY_SMOKE-4.2.23 4.5.18 5.0.1} SURFSYNTH_PACKAGED=1 SURFSYNTH_BUILD_DIR="$BUILD" \
      bash "$t" || status=1
  done
fi

if [ $status -eq 0 ]; then echo "== all tests passed"; else echo "== SOME TESTS FAILED"; fi
exit $status
