#!/usr/bin/python3
# How long after Ctrl-C (SIGINT) a long pnsimp call from Python raises KeyboardInterrupt: a fresh
# interpreter per point runs simplify (a generated torus, default options), measure or tessellate
# (the torus at --factor), and gets
# SIGINT at each of several delays. Since the signal is seen at the next progress point, the
# longest interval between two progress calls over a whole call bounds the wait wherever the
# signal comes: that is measured first, by one uninterrupted run of each call. Then the time to
# the KeyboardInterrupt, and to the process's exit (which also waits for a fit's factorization
# that the cancel left running: sparse_cholesky.h). Debian's python3
# (it sees python3-numpy); the module from the build tree:
#   PYTHONPATH=build/python /usr/bin/python3 bench/python-interrupt.py [--faces 1000000] [--target F]
#       [--calls simplify,measure,tessellate] [--factor 16]
import argparse
import os
import platform
import signal
import subprocess
import sys
import time

CHILD = """
import sys, time, pnsimp
what, nu, target = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])  # target: faces, or tessellate's factor
a = pnsimp.shapes.torus(nu, nu // 2)
b = pnsimp.shapes.torus(nu - 8, nu // 2 - 4)
print("started", flush=True)
t = time.perf_counter()
longest = [0.0, 0.0, t]  # interval, at (s into the call), last call's time
def watch(fraction):
    now = time.perf_counter()
    if now - longest[2] > longest[0]:
        longest[0], longest[1] = now - longest[2], longest[2] - t
    longest[2] = now
    return True
progress = watch if len(sys.argv) > 4 else None
try:
    if what == "simplify":
        if target: pnsimp.simplify(a, faces=target, progress=progress)
        else: pnsimp.simplify(a, ratio=0.01, progress=progress)
    elif what == "tessellate":
        pnsimp.tessellate(a, target, progress=progress)
    else:
        pnsimp.measure(a, b, samples=20 * a.num_faces, progress=progress)
    watch(1.0)
    print("finished", time.perf_counter() - t, longest[0], longest[1], flush=True)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter() - t, flush=True)
"""


def one(what, nu, target, delay):
    """The outcome, the seconds from SIGINT to KeyboardInterrupt in the child, and to its exit."""
    # A background job of a non-interactive shell inherits SIGINT ignored, and Python then keeps
    # it so: the child gets the default back, so that Python installs its KeyboardInterrupt handler.
    p = subprocess.Popen([sys.executable, "-c", CHILD, what, str(nu), str(target)], stdout=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert p.stdout.readline().strip() == "started"
    time.sleep(delay)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out = p.stdout.readline().split()
    raised = time.perf_counter() - sent
    p.stdout.read()
    p.wait()
    return out[0], raised, time.perf_counter() - sent


def longest_interval(what, nu, target):
    out = subprocess.run([sys.executable, "-c", CHILD, what, str(nu), str(target), "watch"], capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[2]), float(out[3]), float(out[4])  # call's time, longest interval, its start


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--faces", type=int, default=1_000_000, help="faces of the generated torus (about)")
    ap.add_argument("--target", type=int, default=0,
                    help="simplify to this many faces (default: 1 %%); 60000, the fit's largest base, has its largest factorization")
    ap.add_argument("--delays", default="0.2,0.5,1,2,4,8,16", help="seconds into the call, comma-separated")
    ap.add_argument("--calls", default="simplify,measure,tessellate", help="which calls, comma-separated")
    ap.add_argument("--factor", type=int, default=16, help="tessellate's factor N (N² triangles per face of the torus)")
    a = ap.parse_args()
    calls = a.calls.split(",")
    arg = {"simplify": a.target, "measure": 0, "tessellate": a.factor}
    nu = int((a.faces) ** 0.5)  # torus(nu, nu/2) has nu² faces
    print(f"machine: {platform.node()}, {os.cpu_count()} cores, Python {platform.python_version()}; torus of {nu * nu} faces"
          f" simplified to {a.target or '1 %'}{' faces' if a.target else ''}, tessellated at N = {a.factor}")
    print(f"{'call':<10} {'whole call s':>12} {'longest interval between progress calls s':>42} {'from s':>7}")
    for what in calls:
        whole, gap, at = longest_interval(what, nu, arg[what])
        print(f"{what:<10} {whole:>12.2f} {gap:>42.3f} {at:>7.2f}", flush=True)
    print(f"{'call':<10} {'SIGINT at s':>11} {'outcome':<12} {'raised after s':>14} {'exit after s':>12}")
    for what in calls:
        for d in (float(x) for x in a.delays.split(",")):
            outcome, raised, exited = one(what, nu, arg[what], d)
            print(f"{what:<10} {d:>11.1f} {outcome:<12} {raised:>14.3f} {exited:>12.3f}", flush=True)


if __name__ == "__main__":
    main()
