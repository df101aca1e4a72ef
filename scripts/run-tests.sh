#!/usr/bin/env bash
# README command 2 (and CI's): install the dependencies, build, and run the test suite:
#   1. Release build: every test (ctest labels "fast": generated shapes; "data": the real meshes
#      of ../shared/data, skipped where absent; "consumer": the README's library example built
#      against the build tree and an install);
#   2. AddressSanitizer + UndefinedBehaviorSanitizer build (clang): the fast tests;
#   3. ThreadSanitizer build (clang): the tests of calls from several threads at once;
#   4. the fuzz targets (clang, libFuzzer): every committed regression input, then each target
#      for PNSIMP_FUZZ_SECONDS seconds (default 20).
# About 25 minutes on 2 cores. With --full, step 2 runs every test (the real meshes up to 60,000
# faces) and each fuzz target runs 60 s by default: over an hour.
#   bash scripts/run-tests.sh [--full]
set -euo pipefail
cd "$(dirname "$0")/.."
full=false
for a in "$@"; do
  case "$a" in
    --full) full=true ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "run-tests: unknown argument '$a' (see --help)" >&2; exit 2 ;;
  esac
done
step() { echo "== $* ($(date +%T)) =="; }
bash scripts/install-deps.sh

step "release build and every test"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2

step "ASan + UBSan: $($full && echo 'every test' || echo 'the fast tests')"
# clang: it builds these instrumented trees in well under half of g++'s time.
CC=clang CXX=clang++ cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPNSIMP_SANITIZE=ON -DPNSIMP_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j2 --target pnsimp_tests pnsimp_cli
labels=fast
$full && labels='fast|data'
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j2 -L "$labels"

step "ThreadSanitizer: library calls from several threads at once"
CC=clang CXX=clang++ cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPNSIMP_TSAN=ON -DPNSIMP_BUILD_BENCH=OFF >/dev/null
cmake --build build-tsan -j2 --target pnsimp_thread_tests
TSAN_OPTIONS="halt_on_error=1 suppressions=$PWD/tests/tsan.supp" ./build-tsan/tests/pnsimp_thread_tests

step "fuzz targets: the regressions, then each target"
seconds=${PNSIMP_FUZZ_SECONDS:-$($full && echo 60 || echo 20)}
bash scripts/fuzz.sh "$seconds"
step "all passed"
