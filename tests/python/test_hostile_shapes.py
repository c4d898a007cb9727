"""Procedural shapes and mesh construction under hostile sizes (issue 13): Ctrl-C stops building
a mesh of millions of faces, and the shape builders are vectorised (no Python loop per face)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import time

import numpy as np

import lisse
from lisse import shapes

_MESH_INTERRUPT = textwrap.dedent(r"""
    import json, os, signal, threading, time
    # a Ctrl-C as in an interactive Python: a job started in the background (`cmd &`)
    # inherits SIGINT ignored, which Python then keeps, and a late Ctrl-C was lost there
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import numpy as np
    import lisse
    nx, ny = 1500, 2000                      # 3 million quads, about 1 GB at the peak
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    a = (j * (nx + 1) + i).ravel()
    faces = np.column_stack([a, a + 1, a + nx + 2, a + nx + 1]).astype(np.int32)
    points = np.zeros(((nx + 1) * (ny + 1), 3))
    t0 = time.perf_counter()
    lisse.Mesh(points, faces)
    full = time.perf_counter() - t0
    sent = []
    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(full / 4, interrupt).start()
    try:
        lisse.Mesh(points, faces)
        time.sleep(1.0)
        print(json.dumps({"full": full, "latency": None}))
    except KeyboardInterrupt:
        print(json.dumps({"full": full, "latency": time.perf_counter() - sent[-1]}))
    # a call after the interrupted one is not stopped by a stale request
    print(json.dumps({"after": lisse.Mesh(points[:4], [[0, 1, 2, 3]]).n_faces}))
""")


def test_ctrl_c_stops_building_a_mesh_of_millions_of_faces():
    # numbering the edges of millions of faces ran with the GIL released and no Ctrl-C poll:
    # SIGINT a quarter of the way in was raised only when the mesh was complete
    out = subprocess.run([sys.executable, "-c", _MESH_INTERRUPT], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    r, after = (json.loads(line) for line in out.stdout.strip().splitlines()[-2:])
    assert r["latency"] is not None, r
    assert r["latency"] < 0.5 and r["latency"] < 0.5 * r["full"], r
    assert after == {"after": 1}


def _cpu(call):
    t0 = time.process_time()
    result = call()
    return result, time.process_time() - t0


def _umbilic_reference(segments):
    # the construction written face by face, as the docstring states it
    per_side, n = 3, 9
    t = np.linspace(0, 1, per_side, endpoint=False)
    corners = [np.array([np.cos(k * 2 * np.pi / 3), np.sin(k * 2 * np.pi / 3)]) for k in range(3)]
    section = 0.55 * np.array([((1 - s) * corners[k] + s * corners[(k + 1) % 3])
                               * (1 - 0.45 * np.sin(np.pi * s)) for k in range(3) for s in t])
    points, faces, crease = [], [], []
    for i in range(segments):
        phi = i * 2 * np.pi / segments
        c, s = np.cos(phi / 3), np.sin(phi / 3)
        for x, y in section:
            r = 1 + c * x - s * y
            points.append([r * np.cos(phi), r * np.sin(phi), s * x + c * y])
    for i in range(segments):
        i1 = (i + 1) % segments
        shift = n // 3 if i1 == 0 else 0
        for j in range(n):
            j1 = (j + 1) % n
            faces.append([i * n + j, i * n + j1, i1 * n + (j1 + shift) % n, i1 * n + (j + shift) % n])
        crease += [(i * n + k * per_side, i1 * n + (k * per_side + shift) % n) for k in range(3)]
    return np.array(points), np.array(faces), crease


def test_umbilic_torus_is_vectorised_and_as_documented():
    m, seconds = _cpu(lambda: shapes.umbilic_torus(10**5))   # 900,000 quads (it took 12 s)
    assert m.n_faces == 9 * 10**5 and seconds < 4.0, seconds
    points, faces, crease = _umbilic_reference(7)
    m = shapes.umbilic_torus(7)
    np.testing.assert_allclose(m.points, points, atol=1e-12)
    assert (np.asarray(m.face_vertices).reshape(-1, 4) == faces).all()
    sharp = {tuple(sorted(e)) for e, s in zip(np.asarray(m.edges).tolist(),
                                              np.asarray(m.edge_sharpness)) if s == 10.0}
    assert sharp == {tuple(sorted(e)) for e in crease}


def test_revolution_of_a_long_profile_is_vectorised():
    # one Python iteration per profile point before: 100,000 points took over 4 s
    profile = np.column_stack([1 + 0.1 * np.sin(np.arange(10**5)), np.arange(10**5)])
    m, seconds = _cpu(lambda: shapes.revolution(profile, 3))
    assert m.n_faces == 3 * (10**5 - 1) and seconds < 3.0, seconds
    # ring sharpness given per profile point, poles and zeros left smooth
    m = shapes.revolution([[0, 0], [1, 1], [2, 2], [0, 3]], 4, [5.0, 0, 1.5, 9.0])
    s = np.asarray(m.edge_sharpness)
    ring2 = {tuple(sorted((5 + k, 5 + (k + 1) % 4))) for k in range(4)}
    assert {tuple(sorted(e)) for e, v in zip(np.asarray(m.edges).tolist(), s)
            if v == 1.5} == ring2
    assert (s > 0).sum() == 4


def test_grid_of_millions_of_quads_is_quick_and_unchanged():
    m, seconds = _cpu(lambda: shapes.grid(1000, 3000))        # 3 million quads
    assert m.n_faces == 3 * 10**6 and seconds < 6.0, seconds
    g = shapes.grid(2, 1, size=2.0)
    assert np.asarray(g.face_vertices).reshape(-1, 4).tolist() == [[0, 1, 4, 3], [1, 2, 5, 4]]
    np.testing.assert_allclose(np.asarray(g.points)[:, :2],
                               [[0, 0], [1, 0], [2, 0], [0, 2], [1, 2], [2, 2]])
    assert lisse.Mesh(g.points, g.face_vertices.reshape(-1, 4)).n_edges == 7
