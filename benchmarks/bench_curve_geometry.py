"""Curve geometry against the anchors, measured in one run on this machine (issue 11):

  curves.intersect of random cubic Bezier pairs     <= 0.5x bezier.Curve.intersect (same pairs)
  BSpline.interpolate of 100,000 points              <= 0.5x scipy make_interp_spline (same
                                                        parameters and knots)
  BSpline.insert_knot (60 control points, 3-D)       <= 1x scipy.interpolate.insert
  batched closest_point / arc_length_parameter      <= 2 us per query (100,000 queries)
  svg.parse_path of a 100,000-segment path           >= 20x faster than svgpathtools.parse_path
  BSpline.length() of 60 control points              (was 56 ms in Python)

    python benchmarks/bench_curve_geometry.py [--quick]
"""
from __future__ import annotations

import sys

import numpy as np

from bench_common import best, best_wall_cpu, cpu_seconds, row
from lisse import curves as C
from lisse import svg


def per_query(label, fn, n, goal_us):
    wall = best(fn, 3)[0] / n * 1e6
    cpu = cpu_seconds(fn) / n * 1e6
    verdict = "  ok" if cpu <= goal_us else f"  MISSES goal <= {goal_us} us"
    print(f"  {label:<52} {wall:7.3f} us wall, {cpu:7.3f} us CPU per query ({n}){verdict}")
    return cpu


def main(quick=False):
    rng = np.random.default_rng(0)
    print("curve geometry (ours vs anchor; ratio = ours / anchor)")

    import bezier
    pairs = [(rng.random((4, 2)), rng.random((4, 2))) for _ in range(30 if quick else 100)]
    ours_c = [(C.Bezier(a), C.Bezier(b)) for a, b in pairs]
    theirs_c = [(bezier.Curve(np.asfortranarray(a.T), degree=3), bezier.Curve(np.asfortranarray(b.T), degree=3))
                for a, b in pairs]
    found = [len(C.intersect(a, b)[0]) for a, b in ours_c]
    ref = [theirs_c[i][0].intersect(theirs_c[i][1]).shape[1] for i in range(len(pairs))]
    print(f"  intersections found: ours {sum(found)}, bezier {sum(ref)}; pairs that differ: "
          f"{sum(x != y for x, y in zip(found, ref))} of {len(pairs)}")
    # Interleaved rounds (ours, theirs, ours, ...): on a shared machine a burst of load then
    # slows both sides alike; the best wall and the best CPU time of each side are kept.
    wall, cpu = [float("inf")] * 2, [float("inf")] * 2
    for _ in range(5):
        for k, fn in enumerate((lambda: [C.intersect(a, b) for a, b in ours_c],
                                lambda: [a.intersect(b) for a, b in theirs_c])):
            w, c, _ = best_wall_cpu(fn, 1)
            wall[k], cpu[k] = min(wall[k], w), min(cpu[k], c)
    row(f"intersect, {len(pairs)} random cubic pairs (wall)", wall[0], wall[1], 0.5)
    row(f"intersect, {len(pairs)} random cubic pairs (CPU)", cpu[0], cpu[1], 0.5)

    from scipy.interpolate import insert, make_interp_spline
    from scipy.interpolate import BSpline as SciBSpline
    n = 20_000 if quick else 100_000
    Q = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    c, u = C.BSpline.interpolate(Q, 3)
    ref_spline = make_interp_spline(u, Q, k=3, t=c.knots)
    assert np.abs(ref_spline.c - c.control_points).max() <= 1e-9 * np.abs(Q).max()
    t_ours = best(lambda: C.BSpline.interpolate(Q, 3), 3)[0]
    t_ref = best(lambda: make_interp_spline(u, Q, k=3, t=c.knots), 3)[0]
    row(f"BSpline.interpolate, {n} points (3-D)", t_ours, t_ref, 0.5)

    m = 60
    U = C.uniform_knots(m, 3)
    P = rng.random((m, 3))
    spline = C.BSpline(P, U, 3)
    sci = SciBSpline(U, P, 3)
    ins = spline.insert_knot(0.37)
    ref_ins = insert(0.37, sci)
    assert np.abs(ins.control_points - ref_ins.c[:len(ins.control_points)]).max() < 1e-14
    t_ours = best(lambda: spline.insert_knot(0.37), 200)[0]
    t_ref = best(lambda: insert(0.37, sci), 200)[0]
    row("insert_knot, 60 control points (3-D)", t_ours, t_ref, 1.0)

    K = 20_000 if quick else 100_000
    q = rng.random((K, 3)) * 1.4 - 0.2
    res = spline.closest_point(q)
    assert res.residual.max() < 1e-6
    per_query("closest_point, random 60-point cubic (tangled), 3-D", lambda: spline.closest_point(q), K, 2.0)
    th = np.linspace(0, 6 * np.pi, 60)
    helix, _ = C.BSpline.interpolate(np.column_stack([np.cos(th), np.sin(th), th / 6]), 3)
    qh = rng.normal(size=(K, 3)) * 0.5 + [0, 0, 1.5]
    per_query("closest_point, helix through 60 points, 3-D", lambda: helix.closest_point(qh), K, 2.0)
    cubic = C.Bezier(rng.random((4, 2)))
    q2 = rng.random((K, 2))
    per_query("closest_point, cubic Bezier, 2-D", lambda: cubic.closest_point(q2), K, 2.0)
    L = spline.length()
    s = rng.random(K) * L
    per_query("arc_length_parameter, random 60-point cubic", lambda: spline.arc_length_parameter(s), K, 2.0)
    t_len = best(lambda: spline.length(), 5)[0]
    print(f"  {'BSpline.length(), 60 control points':<52} {t_len * 1e3:9.3f} ms (the Python version: 56 ms)")

    import svgpathtools
    segs = 20_000 if quick else 100_000
    xy = np.round(rng.random((segs, 6)) * 100, 3)
    parts = ["M 0 0"]
    for i, r in enumerate(xy):
        parts.append(f"C {r[0]} {r[1]} {r[2]} {r[3]} {r[4]} {r[5]}" if i % 2 else f"L {r[0]} {r[1]}")
    d = " ".join(parts)
    path = svg.parse_path(d)
    assert len(path._flat()[0]) == segs
    t_ours = best(lambda: svg.parse_path(d), 3)[0]
    t_ref = best(lambda: svgpathtools.parse_path(d), 1)[0]
    ratio = t_ref / t_ours
    print(f"  {'svg.parse_path, %d segments' % segs:<52} {t_ours * 1e3:9.1f} ms vs {t_ref * 1e3:9.1f} ms "
          f"  speed-up {ratio:6.1f}x" + ("  ok" if ratio >= 20 else "  MISSES goal >= 20x"))


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
