#!/usr/bin/env bash
# README command 2 (and CI): install dependencies, build, run every test; then the same suite
# under AddressSanitizer + UndefinedBehaviorSanitizer; the thread-safety test under
# ThreadSanitizer; the fuzz regressions and a 30 s smoke of each fuzz target (clang, libFuzzer).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2
echo "== the same tests under ASan + UBSan =="
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPNSIMP_SANITIZE=ON -DPNSIMP_BUILD_BENCH=OFF
cmake --build build-asan -j2
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j2
echo "== library calls from several threads at once, under ThreadSanitizer =="
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPNSIMP_TSAN=ON -DPNSIMP_BUILD_BENCH=OFF
cmake --build build-tsan -j2 --target pnsimp_tests
TSAN_OPTIONS="halt_on_error=1 suppressions=$PWD/tests/tsan.supp" ./build-tsan/tests/pnsimp_tests --gtest_filter='ThreadSafety.*:SparseCholesky.*'
echo "== fuzz targets: replay tests/fuzz-regressions, then 30 s each =="
bash scripts/fuzz.sh "${PNSIMP_FUZZ_SECONDS:-30}"
