#!/usr/bin/env bash
# pnsimp against gltfpack (meshoptimizer) on textured assets, at equal triangle counts: gltfpack
# simplifies first (-si R, attribute-aware -sv, no quantization), then pnsimp simplifies the same
# asset to the triangle count gltfpack reached; every output is measured against the input by
# `pnsimp measure` (geometry: symmetric RMS and Hausdorff; uv: deviation at the closest point,
# p90 and mean). gltfpack comes from npm for this benchmark only (never a run-time dependency).
#   bash bench/gltfpack-compare.sh [BUILD_DIR]      writes bench/results/gltfpack.jsonl
#   PNSIMP_FLAGS="--attribute-weight 0" bash bench/gltfpack-compare.sh    the same with other pnsimp options
# Python: Debian's /usr/bin/python3 (standard library only).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
pnsimp=$build/pnsimp
assets=$here/../shared/data/assets
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out=$here/bench/results/gltfpack.jsonl
[ -d "$assets" ] || { echo "no ../shared/data/assets: nothing to compare" >&2; exit 1; }
command -v npm >/dev/null || { echo "needs npm for gltfpack (Debian: apt-get install npm)" >&2; exit 1; }
if [ ! -x "$work/node_modules/.bin/gltfpack" ]; then
  (cd "$work" && npm install --silent --no-audit --no-fund gltfpack@0.21 >/dev/null)
fi
gltfpack=$work/node_modules/.bin/gltfpack

# The icosphere of the assets with a texture on its material (gltfpack keeps texture
# coordinates only for textured materials).
cp "$assets/ico4uv.obj" "$work/ico4uv_textured.obj"
/usr/bin/python3 - "$work" <<'PY'
import struct, sys, zlib
d = sys.argv[1]
def chunk(t, b): return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
raw = b"".join(b"\0" + b"".join(bytes((x * 4, y * 4, 128)) for x in range(64)) for y in range(64))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 64, 64, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open(d + "/grid.png", "wb").write(png)
open(d + "/ico4uv.mtl", "w").write("newmtl None\nKd 0.8 0.8 0.8\nmap_Kd grid.png\n")
PY
# Its normals are per face (flat shading: every edge a normal seam, which gltfpack keeps): left
# out, so that both simplifiers see a smooth sphere with its uv seams.
sed -i 's/^mtllib .*/mtllib ico4uv.mtl/; /^vn /d; s#\([0-9][0-9]*\)/\([0-9][0-9]*\)/[0-9][0-9]*#\1/\2#g' "$work/ico4uv_textured.obj"

: > "$out"
echo "machine: $(nproc) cores, $(uname -m); gltfpack $("$gltfpack" -v 2>&1 | head -1 | awk '{print $2}')" >&2
for input in "$assets/CesiumMilkTruck.glb" "$work/ico4uv_textured.obj"; do
  name=$(basename "$input")
  for ratio in 0.5 0.25; do
    # Triangles of the mesh primitives (each counted once, however many nodes draw it).
    faces=$("$gltfpack" -i "$input" -o "$work/gp.glb" -si "$ratio" -sv -noq -v | sed -n 's/^output: [0-9]* mesh primitives (\([0-9]*\) triangles.*/\1/p')
    # pnsimp reads the gltfpack output's scene flat; the input as gltfpack saw it, flattened too.
    "$pnsimp" simplify "$input" -o "$work/pn.glb" --faces "$faces" ${PNSIMP_FLAGS:-} --json 2>/dev/null |
      /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["output_faces"])' > "$work/pnsimp-pn4.faces"
    "$pnsimp" simplify "$input" -o "$work/qem.glb" --faces "$faces" --metric qem ${PNSIMP_FLAGS:-} --json 2>/dev/null |
      /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["output_faces"])' > "$work/pnsimp-qem.faces"
    for who in gltfpack pnsimp-qem pnsimp-pn4; do
      case $who in
        gltfpack) f=$work/gp.glb; extra="" ;;
        pnsimp-qem) f=$work/qem.glb; extra="" ;;
        pnsimp-pn4) f=$work/pn.glb; extra="--pn-factor-b 4" ;;
      esac
      got=$faces
      [ "$who" = gltfpack ] || got=$(cat "$work/$who.faces")
      "$pnsimp" measure "$input" "$f" $extra --samples 200000 --json 2>/dev/null |
        /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
uv = j.get("uv", {})
print(json.dumps({"asset": sys.argv[1], "ratio": float(sys.argv[2]), "who": sys.argv[3], "triangles": int(sys.argv[4]),
                  "rms_rel": j["symmetric"]["rms_rel"], "max_rel": j["symmetric"]["max_rel"],
                  "uv_p90": uv.get("p90"), "uv_mean": uv.get("mean")}))' "$name" "$ratio" "$who" "$got" >> "$out"
    done
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print("| asset | ratio | simplifier | triangles | RMS (% diag) | Hausdorff (% diag) | uv p90 | uv mean |")
print("|---|---:|---|---:|---:|---:|---:|---:|")
for r in rows:
    f = lambda x, s=1: "–" if x is None else f"{x * s:.4g}"
    print(f"| {r['asset']} | {r['ratio']} | {r['who']} | {r['triangles']} | {f(r['rms_rel'], 100)} | {f(r['max_rel'], 100)} | {f(r['uv_p90'])} | {f(r['uv_mean'])} |")
PY
