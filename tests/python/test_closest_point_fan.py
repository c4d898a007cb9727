"""closest_point beside one vertex of thousands of faces (an open fan) with few queries: the faces
there are chosen per query by a best-first descent of their sectors (the hull bound of each is
the whole fan), not by tessellating every face. One query beside an open fan of 10,000 Loop
triangles took 4.9 s CPU and 479 MB that way (1.5 s and 289 MB now); 30,000: 47 s and 945 MB.
References: each query lies 0.01 off a limit point (our evaluate) along the normal, so no answer
may be farther; and a dense polar grid of limit points on the faces around the answer and the
query's own face, which no answer may be farther than."""
import time

import numpy as np
import pytest

import lisse


def _open_fan(n, quad):
    """n faces about vertex 0 (raised 0.2), on points of a circle (quads: every second point
    1.3 out); open: the first and last rim points are not joined."""
    if quad:
        m = 2 * n + 1
        a = np.arange(m) * 2 * np.pi / (m + 1)
        r = 1 + 0.3 * (np.arange(m) % 2)
        p = np.vstack([[0, 0, 0.2], np.c_[r * np.cos(a), r * np.sin(a), np.zeros(m)]])
        k = np.arange(n)
        f = np.c_[np.zeros(n, int), 1 + 2 * k, 2 + 2 * k, 3 + 2 * k]
        return lisse.SubdivisionSurface(lisse.Mesh(p, f), "catmull-clark")
    t = np.linspace(0, 2 * np.pi, n + 1, endpoint=False)
    p = np.vstack([[0, 0, 0.2], np.c_[np.cos(t), np.sin(t), 0 * t]])
    f = np.c_[np.zeros(n, int), np.arange(1, n + 1), np.arange(2, n + 2)]
    return lisse.SubdivisionSurface(lisse.Mesh(p, f), "loop")


def _queries(s, n, k, seed):
    """k queries 0.01 off the limit (either side) at uv in [0, 0.05]^2 of random faces: near the
    vertex. Returns the queries and their faces."""
    rng = np.random.default_rng(seed)
    faces = rng.integers(0, n, k)
    ev = s.evaluate(faces, rng.random((k, 2)) * 0.05, 1)
    normal = np.cross(ev.du, ev.dv)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    return ev.positions + 0.01 * normal * rng.choice([-1, 1], (k, 1)), faces


def _polar_grid_distance(s, q, faces, quad):
    """The nearest of a grid of limit points on `faces`: 60 radii (geometric from 1e-4 of the
    way to the far side, out to it) by 41 angles about each face's corner at vertex 0."""
    rad = np.geomspace(1e-4, 1, 60)
    th = np.linspace(0, np.pi / 2, 41)
    R, T = np.meshgrid(rad, th)
    d = np.c_[np.cos(T.ravel()), np.sin(T.ravel())]
    reach = 1 / (np.maximum(d[:, 0], d[:, 1]) if quad else d[:, 0] + d[:, 1])
    uv = np.clip(d * (R.ravel() * reach)[:, None], 0, 1)
    if not quad:
        uv[:, 1] = np.minimum(uv[:, 1], 1 - uv[:, 0])
    f = np.repeat(faces, len(uv))
    p = s.evaluate(f, np.tile(uv, (len(faces), 1))).positions
    return np.linalg.norm(p - q, axis=1).min()


@pytest.mark.parametrize("quad,n", [(False, 10000), (True, 6000)])
def test_one_query_beside_an_open_fan_ends_no_farther_than_its_offset_or_a_dense_grid(quad, n):
    s = _open_fan(n, quad)
    q, origin = _queries(s, n, 1, 7)
    t0 = time.process_time()
    with pytest.warns(UserWarning, match="vertex 0, valence"):  # (not certified there)
        f, uv, pos, dist = s.closest_point(q)
    assert time.process_time() - t0 < 5.0  # a hang guard (CPU seconds), not a benchmark
    np.testing.assert_allclose(s.evaluate(f, uv).positions, pos, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pos - q, axis=1), dist, atol=1e-14)
    assert dist[0] <= 0.01 + 1e-12, dist[0] - 0.01
    near = np.unique(np.clip(np.r_[np.arange(f[0] - 20, f[0] + 21),
                                   np.arange(origin[0] - 20, origin[0] + 21)], 0, n - 1))
    ref = _polar_grid_distance(s, q[0], near, quad)
    assert dist[0] <= ref + 1e-12, dist[0] - ref


def test_queries_beside_an_open_fan_each_end_no_farther_than_its_offset():
    # 4 queries in one call, each 0.01 off a limit point near the vertex of 10,000 triangles;
    # the call takes the union of their chosen faces
    n = 10000
    s = _open_fan(n, False)
    q, _ = _queries(s, n, 4, 3)
    t0 = time.process_time()
    with pytest.warns(UserWarning, match="vertex 0, valence"):
        f, uv, pos, dist = s.closest_point(q)
    assert time.process_time() - t0 < 10.0  # a hang guard (CPU seconds)
    np.testing.assert_allclose(s.evaluate(f, uv).positions, pos, atol=1e-12)
    assert np.all(dist <= 0.01 + 1e-12), (dist - 0.01).max()


def test_a_query_far_from_the_fan_ends_on_its_rim():
    # a query beyond the rim, in the fan's plane: its answer is near the rim, no farther than
    # the grid on the faces about the nearest rim point (and the call does not hang)
    n = 10000
    s = _open_fan(n, False)
    q = np.array([[1.6 * np.cos(2.0), 1.6 * np.sin(2.0), 0.0]])
    t0 = time.process_time()
    with pytest.warns(UserWarning, match="vertex 0, valence"):  # (its faces are at vertex 0)
        f, uv, pos, dist = s.closest_point(q)
    assert time.process_time() - t0 < 5.0
    np.testing.assert_allclose(s.evaluate(f, uv).positions, pos, atol=1e-12)
    k = int(round(2.0 / (2 * np.pi) * (n + 1)))  # the face at that angle
    near = np.arange(max(0, k - 30), min(n, k + 31))
    ref = _polar_grid_distance(s, q[0], near, False)
    assert dist[0] <= ref + 1e-12, dist[0] - ref
