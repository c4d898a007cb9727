"""Ctrl-C (SIGINT) during the long calls (issue 13): KeyboardInterrupt within 0.5 s, nothing
half-written; and the GIL stays released while C++ works. Subdivide and plans are covered in
test_hostile.py; here tessellate, closest point, big reads and writes.

Each call runs in a child process: once to time it, then again with SIGINT sent from a timer
a fifth of the way in; the child prints the latency from the signal to KeyboardInterrupt."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

_SCRIPT = textwrap.dedent(r"""
    import json, os, signal, sys, threading, time
    # a Ctrl-C as in an interactive Python: a job started in the background (`cmd &`)
    # inherits SIGINT ignored, which Python then keeps, and a late Ctrl-C was lost there
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import numpy as np
    import lisse
    tmp = sys.argv[1]
    torus = lisse.shapes.torus(32, 32)
    surface = lisse.SubdivisionSurface(torus)
    big = lisse.subdivide(lisse.shapes.torus(64, 64), levels=4)    # 1M faces, a 60 MB OBJ
    big_obj = os.path.join(tmp, "big.obj")
    lisse.write(big_obj, big)
    queries = np.random.default_rng(0).normal(size=(40000, 3))
    calls = {
        "tessellate": lambda: surface.tessellate(64),
        "closest_point": lambda: surface.closest_point(queries),
        "read": lambda: lisse.read(big_obj),
        "write": lambda: lisse.write(os.path.join(tmp, "out.obj"), big),
    }
    result = {}
    for name, call in calls.items():
        t0 = time.perf_counter()
        call()
        full = time.perf_counter() - t0
        if name == "write":
            os.remove(os.path.join(tmp, "out.obj"))
        sent = []
        def interrupt():
            sent.append(time.perf_counter())
            os.kill(os.getpid(), signal.SIGINT)
        threading.Timer(full / 5, interrupt).start()
        try:
            call()
            time.sleep(1.0)            # a late Ctrl-C is still raised at the next bytecode
            result[name] = {"full": full, "latency": None}
        except KeyboardInterrupt:
            result[name] = {"full": full, "latency": time.perf_counter() - sent[-1],
                            "files": sorted(os.listdir(tmp))}
    print(json.dumps(result))
""")


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("interrupt")
    out = subprocess.run([sys.executable, "-c", _SCRIPT, str(tmp)], capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("name", ["tessellate", "closest_point", "read", "write"])
def test_ctrl_c_stops_within_half_a_second(interrupted, name):
    r = interrupted[name]
    assert r["latency"] is not None, r
    assert r["latency"] < 0.5, r
    # it really stopped early: most of the call's work was left
    assert r["latency"] < 0.6 * r["full"] or r["latency"] < 0.1, r


def test_interrupted_write_leaves_no_file(interrupted):
    assert interrupted["write"]["files"] == ["big.obj"], interrupted["write"]


_GIL_SCRIPT = textwrap.dedent(r"""
    import sys, threading, time
    import numpy as np
    import lisse
    surface = lisse.SubdivisionSurface(lisse.shapes.torus(32, 32))
    ticks = []
    stop = threading.Event()
    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)
    calls = {  # each about 0.2 s or more on a quiet machine: over the 0.1 s that tells (< 0.7 GB)
        "subdivide": lambda: lisse.subdivide(lisse.shapes.torus(128, 128), levels=4),
        "tessellate": lambda: surface.tessellate(64),
        "closest_point": lambda: surface.closest_point(np.ones((40000, 3))),
    }
    for name, call in calls.items():
        ticks.clear(); stop.clear()
        t = threading.Thread(target=count); t.start()
        time.sleep(0.02)
        t0 = time.perf_counter(); call(); t1 = time.perf_counter()
        stop.set(); t.join()
        during = [x for x in ticks if t0 <= x <= t1]
        gaps = np.diff([t0] + during + [t1])
        print(name, t1 - t0, len(during), gaps.max())
""")


def test_gil_is_released_during_cpp_work():
    # a Python thread keeps running (about every millisecond) while each call works in C++
    out = subprocess.run([sys.executable, "-c", _GIL_SCRIPT], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    for line in out.stdout.strip().splitlines():
        name, duration, ticks, gap = line.split()
        duration, ticks, gap = float(duration), int(ticks), float(gap)
        assert duration > 0.1, line          # long enough to tell
        assert ticks > 0.2 * duration / 0.001 / 5, line
        assert gap < 0.5 * duration, line    # never blocked for the call's length
