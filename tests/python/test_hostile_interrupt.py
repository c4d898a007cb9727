"""Ctrl-C during long curve and implicit calls (issue 13): KeyboardInterrupt within 0.5 s.
These ran in C++ with the GIL released and no poll, so SIGINT waited for the call's end (up to
40 s for a gradient of a long expression, over a minute for point_in_polygon and for welding
a soup of millions of corners).

Each call runs in one child process, SIGINT sent 0.3 s into it; every call is sized to take
over a second uninterrupted (1.2-2.4 s on this machine: length, intersect, point_in_polygon,
from_soup; the others several)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

_SCRIPT = textwrap.dedent(r"""
    import json, os, signal, threading, time
    # a Ctrl-C as in an interactive Python: a job started in the background (`cmd &`)
    # inherits SIGINT ignored, which Python then keeps, and a late Ctrl-C was lost there
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import numpy as np
    from lisse import curves, implicit
    rng = np.random.default_rng(0)
    long_sum = implicit.Function("+".join(["x*y"] * 100000), "xy")
    boxes = np.zeros((10**4, 2)), np.ones((10**4, 2))
    n = 200000
    spline = curves.BSpline(rng.normal(size=(n, 2)), curves.uniform_knots(n, 3), 3)
    x = np.linspace(0, 1, 50000)  # (1.5 s since the sweep; 20,000 took 0.6 s, close to 0.3)
    wave = lambda f: curves.BSpline(np.column_stack([x, f(300 * x)]), curves.uniform_knots(50000, 3), 3)
    sine, cosine = wave(np.sin), wave(np.cos)
    polygon, inside = rng.normal(size=(10**6, 2)), rng.normal(size=(10**4, 2))
    import lisse
    soup = rng.normal(size=(10**6, 3, 3))
    calls = {
        "Function.__call__": lambda: long_sum(np.zeros((10**5, 2))),
        "Function.interval": lambda: long_sum.interval(*boxes),
        "Function.gradient": lambda: long_sum.gradient(boxes[0]),
        "point_in_polygon": lambda: implicit.point_in_polygon(polygon, inside),
        "length": lambda: spline.length(),
        "closest_point": lambda: spline.closest_point(inside[:3000]),
        "intersect": lambda: curves.intersect(sine, cosine),
        "from_soup": lambda: lisse.from_soup(soup, tolerance=1e-3),
    }
    result = {}
    for name, call in calls.items():
        sent = []
        def interrupt():
            sent.append(time.perf_counter())
            os.kill(os.getpid(), signal.SIGINT)
        timer = threading.Timer(0.3, interrupt)
        t0 = time.perf_counter()
        timer.start()
        try:
            call()
            result[name] = {"finished": time.perf_counter() - t0}
            timer.join()
            time.sleep(0.5)
        except KeyboardInterrupt:
            result[name] = {"latency": time.perf_counter() - sent[-1]}
    print(json.dumps(result))
""")

NAMES = ["Function.__call__", "Function.interval", "Function.gradient", "point_in_polygon",
         "length", "closest_point", "intersect", "from_soup"]


@pytest.fixture(scope="module")
def interrupted():
    out = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("name", NAMES)
def test_ctrl_c_stops_long_curve_and_implicit_calls(interrupted, name):
    r = interrupted[name]
    assert "latency" in r, r          # it did not run to its end
    assert r["latency"] < 0.5, r
