#!/usr/bin/python3
# pnsimp.dask.simplify_file against pnsimp's own run on this machine's threads, alternating, on
# one input: wall time of each (read, simplify, write, as a user runs it), whether the outputs are
# the same bytes, and the RMS of each. The cluster is a LocalCluster of --workers processes of one
# thread each, started once before the runs (its start-up time is printed apart). Debian's python3
# (it sees python3-numpy and python3-distributed); the module from the build tree:
#   PYTHONPATH=build/python /usr/bin/python3 bench/dask-tiles.py IN [--ratio 0.01] [--runs 2] [--workers 2]
# IN may be gen:torus:FACES (a generated torus of about that many faces).
import argparse
import hashlib
import math
import os
import platform
import tempfile
import time

import pnsimp
import pnsimp.dask
from distributed import Client, LocalCluster


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("input")
    ap.add_argument("--ratio", type=float, default=0.01)
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="pnsimp-dask-bench-") as tmp:
        path = a.input
        if path.startswith("gen:torus:"):
            faces = int(path.split(":")[2])
            nv = max(3, int(math.sqrt(faces / 8)))
            path = os.path.join(tmp, "torus.ply")
            pnsimp.write(path, pnsimp.shapes.torus(4 * nv, nv))
        print(f"input {a.input}: {pnsimp.read(path).num_faces} faces, ratio {a.ratio}; {platform.node()}, {os.cpu_count()} cores")
        t = time.perf_counter()
        with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(
            cluster
        ) as client:
            print(f"LocalCluster of {a.workers} processes up in {time.perf_counter() - t:.2f} s")
            for run in range(a.runs):
                t = time.perf_counter()
                r = pnsimp.simplify(pnsimp.read(path), ratio=a.ratio)
                pnsimp.write(os.path.join(tmp, "local.ply"), r.mesh)
                local_s, local_rms = time.perf_counter() - t, r.report["measured"]["rms_rel"]
                t = time.perf_counter()
                rep = pnsimp.dask.simplify_file(path, os.path.join(tmp, "dask.ply"), ratio=a.ratio, client=client, folder=tmp)
                dask_s, dask_rms = time.perf_counter() - t, rep["measured"]["rms_rel"]
                same = digest(os.path.join(tmp, "local.ply")) == digest(os.path.join(tmp, "dask.ply"))
                print(
                    f"run {run + 1}: threads {local_s:.2f} s (RMS {100 * local_rms:.5f} %), "
                    f"dask {dask_s:.2f} s (RMS {100 * dask_rms:.5f} %), same bytes: {same}"
                )


if __name__ == "__main__":
    main()
