#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz, clang, ASan + UBSan) and runs each for a bounded time.
# Usage: scripts/fuzz.sh [SECONDS] [mesh|image ...]     (default 60 s each, both harnesses)
# First replays every regression input (tests/fuzz/regressions/<harness>/, crashes found earlier) and
# the seed corpus, reports on tests/fuzz/pending/<harness>/ (found, reported, not fixed), then fuzzes from the seeds plus a corpus kept in the build dir between runs.
# Findings land in $BUILD/findings/ and make the script fail. Build dir: build-fuzz/
# (SURFSYNTH_FUZZ_BUILD_DIR). Installs clang through scripts/setup.sh when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SECONDS_EACH=${1:-60}
shift || true
HARNESSES=("$@")
[ ${#HARNESSES[@]} -gt 0 ] || HARNESSES=(mesh image)
BUILD=${SURFSYNTH_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
CLANG_VERSION=${SURFSYNTH_CLANG_VERSION:-16}  # 16: C++20 lambdas capture structured bindings

SURFSYNTH_EXTRA_PACKAGES="clang-$CLANG_VERSION libclang-rt-$CLANG_VERSION-dev" scripts/setup.sh
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_COMPILER="clang++-$CLANG_VERSION" \
  -DSURFSYNTH_FUZZ=ON -DSURFSYNTH_BUILD_TESTS=OFF -DSURFSYNTH_BUILD_PYTHON=OFF >/dev/null
cmake --build "$BUILD" -j "$(nproc)" --target $(printf 'fuzz_%s ' "${HARNESSES[@]}")

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1
# stacks with file:line when a symbolizer is installed (any version reads clang 16's DWARF well enough)
ASAN_SYMBOLIZER_PATH=$(command -v "llvm-symbolizer-$CLANG_VERSION" || command -v llvm-symbolizer || true)
[ -z "$ASAN_SYMBOLIZER_PATH" ] || export ASAN_SYMBOLIZER_PATH
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for h in "${HARNESSES[@]}"; do
  bin=$BUILD/tests/fuzz/fuzz_$h
  seeds=$ROOT/tests/fuzz/corpus/$h
  regressions=$ROOT/tests/fuzz/regressions/$h
  work=$BUILD/corpus/$h
  findings=$BUILD/findings
  mkdir -p "$work" "$findings"
  replay=("$seeds"/*)
  if compgen -G "$regressions/*" >/dev/null; then replay+=("$regressions"/*); fi
  echo "== fuzz_$h: replaying ${#replay[@]} seed and regression inputs"
  "$bin" -runs=0 "${replay[@]}" >"$BUILD/replay-$h.log" 2>&1 || { tail -40 "$BUILD/replay-$h.log"; status=1; continue; }
  # Findings reported to the owners of the code but not fixed yet: shown, not failed on.
  for f in "$ROOT/tests/fuzz/pending/$h"/*; do
    [ -e "$f" ] || continue
    if "$bin" -runs=0 "$f" >/dev/null 2>&1; then
      echo "fuzz_$h: pending finding $(basename "$f") no longer reproduces: move it to regressions/$h/"
    else
      echo "fuzz_$h: pending finding $(basename "$f") still reproduces (reported, not fixed yet)"
    fi
  done
  echo "== fuzz_$h: fuzzing for $SECONDS_EACH s"
  log=$BUILD/fuzz-$h.log
  if "$bin" -max_total_time="$SECONDS_EACH" -max_len=8192 -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$findings/$h-" "$work" "$seeds" >"$log" 2>&1; then
    echo "fuzz_$h: $(grep -E '^Done [0-9]+ runs' "$log" | tail -1), $(grep -c '' <(ls "$work")) inputs in the corpus"
  else
    status=1
    echo "fuzz_$h: FINDING (kept in $findings; log $log)"
    grep -E "ERROR|SUMMARY|runtime error|fuzz_$h:|Test unit written" "$log" | head -20
  fi
done
exit $status
