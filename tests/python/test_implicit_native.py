"""The implicit layer's C++ parts seen from Python: trees against brute force (locate,
neighbours on quadtrees, octrees and bintrees), the exact region area against Python's Fraction,
the 4-8 method's evaluation counts, the memory limit and Ctrl-C."""
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest

import lisse
from lisse import implicit as I
from conftest import ProgressRecorder


@pytest.fixture
def memory_limit():
    """Restores the process's memory limit after a test that sets it."""
    yield lisse.set_memory_limit
    lisse.set_memory_limit(None)


def random_image(rng, k, d):
    n = 2**k
    img = np.zeros((n,) * d, bool)
    for _ in range(6):
        lv = int(rng.integers(0, k))
        s = n >> lv
        o = rng.integers(0, 2**lv, d) * s
        img[tuple(slice(a, a + s) for a in o)] = rng.random() < 0.6
    img ^= rng.random(img.shape) < 0.03
    return img


def brute_neighbours(leaves, li, axis, side):
    """Leaves whose closed boxes touch leaf li's face with a positive overlap in the other axes."""
    _, lo, hi, _ = leaves[li]
    face = hi[axis] if side > 0 else lo[axis]
    out = []
    for j, (_, l, h, _) in enumerate(leaves):
        if j == li:
            continue
        touch = l[axis] == face if side > 0 else h[axis] == face
        if touch and all(l[a] < hi[a] and h[a] > lo[a] for a in range(len(lo)) if a != axis):
            out.append(j)
    return out


@pytest.mark.parametrize("kind,d,k,level", [(I.Quadtree, 2, 5, 5), (I.Quadtree, 3, 3, 3),
                                            (I.Bintree, 2, 4, 8), (I.Bintree, 3, 3, 9)])
def test_tree_locate_and_neighbours_against_brute_force(kind, d, k, level):
    rng = np.random.default_rng(5)
    n = 2**k
    for _ in range(4):
        img = random_image(rng, k, d)
        t = kind.from_image(img)
        np.testing.assert_array_equal(t.to_image(level), img)
        leaves = t.leaves()
        for li in range(len(leaves)):
            for axis in range(d):
                for side in (-1, 1):
                    assert t.neighbours(li, axis, side) == brute_neighbours(leaves, li, axis, side)
        for p in rng.random((50, d)):
            sym, lo, hi, _ = t.locate(p)
            assert (lo <= p).all() and (p < hi).all()
            assert (sym == "B") == img[tuple((p * n).astype(int))]
        # the upper faces belong to the upper cells, the box's upper face to the last cell
        assert t.locate(np.ones(d)) is not None and t.locate(np.full(d, 1.5)) is None
        assert t.locate(np.full(d, np.nan)) is None


def test_tree_from_df_errors_and_depth_bound():
    with pytest.raises(ValueError, match="unknown symbol 'Q' at position 2"):
        I.Quadtree("GBQWW")
    with pytest.raises(ValueError, match="truncated"):
        I.Quadtree("GBW")
    with pytest.raises(ValueError, match="trailing symbols after position 1"):
        I.Quadtree("BW")
    with pytest.raises(ValueError, match="deeper than 40"):
        I.Quadtree("G" * 41 + "B" + "WWW" * 41)
    with pytest.raises(ValueError, match="dims"):
        I.Quadtree("B", dims=4)


def test_deep_thin_tree_is_answered_without_visiting_every_leaf():
    # a staircase of 40 levels (the deepest allowed): locate and neighbours walk one path
    t = I.Quadtree("G" * 40 + "B" + "WWW" * 40)
    assert len(t.leaves()) == 1 + 3 * 40
    sym, lo, hi, level = t.locate([0.0, 0.0])
    assert sym == "B" and level == 40 and hi[0] == 2.0**-40
    assert t.neighbours(0, 0, 1) == [1]


def test_region_area_is_the_exact_sum_of_the_float_cells():
    # a box whose lattice is not exact in binary: the float cells are what the oracle proved
    f = I.Function("x^2 + 2*y^2 - 0.7", "xy")
    box = (-0.93, 1.1, -0.77, 0.81)
    r = I.region(f, box, depth=7)

    def exact(cells):
        return sum((Fraction(x1) - Fraction(x0)) * (Fraction(y1) - Fraction(y0))
                   for x0, x1, y0, y1 in cells)

    lo, hi = exact(r.inside), exact(r.inside) + exact(r.boundary)
    a, b = r.area_bounds
    assert Fraction(a) <= lo and Fraction(np.nextafter(a, np.inf)) > lo
    assert Fraction(b) >= hi and Fraction(np.nextafter(b, -np.inf)) < hi
    area = np.pi * 0.7 / np.sqrt(2)
    assert a < area < b


def test_region_classify_matches_the_cells():
    r = I.region("x^2 + y^2 - 1", (-1.5, 1.5, -1.5, 1.5), depth=6)
    rng = np.random.default_rng(3)
    p = rng.uniform(-1.6, 1.6, (2000, 2))
    c = r.classify(p)
    for cells, want in ((r.inside, -1), (r.outside, 1)):
        hit = ((p[:, None, 0] >= cells[None, :, 0]) & (p[:, None, 0] < cells[None, :, 1]) &
               (p[:, None, 1] >= cells[None, :, 2]) & (p[:, None, 1] < cells[None, :, 3])).any(1)
        assert (c[hit] == want).all()
    out = (np.abs(p) > 1.5).any(1)
    assert (c[out] == 0).all()
    with pytest.raises(ValueError, match="points"):
        r.classify(np.zeros((3, 3)))


def test_four_eight_evaluates_less_than_uniform():
    f = I.Function("x^2 + y^2 - 1", "xy")
    for depth in (6, 8, 10):
        u = I.curve(f, (-1.5, 1.5, -1.5, 1.5), method="uniform", depth=depth).stats
        q = I.curve(f, (-1.5, 1.5, -1.5, 1.5), method="four-eight", depth=depth).stats
        assert q["point_evaluations"] + q["interval_evaluations"] < u["point_evaluations"]


def test_four_eight_is_conforming():
    r = I.curve("(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5", (-1.8, 1.8, -1.8, 1.8),
                method="four-eight", depth=6)
    tri = r.triangles
    # conforming (no hanging vertex): every edge is shared by two triangles, or lies on the box
    ij = np.rint((tri + 1.8) / 3.6 * 64).astype(np.int64)
    key = ij[..., 0] * 65 + ij[..., 1]
    e = np.sort(np.concatenate([key[:, [0, 1]], key[:, [1, 2]], key[:, [2, 0]]]), axis=1)
    edges, counts = np.unique(e, axis=0, return_counts=True)
    assert counts.max() == 2
    once = edges[counts == 1]
    a, b = np.divmod(once, 65)  # (I, J) of both ends
    on_box = ((a == 0).all(1) | (a == 64).all(1) | (b == 0).all(1) | (b == 64).all(1))
    assert on_box.all()
    u, v = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    area = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum() / 2
    assert np.isclose(area, 3.6**2)


def test_memory_limit_applies_to_curves_and_trees(memory_limit):
    memory_limit(10**6)
    for call in (lambda: I.curve("x^2 + y^2 - 1", (-1, 1, -1, 1), method="uniform", depth=10),
                 lambda: I.curve("sin(40*x) - y", (-1, 1, -1, 1), method="interval", depth=14),
                 lambda: I.curve("sin(40*x) - y", (-1, 1, -1, 1), method="four-eight", depth=14),
                 lambda: I.Quadtree("B").to_image(12)):
        with pytest.raises(lisse.MemoryLimitError, match="more than the memory limit"):
            call()


_INTERRUPT_SCRIPT = r"""
import os, signal, threading, time
# a Ctrl-C as in an interactive Python: a job started in the background (`cmd &`)
# inherits SIGINT ignored, which Python then keeps, and a late Ctrl-C was lost there
signal.signal(signal.SIGINT, signal.default_int_handler)
from lisse import implicit as I
g = "sin(3*x)*cos(3*y) + sin(3*y)*cos(3*z) + sin(3*z)*cos(3*x)"
w = "sin(20*x)*cos(20*y) - 0.1"
calls = [lambda: I.surface(g, (-3, 3) * 3, resolution=640),
         lambda: I.surface(g, (-3, 3) * 3, method="interval", resolution=1024),
         lambda: I.curve(w, (-3, 3, -3, 3), method="uniform", depth=13),
         lambda: I.curve(w, (-3, 3, -3, 3), method="four-eight", depth=13),
         lambda: I.region(w, (-3, 3, -3, 3), depth=15)]
sent = []
def interrupt():
    sent.append(time.perf_counter())
    os.kill(os.getpid(), signal.SIGINT)
for call in calls:
    threading.Timer(0.3, interrupt).start()
    try:
        call()
        print("finished")
    except KeyboardInterrupt:
        print("interrupted", time.perf_counter() - sent[-1])
    time.sleep(0.05)
"""


def test_ctrl_c_stops_implicit_surface_curve_and_region():
    out = subprocess.run([sys.executable, "-c", _INTERRUPT_SCRIPT], capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split("\n")[:5]
    for line in lines:
        word, *after = line.split()
        assert word == "interrupted", out.stdout
        assert float(after[0]) < 0.5, out.stdout


@pytest.mark.parametrize("call", [
    lambda p: I.surface("x^2 + y^2 + z^2 - 1", resolution=160, progress=p),
    lambda p: I.surface("x^2 + y^2 + z^2 - 1", method="interval", resolution=160, progress=p),
    lambda p: I.curve("x^2 + y^2 - 1", (-2, 2, -2, 2), method="uniform", depth=11, progress=p),
    lambda p: I.curve("x^2 + y^2 - 1", (-2, 2, -2, 2), method="interval", depth=12, progress=p),
    lambda p: I.curve("x^2 + y^2 - 1", (-2, 2, -2, 2), method="four-eight", depth=12,
                      progress=p),
    lambda p: I.region("x^2 + y^2 - 1", (-2, 2, -2, 2), depth=12, progress=p),
])
def test_progress_reports_are_monotone_and_end_at_total(call):
    r = ProgressRecorder()
    call(r)
    r.check()

    def fail(done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        call(fail)
    with pytest.raises(TypeError, match="progress"):
        call("yes")
