#!/usr/bin/env bash
# README command 1: install dependencies, build, and run the demo on a built-in shape.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
./build/pnsimp demo
