#!/usr/bin/env bash
# The paper's experiment in one command: build, run every cell (resumes if interrupted), write
# bench/results/experiment.{jsonl,csv}, docs/results.md and docs/img/*.png.
#   bash bench/run-experiment.sh [--samples N] [--only mesh1,mesh2] [--targets 1000,2000,3000,5000,1%]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# Debian's python3 with matplotlib draws the plots (the results without plots if it cannot be had).
PY=/usr/bin/python3
"$PY" -c "import matplotlib" 2>/dev/null || {
  [ "$(id -u)" -eq 0 ] && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends python3 python3-matplotlib; } || true
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target pnsimp_experiment
mkdir -p bench/results
./build/bench/pnsimp_experiment --data ../shared/data --out bench/results/experiment.jsonl "$@"
"$PY" bench/make_results.py bench/results/experiment.jsonl docs
