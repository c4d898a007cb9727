"""Curve and surface evaluation against the anchors, measured in one run on this machine:
scipy.interpolate.BSpline.__call__, bezier's Curve.evaluate_multi / Triangle.evaluate_cartesian_multi
and geomdl's evaluate_list. Prints our time, the anchor's time and the ratio (ours / anchor; < 1
is faster) or the speed-up for geomdl. Goals (issue 7): B-spline <= 0.5x scipy, cubic Bezier
<= 1x bezier, NURBS >= 100x faster than geomdl.

    python benchmarks/bench_curves.py [--quick]
"""
from __future__ import annotations

import sys

import numpy as np

from lisse import curves as C
from lisse import surfaces as S

from bench_common import best as timed  # (fastest seconds, result)


def best(f, repeat=5):
    """Fastest seconds of `repeat` calls."""
    return timed(f, repeat)[0]


def row(name, ours, anchor, anchor_name, goal):
    print(f"{name:<44} ours {ours * 1e3:9.3f} ms   {anchor_name:<30} {anchor * 1e3:10.3f} ms   "
          f"ratio {ours / anchor:7.4f}   (speed-up {anchor / ours:8.1f}x)   goal {goal}")


def main(quick=False):
    rng = np.random.default_rng(0)
    N = 200_000 if quick else 1_000_000
    from scipy.interpolate import BSpline as SciBSpline

    n = 60
    U = C.uniform_knots(n, 3)
    P = rng.random((n, 3))
    ours = C.BSpline(P, U, 3)
    ref = SciBSpline(U, P, 3)
    for label, t in (("random", rng.random(N)), ("sorted", np.linspace(0, 1, N))):
        assert np.abs(ours.evaluate(t) - ref(t)).max() < 1e-13
        row(f"cubic 3-D B-spline, 60 ctrl, {N} t ({label})", best(lambda: ours.evaluate(t)),
            best(lambda: ref(t)), "scipy BSpline.__call__", "<= 0.5")
    t = rng.random(N)
    d1 = best(lambda: ours.derivative(t, 1))
    row(f"  same, first derivative ({N} t)", d1, best(lambda: ref(t, nu=1)), "scipy BSpline(t, nu=1)", "-")

    import bezier
    Q = rng.random((4, 3))
    bz = C.Bezier(Q)
    curve = bezier.Curve(np.asfortranarray(Q.T), degree=3)
    assert np.abs(bz.evaluate(t) - curve.evaluate_multi(t).T).max() < 1e-14
    row(f"cubic 3-D Bezier, {N} t", best(lambda: bz.evaluate(t)), best(lambda: curve.evaluate_multi(t)),
        "bezier Curve.evaluate_multi", "<= 1")
    Q2 = rng.random((4, 2))
    bz2, curve2 = C.Bezier(Q2), bezier.Curve(np.asfortranarray(Q2.T), degree=3)
    row(f"cubic 2-D Bezier, {N} t", best(lambda: bz2.evaluate(t)), best(lambda: curve2.evaluate_multi(t)),
        "bezier Curve.evaluate_multi", "<= 1")
    T = rng.random((6 * 7 // 2 * 1, 3))[:15]  # degree 4 triangle: 15 nodes
    tri = S.BezierTriangle(T, 4)
    st = rng.random((N // 4, 2))
    st = st[st.sum(1) <= 1]
    btri = bezier.Triangle(np.asfortranarray(T.T), degree=4)
    stf = np.asfortranarray(st)
    row(f"degree-4 Bezier triangle, {len(st)} (s,t)", best(lambda: tri.evaluate(st[:, 0], st[:, 1])),
        best(lambda: btri.evaluate_cartesian_multi(stf), 3), "bezier evaluate_cartesian_multi", "-")

    from geomdl import NURBS
    m = 20
    Uc = np.r_[0, 0, 0, 0, np.sort(rng.random(m - 4)), 1, 1, 1, 1]
    Pc, w = rng.random((m, 3)), 0.5 + rng.random(m)
    nc = C.BSpline(Pc, Uc, 3, w)
    gc = NURBS.Curve()
    gc.degree, gc.ctrlpts, gc.weights, gc.knotvector = 3, Pc.tolist(), w.tolist(), Uc.tolist()
    K = 5_000 if quick else 20_000
    tk = rng.random(K)
    tl = tk.tolist()
    assert np.abs(nc.evaluate(tk) - np.array(gc.evaluate_list(tl))).max() < 1e-12
    row(f"NURBS cubic curve, {K} t", best(lambda: nc.evaluate(tk)), best(lambda: gc.evaluate_list(tl), 2),
        "geomdl Curve.evaluate_list", ">= 100x speed-up")
    row(f"NURBS cubic curve, {N} t (per-point vs geomdl)", best(lambda: nc.evaluate(t)) / N * K,
        best(lambda: gc.evaluate_list(tl), 1), f"geomdl, scaled to {K} t", ">= 100x speed-up")
    nu, nv = 8, 9
    ku = C.uniform_knots(nu, 3)
    kv = C.uniform_knots(nv, 2)
    Ps, Ws = rng.random((nu, nv, 3)), 0.5 + rng.random((nu, nv))
    ns = S.BSplineSurface(Ps, ku, kv, 3, 2, Ws)
    gs = NURBS.Surface()
    gs.degree_u, gs.degree_v = 3, 2
    Pw = np.concatenate([Ps * Ws[..., None], Ws[..., None]], axis=2).reshape(-1, 4)
    gs.set_ctrlpts(Pw.tolist(), nu, nv)
    gs.knotvector_u, gs.knotvector_v = ku.tolist(), kv.tolist()
    Ks = 2_000 if quick else 5_000
    uv = rng.random((Ks, 2))
    uvl = uv.tolist()
    assert np.abs(ns.evaluate(uv[:, 0], uv[:, 1]) - np.array(gs.evaluate_list(uvl))).max() < 1e-12
    row(f"NURBS bicubic x quadratic surface, {Ks} uv", best(lambda: ns.evaluate(uv[:, 0], uv[:, 1])),
        best(lambda: gs.evaluate_list(uvl), 1), "geomdl Surface.evaluate_list", ">= 100x speed-up")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
