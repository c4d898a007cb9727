"""closest_point beside vertices of more than 1,024 faces (issue 13): the pole scan there takes
the sectors near each query, not every sector at the vertex, so a small file cannot make one
call hang or take gigabytes. Each call runs in a child whose address space is what it holds
after importing lisse plus 1 GB (as fuzz/hostile_battery.py); the answers are checked against
limit points known in the test (a query 0.01 off one, the points of a dense tessellation)."""
import subprocess
import sys
import textwrap

import numpy as np

_CHILD = """
import resource, re, sys, warnings
import numpy as np, lisse
held = int(re.search(r"VmSize:\\s+(\\d+)", open("/proc/self/status").read()).group(1))
resource.setrlimit(resource.RLIMIT_AS, (held * 1024 + (1 << 30), resource.RLIM_INFINITY))
warnings.simplefilter("ignore")  # (the answers there are not certified: the call warns)
"""


def _run(code, timeout=300):
    run = subprocess.run([sys.executable, "-c", _CHILD + textwrap.dedent(code)],
                         capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, run.stderr[-1000:]
    return np.array([float(x) for x in run.stdout.split()])


def test_a_face_listing_its_vertices_many_times_answers_in_bounded_memory(tmp_path):
    # `f 1 2 3 1 2 3 ...`: one face of 30,000 corners on 3 vertices (60 KB), so 30,000 sectors
    # at vertices of valence 20,000. Every sector was scanned whatever the queries: 10 queries
    # took 4.1 s and 1.26 GB. The answers lie on the limit (our evaluate) and no farther than
    # the nearest point of the limit's tessellation at rate 4 (limit points).
    path = tmp_path / "repeating.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf " + " ".join(["1 2 3"] * 10000) + "\n")
    out = _run(f"""
        s = lisse.SubdivisionSurface(lisse.read({str(path)!r}))
        q = np.random.default_rng(3).random((10, 3))
        f, uv, pos, dist = s.closest_point(q)
        on = np.abs(s.evaluate(f, uv).positions - pos).max()
        dense = np.asarray(s.tessellate(4)[0].points)
        ref = np.sqrt(((q[:, None, :] - dense[None, :, :]) ** 2).sum(-1)).min(1)
        print(on, *dist, *ref)
    """)
    on, dist, ref = out[0], out[1:11], out[11:]
    assert on <= 1e-12
    assert np.all(dist <= ref + 1e-12), (dist - ref).max()


def test_one_query_beside_an_open_fan_of_15000_triangles_in_bounded_memory():
    # an open fan of 15,000 Loop triangles about one vertex: every sector was scanned (30,000:
    # one query took 51 s and 1.9 GB; 100,000: out of memory under 4 GB after 46 s). Queries
    # 0.01 off a limit point near the vertex (along the normal), one call each: none may end
    # farther than 0.01.
    out = _run("""
        n = 15000
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        p = np.vstack([[0, 0, 0.2], np.c_[np.cos(t), np.sin(t), 0 * t]])
        s = lisse.SubdivisionSurface(lisse.Mesh(p, [[0, i, i % n + 1] for i in range(1, n + 1)]),
                                     "loop")
        rng = np.random.default_rng(7)
        ev = s.evaluate(rng.integers(0, n, 2), rng.random((2, 2)) * 0.05, 1)
        normal = np.cross(ev.du, ev.dv)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        q = ev.positions + 0.01 * normal * np.array([[1], [-1]])
        for i in range(2):
            f, uv, pos, dist = s.closest_point(q[i:i + 1])
            print(np.abs(s.evaluate(f, uv).positions - pos).max(), dist[0])
    """)
    on, dist = out[0::2], out[1::2]
    assert np.all(on <= 1e-12), on
    assert np.all(dist <= 0.01 + 1e-12), dist - 0.01


_OPEN_FAN = """
import sys, warnings
import numpy as np, lisse
warnings.simplefilter("ignore")
n = 2000  # open: n + 1 points on the circle
t = np.linspace(0, 2 * np.pi, n + 1, endpoint=False)
p = np.vstack([[0, 0, 0.2], np.c_[np.cos(t), np.sin(t), 0 * t]])
s = lisse.SubdivisionSurface(lisse.Mesh(p, [[0, i, i + 1] for i in range(1, n + 1)]), "loop")
rng = np.random.default_rng(11)
ev = s.evaluate(rng.integers(0, n, 12), rng.random((12, 2)) * 0.05, 1)
normal = np.cross(ev.du, ev.dv)
normal /= np.linalg.norm(normal, axis=1, keepdims=True)
q = ev.positions + 0.01 * normal * rng.choice([-1, 1], (12, 1))
"""


def test_queries_one_a_call_beside_a_vertex_of_2000_faces_end_no_farther_than_their_offset(tmp_path):
    # a query alone beside an open fan of 2,000 triangles scans at most its 256 nearest sectors
    # (of 2,000): each of 12 queries 0.01 off a limit point near the vertex, one call each,
    # ends no farther than 0.01, as all together do (their union of sectors is larger)
    out = _run(_OPEN_FAN + """
alone = [s.closest_point(q[i:i + 1])[3][0] for i in range(len(q))]
print(*alone, *s.closest_point(q)[3])
""")
    alone, together = out[:12], out[12:]
    assert np.all(alone <= 0.01 + 1e-12), alone - 0.01
    assert np.all(together <= 0.01 + 1e-12), together - 0.01


def test_the_crowded_scan_does_not_depend_on_the_thread_count(tmp_path):
    from conftest import on_one_core_and_on_all
    script = _OPEN_FAN + """
f, uv, pos, dist = s.closest_point(q)
np.save(sys.argv[1], np.c_[f, uv, pos, dist])
"""
    one, every = on_one_core_and_on_all(script, tmp_path)
    np.testing.assert_array_equal(one, every)
