#!/usr/bin/env bash
# Fuzzing: builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/, replays every
# committed regression input of tests/fuzz-regressions/, then fuzzes each target for SECONDS.
#   bash scripts/fuzz.sh SECONDS [TARGET...]     (targets: obj ply off stl gltf gz pipeline tile)
#   bash scripts/fuzz.sh 0                       (replay the regressions only)
# Corpora grow in build-fuzz/corpus/TARGET (seeded from fuzz/seeds/TARGET and, when present, the
# small files of ../shared/data). A crash leaves its input in build-fuzz/crashes/TARGET/ and the
# script exits non-zero: copy the input into tests/fuzz-regressions/TARGET/ once fixed. The last
# line per target gives its executions and time.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER=${1:?usage: fuzz.sh SECONDS [TARGET...]}
shift
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(obj ply off stl gltf gz pipeline tile)
bash scripts/install-deps.sh
command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing (install clang and libclang-rt-14-dev)" >&2; exit 1; }
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DPNSIMP_FUZZ=ON -DPNSIMP_BUILD_TESTS=OFF -DPNSIMP_BUILD_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-fuzz -j2 --target $(printf "fuzz_%s " "${TARGETS[@]}") >build-fuzz/build.log 2>&1 || { tail -30 build-fuzz/build.log; exit 1; }
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for t in "${TARGETS[@]}"; do
  bin=build-fuzz/fuzz/fuzz_$t
  reg=tests/fuzz-regressions/$t
  if [ -d "$reg" ] && [ -n "$(ls -A "$reg")" ]; then
    n=$(ls "$reg" | wc -l)
    if "$bin" -runs=1 "$reg"/* >"build-fuzz/replay_$t.log" 2>&1; then echo "fuzz_$t: replayed $n regression inputs: ok"
    else echo "fuzz_$t: a regression input fails again (build-fuzz/replay_$t.log)"; status=1; fi
  fi
  [ "$SECONDS_PER" -gt 0 ] || continue
  corpus=build-fuzz/corpus/$t crashes=build-fuzz/crashes/$t
  mkdir -p "$corpus" "$crashes"
  cp -n fuzz/seeds/"$t"/* "$corpus"/ 2>/dev/null || true
  if [ -d ../shared/data ] && [ "$t" != pipeline ] && [ "$t" != gz ]; then
    find ../shared/data -type f -size -64k \( -iname "*.$t" -o -iname "*.${t/gltf/glb}" \) -exec cp -n {} "$corpus"/ \; 2>/dev/null || true
  fi
  if "$bin" -max_total_time="$SECONDS_PER" -timeout=20 -rss_limit_mb=2560 -max_len=65536 -print_final_stats=1 \
       -artifact_prefix="$crashes/" "$corpus" >"build-fuzz/fuzz_$t.log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/fuzz_$t.log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz_$t: $runs executions in ${SECONDS_PER} s, corpus $(ls "$corpus" | wc -l) inputs, no crash"
  else
    echo "fuzz_$t: FAILED, see build-fuzz/fuzz_$t.log and $crashes/"; status=1
    grep -m3 -E "ERROR|SUMMARY|deadly" "build-fuzz/fuzz_$t.log" || true
  fi
done
exit $status
