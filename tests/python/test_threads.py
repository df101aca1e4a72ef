# The GIL is released during long calls: Python threads run beside them, calls from several
# threads give the serial results, and Ctrl-C stops a long call.
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import pnsimp


def test_two_threads_give_the_serial_outputs():
    inputs = [pnsimp.shapes.torus(96, 48), pnsimp.shapes.icosphere(5)]
    serial = [pnsimp.simplify(m, faces=500) for m in inputs]
    with ThreadPoolExecutor(max_workers=2) as pool:
        parallel = list(pool.map(lambda m: pnsimp.simplify(m, faces=500), inputs))
    for s, p in zip(serial, parallel):
        np.testing.assert_array_equal(s.mesh.vertices, p.mesh.vertices)  # bit for bit
        np.testing.assert_array_equal(s.mesh.faces, p.mesh.faces)
        np.testing.assert_array_equal(s.mesh.normals, p.mesh.normals)
        assert s.report["measured"] == p.report["measured"]


def test_a_python_thread_keeps_running_during_simplify():
    m = pnsimp.shapes.torus(256, 128)  # 65,536 faces: a call of about a second
    ticks = 0
    running = threading.Event()
    stop = threading.Event()

    def count():
        nonlocal ticks
        running.set()
        while not stop.is_set():
            ticks += 1

    t = threading.Thread(target=count)
    t.start()
    running.wait()
    before = ticks
    start = time.perf_counter()
    pnsimp.simplify(m, faces=2000)
    seconds = time.perf_counter() - start
    during = ticks - before
    stop.set()
    t.join()
    # With the GIL held for the whole call the counter could only move at the call's few
    # progress callbacks; released, it counts all through it (millions a second).
    assert seconds > 0.2 and during > 100000, (seconds, during)


def run_and_interrupt(code, after):
    """Runs `code` in a fresh interpreter, sends it SIGINT `after` seconds after it says
    "started", and returns (its stdout, seconds from the signal to its exit)."""
    env = dict(os.environ)
    p = subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE, text=True, env=env)
    assert p.stdout.readline().strip() == "started"
    time.sleep(after)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    return out, time.perf_counter() - sent


def test_ctrl_c_stops_a_long_simplify_with_keyboard_interrupt():
    out, latency = run_and_interrupt(
        """
        import time, pnsimp
        m = pnsimp.shapes.torus(1024, 512)  # a million faces: far longer than the test waits
        print("started", flush=True)
        t = time.perf_counter()
        try:
            pnsimp.simplify(m, faces=5000)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted after", time.perf_counter() - t)
        """,
        after=1.5,
    )
    assert out.startswith("interrupted after"), out
    print(f"simplify: exited {latency:.2f} s after SIGINT")  # the figure docs/python.md quotes


def test_ctrl_c_stops_a_long_measure():
    out, latency = run_and_interrupt(
        """
        import pnsimp
        a = pnsimp.shapes.torus(512, 256)
        b = pnsimp.shapes.torus(500, 250)
        print("started", flush=True)
        try:
            pnsimp.measure(a, b, samples=50_000_000)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted")
        """,
        after=1.0,
    )
    assert out.strip() == "interrupted", out
    print(f"measure: exited {latency:.2f} s after SIGINT")
