#!/usr/bin/env bash
# The performance benchmark in one command (bench/README.md): pnsimp (qem, and pn: the default)
# against meshoptimizer 0.18 on the same in-memory inputs, alternating, excluding file
# I/O, with each output's error; the Google Benchmark kernels; peak memory of `pnsimp simplify`.
# Writes bench/results/perf_*.json, kernels.json, memory.json, docs/performance.md and
# docs/img/time_per_face.png. About 20 minutes on this 2-core machine.
#   bash bench/run.sh [DATA_DIR]   (default ../shared/data; the generated shapes need none)
set -euo pipefail
cd "$(dirname "$0")/.."
DATA=${1:-../shared/data}
bash scripts/install-deps.sh
PY=/usr/bin/python3
"$PY" -c "import matplotlib" 2>/dev/null || {
  [ "$(id -u)" -eq 0 ] && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends python3 python3-matplotlib; } || true
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2 --target pnsimp_cli pnsimp_compare pnsimp_bench
mkdir -p bench/results docs/img
files=()
for f in scan/bunny_closed_pmp.off scan/armadillo_igl.obj; do [ -f "$DATA/$f" ] && files+=("$DATA/$f"); done
echo "== simplification: medians of 3 alternating runs (inputs up to 400k faces) =="
./build/bench/pnsimp_compare --runs 3 --targets 10%,1% --json bench/results/perf_small.json \
  "${files[@]}" gen:torus:100000 gen:torus:400000
large=()
[ -f "$DATA/large/dragon_vrip.ply.gz" ] && large+=("$DATA/large/dragon_vrip.ply.gz")
echo "== simplification: one run each (inputs of 871k to 4M faces) =="
./build/bench/pnsimp_compare --runs 1 --targets 10%,1% --json bench/results/perf_large.json \
  "${large[@]}" gen:torus:1600000 gen:torus:4000000
echo "== kernels (Google Benchmark) =="
./build/bench/pnsimp_bench --benchmark_format=json --benchmark_out=bench/results/kernels.json \
  --benchmark_out_format=json >/dev/null
echo "== peak memory of pnsimp simplify (/usr/bin/time -v) =="
mem_in="$DATA/large/dragon_vrip.ply.gz"
[ -f "$mem_in" ] || mem_in="$DATA/scan/armadillo_igl.obj"
echo "[" > bench/results/memory.json
sep=""
faces=$(./build/pnsimp info "$mem_in" --json | "$PY" -c "import json,sys; print(json.load(sys.stdin)['triangles'])")
# As a user runs it (the output's error measured, the default) and with --no-measure.
for m in qem pn; do
  for measure in true false; do
    out=$(mktemp --suffix=.ply)
    flag=""; [ "$measure" = false ] && flag="--no-measure"
    kb=$( { /usr/bin/time -v ./build/pnsimp simplify "$mem_in" -o "$out" --ratio 0.01 --metric "$m" -q $flag; } 2>&1 |
          awk '/Maximum resident set size/ {print $6}')
    rm -f "$out"
    echo "  $m (measured: $measure): $kb KB for $faces faces"
    echo "$sep {\"input\": \"$(basename "$mem_in")\", \"metric\": \"$m\", \"measure\": $measure, \"faces\": $faces, \"peak_kb\": $kb}" >> bench/results/memory.json
    sep=","
  done
done
echo "]" >> bench/results/memory.json
echo "== the error-bounded search against a run to the faces it finds =="
PNSIMP_DATA="$DATA" bash bench/max-error.sh build/pnsimp | tee bench/results/max_error.txt
"$PY" bench/make_performance.py bench/results docs
