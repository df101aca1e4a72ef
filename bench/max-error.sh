#!/usr/bin/env bash
# The error-bounded search's cost (the speed issue's target: `--max-error E` at most 3x the time of
# a run to the face count it finds): for each mesh and bound E (a fraction of the diagonal),
#   NEW simplify IN -o OUT --max-error E --json   (its faces K, probes, seconds)
#   NEW simplify IN -o OUT --faces K               (seconds)
#   OLD simplify IN -o OUT --max-error E --json   (if OLD is given: faces, probes, seconds)
# alternating, as a user runs them (defaults, output measured), each timed once; prints the
# machine and commit, then one line each (bench/run.sh keeps it in bench/results/max_error.txt
# for docs/performance.md). Run on an otherwise idle machine.
#   bash bench/max-error.sh NEW_BINARY [OLD_BINARY]      (data: $PNSIMP_DATA, else ../shared/data;
#                                                         meshes: $MESHES, bounds: $BOUNDS, else below)
set -euo pipefail
[ $# -ge 1 ] || { sed -n '2,10p' "$0"; exit 2; }
NEW=$1 OLD=${2:-} D=${PNSIMP_DATA:-../shared/data}
PY=/usr/bin/python3  # Debian's python3 (json is all it needs)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# seconds, faces, probes of one run: a bounded run reports them in its --json
bounded() {
    local s e
    s=$(date +%s%N)
    "$1" simplify "$2" -o "$tmp/out.ply" --max-error "$3" --json > "$tmp/r.json" 2>/dev/null || { echo "failed: $*" >&2; exit 1; }
    e=$(date +%s%N)
    "$PY" -c "import json,sys; j=json.load(open(sys.argv[1])); b=j['measured']['bound']; \
print('%.2f %d %d' % ((int(sys.argv[2]) - int(sys.argv[3])) / 1e9, j['output_faces'], b['probes']))" "$tmp/r.json" "$e" "$s"
}
plain() {
    local s e
    s=$(date +%s%N)
    "$1" simplify "$2" -o "$tmp/out.ply" --faces "$3" -q >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
    e=$(date +%s%N)
    awk -v t=$(( e - s )) 'BEGIN { printf "%.2f\n", t / 1e9 }'
}
echo "machine: $(hostname), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //');" \
     "commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
printf "%-30s %7s | %8s %6s %6s | %8s | %6s | %8s %6s %6s\n" mesh E "bound s" faces probes "faces s" ratio "old s" faces probes
for m in ${MESHES:-scan/bunny_closed_pmp.off scan/armadillo_igl.obj cad/fandisk_c3d.obj open/face_igl.obj}; do
    for E in ${BOUNDS:-0.002 0.005 0.01 0.02}; do
        read -r bs bf bp < <(bounded "$NEW" "$D/$m" $E)
        ps=$(plain "$NEW" "$D/$m" "$bf")
        old="-"
        [ -n "$OLD" ] && old=$(bounded "$OLD" "$D/$m" $E)
        printf "%-30s %7s | %8s %6s %6s | %8s | %6.2f | %s\n" "$m" $E "$bs" "$bf" "$bp" "$ps" \
            "$(awk -v a="$bs" -v b="$ps" 'BEGIN { print a / b }')" "$old"
    done
done
