"""closest_point beside the vertex of an open fan of 30,000 Catmull-Clark quads: evaluate()'s fan
walk takes that boundary vertex's ring in closed form per level (the crease rule), where every
Newton step refined the vertex's whole region per level (one query: 9.8 s CPU; 1.3 s now).
References as in test_closest_point_fan: the query's 0.01 offset off a limit point along the
normal, and a dense polar grid of limit points on the faces around the answer and the query's
own face; no answer may be farther than either."""
import numpy as np

from test_closest_point_fan import _open_fan
from test_closest_point_fan import (  # (aliased: not collected again here)
    test_one_query_beside_an_open_fan_ends_no_farther_than_its_offset_or_a_dense_grid as _one_query)


def test_one_query_beside_an_open_fan_of_30000_quads_is_no_farther_than_its_references():
    _one_query(True, 30000)  # (its hang guard: 5 s CPU)


def test_the_fan_walk_at_an_open_fans_vertex_meets_the_one_ring_walk_on_their_edge():
    # The open fan's faces 0 and n - 1 (their grids reach beyond the boundary) take the general
    # one-ring walk, the others the fan walk: faces 0 and 1 share the edge from vertex 0 to
    # vertex 3 (face 0's (0, t), face 1's (t, 0)), and so do faces n - 2 and n - 1 (vertex 0 to
    # 2 n - 1), down to 1e-9 of vertex 0; a fan walk off the limit would part them there.
    n = 40  # (valence above the shared walk's 32)
    s = _open_fan(n, True)
    t = np.r_[np.geomspace(1e-9, 1, 60), 0.37]
    z = np.zeros_like(t)
    for a, b in [(0, 1), (n - 2, n - 1)]:
        on_a = s.evaluate(np.full(len(t), a), np.c_[z, t], 1)
        on_b = s.evaluate(np.full(len(t), b), np.c_[t, z], 1)
        np.testing.assert_allclose(on_a.positions, on_b.positions, atol=1e-13)
        # the derivative along the edge, relative to its size (rounding grows as 1/t near 0)
        rel = np.linalg.norm(on_a.dv - on_b.du, axis=1) / np.linalg.norm(on_b.du, axis=1)
        assert (rel * t).max() < 1e-13, (rel * t).max()
