#!/usr/bin/env bash
# The comparison figures of README.md and docs/results.md (issue: pictures), one per mesh family:
# a closed scan, an open surface, a CAD part with sharp features (the crease rule on). Writes
# docs/img/figure_*.png and prints each figure's measured errors and time.
#   bash bench/make-figures.sh [DATA_DIR]   (default ../shared/data)
set -euo pipefail
cd "$(dirname "$0")/.."
DATA=${1:-../shared/data}
[ -d "$DATA" ] || { echo "make-figures: no data folder $DATA" >&2; exit 1; }
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2 --target pnsimp_cli
mkdir -p docs/img
fig() {  # name input faces [extra options]
  local name=$1 in=$2 faces=$3; shift 3
  /usr/bin/time -f "  %e s, %M KB peak" ./build/pnsimp figure "$DATA/$in" --faces "$faces" --panel-size 560x420 -q \
    -o "docs/img/figure_${name}.png" "$@"
}
fig bunny_closed_1000 scan/bunny_closed_pmp.off 1000
fig camelhead_1000 open/camelhead_igl.off 1000
fig fandisk_1000_crease40 cad/fandisk_c3d.obj 1000 --crease-angle 40 --view iso
