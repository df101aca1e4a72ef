#!/usr/bin/env bash
# Times the default of two pnsimp binaries (before and after a change) on the test data, as
# docs/measurements.md ("The adaptive default") reports: `pnsimp simplify IN -o OUT --faces K -q`,
# the two binaries alternating, each run twice; prints mesh, K, old and new seconds (the lower of
# two runs each) and their ratio. Run on an otherwise idle machine.
#   bash bench/time-default.sh OLD_BINARY NEW_BINARY      (data: $PNSIMP_DATA, else ../shared/data)
set -euo pipefail
[ $# -eq 2 ] || { sed -n '2,6p' "$0"; exit 2; }
OLD=$1 NEW=$2 D=${PNSIMP_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ms() {  # milliseconds of one run
    local s e
    s=$(date +%s%N)
    "$1" simplify "$2" -o "$tmp/out.ply" --faces "$3" -q >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
    e=$(date +%s%N)
    rm -f "$tmp/out.ply"
    echo $(( (e - s) / 1000000 ))
}
for m in scan/bunny_closed_pmp.off scan/armadillo_igl.obj scan/camel_cgal.off scan/homer_c3d.obj open/face_igl.obj \
         open/beetle_alt_c3d.obj cad/fandisk_c3d.obj cad/rocker_arm_c3d.obj cad/turbine_cgal.off \
         cad/featuretype_trimesh.stl dirty/teapot_c3d.obj dirty/dragon_vrip_res4.ply.gz; do
    for F in 1000 3000; do
        o1=$(ms "$OLD" "$D/$m" $F); n1=$(ms "$NEW" "$D/$m" $F)
        o2=$(ms "$OLD" "$D/$m" $F); n2=$(ms "$NEW" "$D/$m" $F)
        awk -v m="$m" -v f=$F -v o1=$o1 -v o2=$o2 -v n1=$n1 -v n2=$n2 'BEGIN {
            o = (o1 < o2 ? o1 : o2) / 1000; n = (n1 < n2 ? n1 : n2) / 1000
            printf "%-28s %5d %7.2f %7.2f %6.2f\n", m, f, o, n, n / o }'
    done
done
