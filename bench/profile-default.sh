#!/usr/bin/env bash
# Where the default run's time goes: `pnsimp simplify IN -o OUT --ratio R` (defaults, output
# measured, as a user runs it) under perf (Debian linux-perf, installed here if missing), sampled
# at 299 Hz on every thread. Prints the stages' seconds from the run's own report, the wall and CPU
# time (CPU / wall: how many cores were busy on average), and the functions with the most samples;
# the same into bench/results/profile_default.txt, which bench/make_performance.py quotes in
# docs/performance.md.
#   bash bench/profile-default.sh [IN] [RATIO]   (default: the dragon of ../shared/data at 0.01)
set -euo pipefail
cd "$(dirname "$0")/.."
in=${1:-../shared/data/large/dragon_vrip.ply.gz}
ratio=${2:-0.01}
[ -f "$in" ] || { echo "profile-default: no input $in" >&2; exit 1; }
command -v perf >/dev/null || { bash scripts/install-deps.sh >/dev/null; apt-get install -y -q --no-install-recommends linux-perf >/dev/null; }
[ -x build/pnsimp ] || { cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build build -j2 --target pnsimp_cli; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
{
echo "machine: $(uname -n), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); commit $(git rev-parse --short HEAD)"
echo "run: pnsimp simplify $in -o OUT --ratio $ratio"
/usr/bin/time -f "%e %U %S %M" -o "$work/time" perf record -q -F 299 -o "$work/perf.data" -- \
  build/pnsimp simplify "$in" -o "$work/out.ply" --ratio "$ratio" --json > "$work/report.json" 2>/dev/null
read -r wall user sys rss < "$work/time"
/usr/bin/python3 - "$work/report.json" "$wall" "$user" "$sys" "$rss" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
wall, user, sys_, rss = float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
print(f"{r['input_faces']} -> {r['output_faces']} faces; wall {wall:.1f} s, CPU {user + sys_:.1f} s "
      f"({(user + sys_) / wall:.2f} cores busy on average), peak RSS {rss / 1024:.0f} MiB "
      f"({rss * 1024 / r['input_faces']:.0f} bytes per input face)")
print("stage seconds:", ", ".join(f"{k} {v:.2f}" for k, v in sorted(r["seconds"].items(), key=lambda kv: -kv[1]) if v >= 0.05))
PY
echo "functions (self time, share of all samples, top 15):"
perf report -i "$work/perf.data" --no-children --sort symbol --stdio -g none 2>/dev/null | grep -E '^ +[0-9]' | head -15 |
  /usr/bin/python3 -c '
import re, sys
for line in sys.stdin:
    line = re.sub(r" +- +- *$", "", line.rstrip()).replace("[.] ", "").replace("[k] ", "kernel: ")
    while re.search(r"<[^<>]*>", line):  # template arguments: the class and function names say enough
        line = re.sub(r"<[^<>]*>", "\x00", line)
    print(line.replace("\x00", "<>"))'
} | tee bench/results/profile_default.txt
