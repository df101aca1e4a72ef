#!/usr/bin/env bash
# Simplifier timing and error, pnsimp (QEM, PN) and meshoptimizer 0.18 in one run, alternating,
# excluding file I/O: writes bench/results/simplify_*.json and prints the table.
#   bash bench/run-simplify-bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2 --target pnsimp_compare
mkdir -p bench/results
D=../shared/data
./build/bench/pnsimp_compare --runs 3 --targets 1000,5000 --json bench/results/simplify_small.json \
  $D/scan/bunny_closed_pmp.off $D/scan/armadillo_igl.obj $D/cad/fandisk_c3d.obj
./build/bench/pnsimp_compare --runs 1 --targets 1% --json bench/results/simplify_large.json \
  $D/large/dragon_vrip.ply.gz gen:torus:1000000
