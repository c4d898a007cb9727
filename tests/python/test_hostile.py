"""Hostile input through the public API: each case once crashed, hung, allocated gigabytes,
answered wrongly or raised a raw binding error (issue 13). Now each gives lisse's own exception,
naming the file, line, column or argument."""
from __future__ import annotations

import os
import resource
import subprocess
import sys
import threading

import numpy as np
import pytest

import lisse
from lisse import implicit as I
from lisse import shapes
from lisse.cli import main


def _peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@pytest.fixture
def memory_limit():
    """Restores the process's memory limit after a test that sets it."""
    yield lisse.set_memory_limit
    lisse.set_memory_limit(None)


# ---- files ------------------------------------------------------------------------------------

def test_obj_tag_counts_that_overflow(tmp_path):
    path = tmp_path / "t.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
                    "t x 2/9223372036854775807/9223372036854775807\n")
    with pytest.raises(OSError, match=r"t\.obj:5: tag 'x'"):
        lisse.read(str(path))
    assert main(["info", str(path)]) == 1


@pytest.mark.parametrize("count", [100_000_000, 2_147_483_647])
def test_ply_header_counts_checked_before_allocating(tmp_path, count):
    path = tmp_path / "h.ply"
    path.write_bytes(b"ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\n"
                     b"property float y\nproperty float z\nend_header\n0 0 0\n" % count)
    assert path.stat().st_size < 200
    before = _peak_rss_mb()
    with pytest.raises(OSError, match=r"h\.ply: the header declares %d 'vertex'" % count):
        lisse.read(str(path))
    assert _peak_rss_mb() - before < 200  # was 2.3 GB (and a 51 GB request)


def test_binary_ply_off_and_stl_counts(tmp_path):
    ply = tmp_path / "b.ply"
    ply.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
                    b"property double x\nproperty double y\nproperty double z\nend_header\n"
                    + bytes(24))
    with pytest.raises(OSError, match="body has 24 bytes"):
        lisse.read(str(ply))
    off = tmp_path / "c.off"
    off.write_text("OFF\n2000000000 2000000000 0\n0 0 0\n")
    before = _peak_rss_mb()
    with pytest.raises(OSError, match=r"c\.off:3: unexpected end of file: expected 2000000000 "
                                      r"vertices, found 1"):
        lisse.read(str(off))
    assert _peak_rss_mb() - before < 200
    stl = tmp_path / "c.stl"
    stl.write_bytes(bytes(80) + (2**31 - 1).to_bytes(4, "little") + bytes(50))
    with pytest.raises(OSError, match="truncated binary STL"):
        lisse.read(str(stl))


def test_non_utf8_bytes_keep_file_and_line(tmp_path):
    obj = tmp_path / "u.obj"
    obj.write_bytes(b"v 0 0 0\nv 1 0 \xff\xfe\n")
    with pytest.raises(OSError, match=r"u\.obj:2: bad vertex coordinate '\\xff\\xfe'"):
        lisse.read(str(obj))
    ply = tmp_path / "u.ply"
    ply.write_bytes(b"ply\nformat ascii 1.0\n\xc3(bad\nend_header\n")
    with pytest.raises(OSError, match=r"u\.ply:3: unknown header line"):
        lisse.read(str(ply))
    tag = tmp_path / "t.obj"
    tag.write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt creasemethod 0/0/1 \xe9\n")
    with pytest.raises(OSError, match=r"t\.obj:5: creasemethod '\\xe9'"):
        lisse.read(str(tag))


def test_reading_is_bounded_by_the_memory_limit(tmp_path, memory_limit):
    path = tmp_path / "big.obj"
    lisse.write(str(path), shapes.torus(40, 40))
    memory_limit(1000)
    with pytest.raises(lisse.MemoryLimitError, match="reading '.*big.obj' needs about"):
        lisse.read(str(path))


# ---- expressions ------------------------------------------------------------------------------

DEEP = ["(" * 10000 + "x" + ")" * 10000, "-" * 10000 + "x", "x" + "^x" * 10000,
        "sqrt(" * 10000 + "x" + ")" * 10000]


@pytest.mark.parametrize("text", DEEP, ids=["parens", "signs", "powers", "calls"])
def test_expression_nesting_is_bounded(text):
    with pytest.raises(ValueError, match="nested too deeply .* at column"):
        I.Function(text, "xy")


def test_expression_nesting_on_a_small_thread_stack():
    results = []

    def run():
        for text in DEEP[:2] + ["(" * 3000 + "x" + ")" * 3000]:
            try:
                I.Function(text, "xy")
                results.append("compiled")
            except ValueError as exc:
                results.append("nested too deeply" in str(exc))

    old = threading.stack_size(256 << 10)
    try:
        t = threading.Thread(target=run)
        t.start()
        t.join()
    finally:
        threading.stack_size(old)
    assert results == [True, True, True]
    assert I.Function("(" * 300 + "x" + ")" * 300, "xy")([[2.0, 0.0]])[0] == 2.0


def test_expression_errors_survive_any_text():
    with pytest.raises(ValueError, match="column 5"):
        I.Function("x + \u00e9", "xy")  # a multi-byte letter the parser stops inside
    with pytest.raises(ValueError, match="expression: .*column 5"):
        I.Function("x + \udcff", "xy")  # a lone surrogate (os.fsdecode of a bad byte)


# ---- numbers ----------------------------------------------------------------------------------

def test_indices_are_checked_at_full_width():
    surf = lisse.SubdivisionSurface(shapes.cube())
    for faces in (np.array([2**32 + 3]), np.array([2**63 - 1], np.int64),
                  np.array([2**64 - 1], np.uint64), np.array([-(2**32) + 3])):
        with pytest.raises(ValueError, match="out of range"):
            surf.evaluate(faces, [[0.3, 0.6]])
    assert surf.evaluate(np.array([3], np.uint64), [[0.3, 0.6]]).positions.shape == (1, 3)
    with pytest.raises(ValueError, match="int32"):
        lisse.from_soup(np.zeros((3, 3)), face_sizes=[2**32 + 3])
    with pytest.raises(ValueError, match="level"):
        surf.limit_points(2**40)
    m = shapes.cube()
    with pytest.raises(ValueError, match="int32|out of range"):
        m.set_vertex_sharpness([2**32], 1.0)


def test_pow_interval_contains_point_values_at_negative_bases():
    f = I.Function("x^y", "xy")
    lo, hi = f.interval([[-2, -2]], [[2, 2]])
    assert f([[-2, 1]])[0] == -2.0
    assert lo[0] <= -2.0 and hi[0] >= 4.0


# ---- arguments --------------------------------------------------------------------------------

def test_arguments_get_lisse_messages_not_binding_errors():
    cube = shapes.cube()
    with pytest.raises(ValueError, match="levels: 1099511627776 is more than"):
        lisse.subdivide(cube, levels=2**40)
    with pytest.raises(ValueError, match="scheme: unknown value 3; accepted: 'catmull-clark'"):
        lisse.subdivide(cube, scheme=3)  # (None is the default: the mesh's own scheme)
    with pytest.raises(ValueError, match="backend: expected one of"):
        lisse.subdivide(cube, backend=None)
    with pytest.raises(ValueError, match="levels"):
        lisse.SubdivisionPlan(cube, levels=2**40)
    with pytest.raises(ValueError, match="max_memory"):
        lisse.subdivide(cube, max_memory="lots")
    with pytest.raises(lisse.MemoryLimitError):  # huge, but few enough levels for the kernel
        lisse.subdivide(cube, levels=40)


# ---- the memory policy ------------------------------------------------------------------------

def test_one_memory_limit(memory_limit):
    default = lisse.get_memory_limit()
    page, pages = os.sysconf("SC_PAGE_SIZE"), os.sysconf("SC_PHYS_PAGES")
    if "LISSE_MEMORY_LIMIT" not in os.environ:
        assert default == page * pages // 10 * 8
    memory_limit(10**6)
    assert lisse.get_memory_limit() == 10**6
    torus = shapes.torus(32, 32)
    for call in (lambda: lisse.subdivide(torus, levels=3),
                 lambda: lisse.SubdivisionPlan(torus, levels=3),
                 lambda: lisse.subdivide(torus, "doo-sabin", levels=3),
                 lambda: I.surface("x^2 + y^2 + z^2 - 1", resolution=200),
                 lambda: lisse.SubdivisionSurface(torus).tessellate(64)):
        with pytest.raises(lisse.MemoryLimitError,
                           match=r"needs about .*, more than the memory limit of 1000000 bytes") as e:
            call()
        assert isinstance(e.value, MemoryError) and isinstance(e.value, ValueError)
    # max_memory= overrides the limit for one call, both ways
    assert lisse.subdivide(torus, levels=1, max_memory=10**9).n_faces == 4 * torus.n_faces
    memory_limit(None)
    assert lisse.get_memory_limit() == default
    with pytest.raises(ValueError, match="max_memory"):
        lisse.subdivide(torus, levels=2, max_memory=1000)
    with pytest.raises(ValueError, match="nbytes"):
        lisse.set_memory_limit(-1)


@pytest.mark.parametrize("value,expected", [("1M", 1 << 20), ("4096", 4096), ("3G", 3 << 30)])
def test_memory_limit_from_the_environment(value, expected):
    out = subprocess.run([sys.executable, "-c", "import lisse; print(lisse.get_memory_limit())"],
                         env=dict(os.environ, LISSE_MEMORY_LIMIT=value), capture_output=True,
                         text=True, check=True).stdout
    assert int(out) == expected
    bad = subprocess.run([sys.executable, "-c", "import lisse; lisse.get_memory_limit()"],
                         env=dict(os.environ, LISSE_MEMORY_LIMIT="lots"), capture_output=True,
                         text=True)
    assert bad.returncode != 0 and "LISSE_MEMORY_LIMIT" in bad.stderr


# ---- the command line -------------------------------------------------------------------------

def test_cli_refuses_cleanly(tmp_path, capsys):
    cube = tmp_path / "cube.obj"
    lisse.write(str(cube), shapes.cube())
    assert main(["limit", str(cube), "-o", str(tmp_path / "l.obj"), "--rate", "100000"]) == 1
    err = capsys.readouterr().err
    assert "lisse limit: error: tessellate at rate 100000 needs about" in err
    assert "Traceback" not in err and not (tmp_path / "l.obj").exists()
    target = tmp_path / "no" / "such" / "x.obj"
    assert main(["convert", str(cube), str(target)]) == 1
    err = capsys.readouterr().err
    assert f"cannot open '{target}' for writing" in err and ".tmp-" not in err
    assert main(["subdivide", str(cube), "-o", str(tmp_path / "s.obj"), "--levels", "40"]) == 1
    assert "memory limit" in capsys.readouterr().err


def test_non_utf8_in_warnings_tags_and_paths(tmp_path):
    obj = tmp_path / "w.obj"
    obj.write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\xffstatement 1\nt \xe9dit 0/0/0\n")
    with pytest.warns(UserWarning) as caught:
        m = lisse.read(str(obj))
    assert any("'\\xffstatement'" in str(w.message) for w in caught), [str(w.message) for w in caught]
    assert m.unknown_tags == ["t \\xe9dit 0/0/0"]
    # a file name with an undecodable byte (os.fsdecode gives a lone surrogate)
    odd = os.fsdecode(bytes(tmp_path) + b"/odd\xff.obj")
    lisse.write(odd, shapes.cube())
    assert lisse.read(odd).n_faces == 6
    with pytest.warns(UserWarning):
        assert lisse.read(tmp_path / "w.obj").n_faces == 1  # os.PathLike too
    with pytest.raises(TypeError, match="path: expected str, bytes or os.PathLike"):
        lisse.read(42)


# ---- Ctrl-C -----------------------------------------------------------------------------------

_INTERRUPT_SCRIPT = r"""
import os, signal, sys, threading, time
# a Ctrl-C as in an interactive Python: a job started in the background (`cmd &`)
# inherits SIGINT ignored, which Python then keeps, and a late Ctrl-C was lost there
signal.signal(signal.SIGINT, signal.default_int_handler)
import lisse
m = lisse.shapes.torus(64, 64)
t0 = time.perf_counter()
lisse.subdivide(m, levels=4)                 # the uninterrupted call, for comparison
full = time.perf_counter() - t0
sent = []
def interrupt():
    sent.append(time.perf_counter())
    os.kill(os.getpid(), signal.SIGINT)
for call in (lambda: lisse.subdivide(m, levels=4), lambda: lisse.SubdivisionPlan(m, levels=4)):
    threading.Timer(full / 10, interrupt).start()
    t0 = time.perf_counter()
    try:
        call()
        print("finished", full)
    except KeyboardInterrupt:
        print("interrupted", full, time.perf_counter() - sent[-1])
    time.sleep(0.05)
"""


def test_ctrl_c_stops_subdivide_and_plans():
    out = subprocess.run([sys.executable, "-c", _INTERRUPT_SCRIPT], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split("\n")[:2]
    for line in lines:
        word, full, *after = line.split()
        assert word == "interrupted", out.stdout
        # stopped well before the call would have ended (it had 90 % of its work left)
        assert float(after[0]) < 0.5 * float(full), out.stdout


# ---- the API sweep's findings (fuzz/api_sweep.py) ----------------------------------------------

def test_non_mesh_arguments_get_lisse_words(tmp_path):
    for bad in (None, 3, "cube.obj", np.zeros((4, 3))):
        with pytest.raises(TypeError, match="mesh: expected a lisse.Mesh, got"):
            lisse.triangulate(bad)
        with pytest.raises(TypeError, match="mesh: expected a lisse.Mesh, got"):
            lisse.to_soup(bad)
        with pytest.raises(TypeError, match="mesh: expected a lisse.Mesh, got"):
            lisse.write(str(tmp_path / "x.obj"), bad)
    with pytest.raises(TypeError, match="path: expected str, bytes or os.PathLike, got NoneType"):
        lisse.read(None)
    with pytest.raises(TypeError, match="path: expected str, bytes or os.PathLike, got NoneType"):
        lisse.write(None, shapes.cube())
    for bad in (None, "yes", 2, 1.5):
        with pytest.raises(TypeError, match="binary: expected True or False"):
            lisse.write(str(tmp_path / "x.ply"), shapes.cube(), bad)
    assert not list(tmp_path.iterdir())  # nothing was written by the refused calls


def test_none_for_mesh_arrays_is_refused_in_lisse_words():
    m = shapes.cube()
    with pytest.raises(ValueError, match="points"):
        lisse.Mesh(None, [[0, 1, 2]])
    with pytest.raises(ValueError, match="edges"):
        m.set_edge_sharpness(None, 1.0)
    with pytest.raises(ValueError):
        m.set_vertex_sharpness(None, 1.0)
    with pytest.raises(ValueError):
        m.set_vertex_sharpness([0], None)


@pytest.mark.parametrize("bad", [2**32 + 3, 2**63, -2**63 - 1, 1.5, float("nan"), None, "0"])
def test_scalar_arguments_are_checked_at_full_width(bad):
    m = shapes.cube()
    with pytest.raises(ValueError, match=r"^a: expected an integer"):
        m.find_edge(bad, 1)
    if not isinstance(bad, (int, float)) or bad != bad:  # None, "0", NaN (1.5 degrees is fine)
        with pytest.raises(ValueError, match=r"^degrees: expected a finite number"):
            m.crease_by_angle(bad)
    c = lisse.curves.Bezier([[0, 0], [1, 2], [2, 0]])
    with pytest.raises(ValueError, match=r"^times: expected an integer"):
        c.elevate(bad)
    with pytest.raises(ValueError, match=r"^degree: expected an integer"):
        lisse.curves.BSpline([[0, 0], [1, 2], [2, 0], [3, 1]], [0, 0, 0, .5, 1, 1, 1], bad)
    with pytest.raises(ValueError, match=r"^max_depth: expected an integer"):
        lisse.curves.intersect(c, c, max_depth=bad)
    if not isinstance(bad, int) or not 1 <= bad <= 2**62:  # a size_t budget: 2**32 + 3 is valid
        with pytest.raises(ValueError, match=r"^max_points: expected an integer"):
            lisse.svg.flatten_path(lisse.svg.parse_path("M 0 0 L 1 1"), 1e-3, max_points=bad)
    sphere = lisse.surfaces.nurbs_sphere()
    with pytest.raises(ValueError, match=r"^max_depth: expected an integer"):
        lisse.surfaces.tessellate_48(sphere, 1e-2, max_depth=bad)
    with pytest.raises(ValueError, match=r"^nu: expected an integer"):
        lisse.surfaces.tessellate(sphere, nu=bad)
    if not isinstance(bad, int) or bad < 0:  # any count of steps is valid (its parity matters)
        with pytest.raises(ValueError, match=r"^sqrt3_first_step: expected an integer"):
            lisse.schemes.subdivide(shapes.icosahedron(), "sqrt3", 1, sqrt3_first_step=bad)


def test_sqrt3_first_step_keeps_its_meaning_beyond_the_kernels_int():
    ico = shapes.icosahedron()
    for big, small in ((2**40 + 1, 1), (2**40, 0)):
        a = lisse.schemes.subdivide(ico, "sqrt3", 1, sqrt3_first_step=big)
        b = lisse.schemes.subdivide(ico, "sqrt3", 1, sqrt3_first_step=small)
        np.testing.assert_array_equal(np.asarray(a.points), np.asarray(b.points))


def test_max_memory_beyond_int64_means_no_limit_of_its_own():
    assert lisse.subdivide(shapes.cube(), levels=1, max_memory=2**64 + 1).n_faces == 24


def _fast(call, seconds=5.0):
    """A watchdog against hangs, not a benchmark: the call's CPU time (this process, all its
    threads), so the bound holds on a loaded machine as it does on a quiet one."""
    import time
    t0 = time.process_time()
    result = call()
    assert time.process_time() - t0 < seconds
    return result


def test_huge_counts_in_procedural_shapes_and_bases_are_refused_before_work():
    for call in (lambda: shapes.torus(10**7, 10**7), lambda: shapes.grid(2**31, 2**31),
                 lambda: shapes.revolution([[1, 0], [1, 1]], 2**40),
                 lambda: lisse.curves.Bezier([[0, 0], [1, 1]]).sample_uniform(2**40),
                 lambda: lisse.curves.uniform_knots(2**31, 3)):
        with pytest.raises((MemoryError, ValueError)):
            _fast(call)
    with pytest.raises(ValueError, match=r"^n: expected an integer 0\.\.1000"):
        lisse.curves.bernstein_basis(10**7, [0.5])
    with pytest.raises(ValueError, match=r"^nu: expected an integer"):
        shapes.torus(8.5, 8)
    with pytest.raises(ValueError, match=r"^segments: expected an integer"):
        shapes.revolution([[1, 0], [1, 1]], 2.5)


def test_revolution_is_vectorised_and_unchanged():
    # a million segments in well under the watchdog (it was a Python loop per face)
    _fast(lambda: shapes.revolution([[1, 0], [1, 0.5], [1, 1]], 10**6))
    m = shapes.revolution([[0, 0], [1, 0.5], [1, 1], [0, 1.5]], 5, [0, 2.0, 0, 0])
    assert m.n_faces == 15 and list(m.face_sizes[:5]) == [3] * 5 and list(m.face_sizes[5:10]) == [4] * 5
    # the first cap fan: pole 0, then the ring's next and current points
    assert list(m.face_vertices[:3]) == [0, 2, 1]
    assert (np.asarray(m.edge_sharpness) == 2.0).sum() == 5


def test_tiny_arc_sweep_is_one_piece():
    arc = lisse.curves.circular_arc((0, 0), 1.0, 0.0, 1e-300)
    assert np.isfinite(arc.control_points).all()


def test_non_curves_and_non_paths_are_refused_by_name():
    c = lisse.curves.Bezier([[0, 0], [1, 2], [2, 0]])
    with pytest.raises(TypeError, match="a: expected a lisse.curves Bezier or BSpline"):
        lisse.curves.continuity(None, c)
    with pytest.raises(TypeError, match="path: expected a lisse.svg.Path"):
        lisse.svg.write_path(42)
    with pytest.raises(TypeError, match="path: expected a lisse.svg.Path"):
        lisse.svg.flatten_path(None, 1e-3)
    with pytest.raises(TypeError, match="tri: expected a BezierTriangle"):
        lisse.surfaces.tessellate_triangle(None)
    with pytest.raises(ValueError, match="variables: expected a string"):
        I.Function("x", variables="\udcff")


def test_refine_width_is_checked_against_the_memory_limit():
    plan = lisse.SubdivisionPlan(shapes.cube(), levels=1)
    wide = np.lib.stride_tricks.as_strided(np.zeros(1), shape=(8, 10**9), strides=(0, 0))
    with pytest.raises(MemoryError, match="refine"):
        _fast(lambda: plan.refine(wide))


def test_closest_point_refuses_coordinates_whose_square_overflows():
    s = lisse.SubdivisionSurface(shapes.cube())
    with pytest.raises(ValueError, match="beyond 1e150"):
        s.closest_point([[1e300, 0, 0]])
    far = s.closest_point([[1e100, 0, 0]])[3]
    assert np.isfinite(far).all() and far[0] == pytest.approx(1e100)


def _fan(n):
    a = np.arange(n) * 2 * np.pi / n
    p = np.vstack([[0, 0, 0], np.c_[np.cos(a), np.sin(a), np.zeros(n)]])
    k = np.arange(n)
    return p, np.c_[np.zeros(n, int), 1 + k, 1 + (k + 1) % n]


def test_a_vertex_in_many_faces_builds_in_linear_time(tmp_path):
    # a fan of 200,000 triangles around one vertex (a 5 MB OBJ): the half-edge build was
    # quadratic in the valence (80,000 took 13 s)
    p, f = _fan(200_000)
    _fast(lambda: lisse.Mesh(p, f), 3.0)
    m = lisse.Mesh(p, f)
    assert m.n_faces == 200_000 and m.n_edges == 400_000 and m.valence[0] == 200_000
    # the same orientation errors are still found and named, by the half-edge views (a Mesh
    # holds such connectivity, as OpenSubdiv does)
    bad = f.copy()
    bad[7] = bad[7][::-1]
    held = _fast(lambda: lisse.Mesh(p, bad), 3.0)
    with pytest.raises(lisse.TopologyError, match="faces 6, 7 both run along edge|faces 7, 8 both run along edge"):
        held.halfedge_next


def _lifted_fan(n):
    # a fan that is not flat: the centre raised, every other rim vertex too
    p, f = _fan(n)
    p[0, 2], p[1::2, 2] = 0.5, 0.1
    return lisse.Mesh(p, f)


def _fan_points(n, scheme, count=200):
    rng = np.random.default_rng(1)
    faces = rng.integers(0, n, count)
    uv = rng.random((count, 2))
    if scheme == "loop":
        uv[uv.sum(1) > 1] = 1 - uv[uv.sum(1) > 1]
    else:  # triangles under Catmull-Clark: quad sub-faces 0 (u < 0.5) and 1 (1 <= u < 1.5)
        uv *= 0.5
        uv[:, 0] += rng.integers(0, 2, count)
    uv[:4] = 0  # at the centre vertex
    return faces, uv


@pytest.mark.parametrize("scheme", ["catmull-clark", "loop"])
def test_a_vertex_in_many_faces_evaluates_as_opensubdiv_does(scheme):
    # valence 200 (above the 32 where our backend refines the faces there together): the
    # points and tangents agree with Bfr's
    m = _lifted_fan(200)
    faces, uv = _fan_points(200, scheme)
    s = lisse.SubdivisionSurface(m, scheme)
    ours = s.evaluate(faces, uv, 1)
    ref = s.evaluate(faces, uv, 1, backend="opensubdiv")
    np.testing.assert_allclose(ours.positions, ref.positions, atol=1e-12)
    # (at the centre itself the tangents are our deepest level's blend: not compared)
    np.testing.assert_allclose(ours.du[4:], ref.du[4:], atol=1e-9)
    np.testing.assert_allclose(ours.dv[4:], ref.dv[4:], atol=1e-9)


def test_a_vertex_in_many_faces_tessellates_in_linear_time():
    # a fan of 4,000 triangles around one vertex (a 100 KB OBJ): each face's one-ring held all
    # 4,000 faces and was refined per face and per level (10 s); now in about linear time
    n = 4000
    m = _lifted_fan(n)
    s = lisse.SubdivisionSurface(m)
    tess, normals = _fast(lambda: s.tessellate(4), 30.0)
    assert tess.n_faces == n * 3 * 4 and np.isfinite(normals).all()
    # closest points come back in bounded time, on the limit surface (what evaluate gives at
    # their face and uv), near the queries (each 0.01 off a surface point)
    faces, uv = _fan_points(n, "catmull-clark", 50)
    direct = _fast(lambda: s.evaluate(faces, uv), 10.0).positions
    cp = _fast(lambda: s.closest_point(direct + [0, 0, 0.01], rate=2), 30.0)
    np.testing.assert_allclose(s.evaluate(cp[0], cp[1]).positions, cp[2], atol=1e-12)
    assert (cp[3] < 0.1).all()
    # Bfr at that valence would take minutes: refused, naming the vertex and its valence
    with pytest.raises(lisse.TopologyError, match="vertex 0 is in 4000 faces"):
        s.tessellate(4, backend="opensubdiv")
    # and so is a single face: Bfr's time and memory per face grow as the valence squared
    # (2.6 GB and 5 s for two faces here)
    with pytest.raises(lisse.TopologyError, match="vertex 0 is in 4000 faces"):
        s.evaluate([0, 1], [[0.2, 0.2], [0.3, 0.1]], backend="opensubdiv")
    # a few faces at a vertex of 1,000 are still fine with it, and agree with ours
    small = lisse.SubdivisionSurface(_lifted_fan(1000))
    q = [[0.2, 0.2], [0.3, 0.1]]
    np.testing.assert_allclose(small.evaluate([0, 1], q, backend="opensubdiv").positions,
                               small.evaluate([0, 1], q).positions, atol=1e-9)


def test_opensubdiv_backend_refuses_valences_it_cannot_hold():
    # Bfr counts the faces around a vertex in a short: 50,000 crashed it (SIGSEGV)
    p, f = _fan(50_000)
    s = lisse.SubdivisionSurface(lisse.Mesh(p, f), backend="opensubdiv")
    with pytest.raises(ValueError, match="vertex 0 is in more than 32767 faces"):
        s.evaluate([0], [[0.2, 0.2]])
    with pytest.raises(ValueError, match="more than OpenSubdiv holds"):
        lisse.subdivide(lisse.Mesh(p, f), backend="opensubdiv")


# ------------------------------------------------------------ tolerances, budgets, sizes, nesting

def test_adaptive_surface_tolerance_below_resolution_is_raised_with_a_warning():
    from lisse import surfaces as S
    sphere = S.nurbs_sphere()
    floor = 8 * np.finfo(float).eps  # 8 ulps of a unit sphere's size (README)
    for tessellate in (S.tessellate_quadtree, S.tessellate_48):
        with pytest.warns(RuntimeWarning, match="below what double precision resolves"):
            hostile = tessellate(sphere, 1e-300, max_depth=4)
        # the same mesh as asked at the floor itself (every cell refined to max_depth either way)
        with __import__("warnings").catch_warnings():
            __import__("warnings").simplefilter("error")  # at and above the floor: no warning
            at_floor = tessellate(sphere, floor, max_depth=4)
        assert hostile.n_faces == at_floor.n_faces
        assert np.array_equal(np.asarray(hostile.points), np.asarray(at_floor.points))


@pytest.mark.parametrize("deep", [True, False])
def test_adaptive_surface_budget_fails_fast_at_any_depth(deep):
    # a tolerance nothing meets refines every cell: the budget's error came after 33 s
    # (quadtree, depth 24) and 10 s (4-8); the default budget now ends in about 2 s
    from lisse import surfaces as S
    sphere = S.nurbs_sphere()
    for tessellate, bound, max_depth in ((S.tessellate_quadtree, "leaves", 24 if deep else 12),
                                         (S.tessellate_48, "triangles", 40 if deep else 24)):
        with pytest.warns(RuntimeWarning, match="below what double precision resolves"):
            with pytest.raises(ValueError, match=rf"more than max_cells = \d+ {bound}"):
                _fast(lambda: tessellate(sphere, 1e-300, max_depth=max_depth))
        with pytest.raises(ValueError, match="more than max_cells = 1000 "):
            _fast(lambda: tessellate(sphere, 1e-9, max_depth=max_depth, max_cells=1000), 2.0)


def test_long_sums_compile_in_linear_time():
    # 200,000 terms (1.7 MB of text): the compiler's scans made this 3 s and 66 s
    f = _fast(lambda: I.Function("+".join(["x"] * 200_000), "xy"))
    assert f([[1.5, 0.0]])[0] == 300_000.0
    g = _fast(lambda: I.Function("+".join(f"x*{i}" for i in range(1, 200_001)), "xy"))
    assert g([[2.0, 7.0]])[0] == 2.0 * 200_000 * 200_001 / 2  # exact in doubles


def _deep_list(depth=5000):
    v = 0
    for _ in range(depth):
        v = [v]
    return v


def test_deeply_nested_word_and_count_arguments_get_lisse_errors():
    # repr of a 5000-deep list raised RecursionError from inside the error message
    from lisse import schemes
    from lisse import surfaces as S
    deep = _deep_list()
    mesh = shapes.cube()
    calls = [
        lambda: lisse.subdivide(mesh, boundary=deep),                 # option_word
        lambda: lisse.SubdivisionSurface(mesh, backend=deep),         # option_word
        lambda: schemes.subdivide(mesh, deep, 1),                     # a scheme word
        lambda: schemes.subdivide(mesh, "sqrt3", deep),               # a level count
        lambda: lisse.curves.bernstein_basis(deep, [0.5]),            # count_argument
        lambda: S.tessellate(S.nurbs_sphere(), deep, 4),              # count_argument
        lambda: S.tessellate_quadtree(S.nurbs_sphere(), 1e-3, max_depth=deep),
        lambda: I.Function("x*x+y*y", "xy").derivative_enclosures([[0, 0]], [[1, 1]], deep),
        lambda: I.Function("x*x+y*y", "xy").enclose([[0, 0]], [[1, 1]], deep),
    ]
    for call in calls:
        with pytest.raises((TypeError, ValueError)) as info:
            call()
        assert len(str(info.value)) < 1000  # the argument shown, bounded


def test_implicit_curve_warns_when_nothing_is_traced_but_cells_stay_undecided():
    # a unit circle in a box 1e308 tall: every finest cell is far taller than the circle, so
    # corner signs never change; an empty answer must not look like "no curve here"
    f = I.Function("x^2+y^2-1", "xy")
    with pytest.warns(RuntimeWarning, match=r"no curve traced, but \d+ cells"):
        r = I.curve(f, (-2, 2, -1e308, 2), depth=8)
    assert r.polylines == [] and r.stats["undecided_cells"] > 0
    # a function proven positive everywhere gives an empty answer without a warning
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert I.curve(I.Function("x^2+y^2+1", "xy"), (-2, 2, -2, 2), depth=8).polylines == []
        assert len(I.curve(f, (-2, 2, -2, 2), depth=8).polylines) == 1
