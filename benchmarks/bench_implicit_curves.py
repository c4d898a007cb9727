"""lisse.implicit curve methods and region trees (issue 11), ratios in one run.

- curve(method="four-eight") vs curve(method="uniform") at the same depth (goal <= 1, with fewer
  evaluations)
- Quadtree.locate and .neighbours cost O(depth): their time per call on trees of growing size,
  against a linear scan of the leaves (numpy, vectorised) as the O(leaves) anchor
"""
from __future__ import annotations

import numpy as np

from lisse import implicit as I

from bench_common import best, row

CURVES = {
    "circle": ("x^2 + y^2 - 1", 1.5),
    "cassini a=1 b=1.02": ("(x^2 + y^2)^2 - 2*(x^2 - y^2) - (1.02^4 - 1)", 1.8),
    "devil a=.8 b=1": ("y^2*(y^2 - 0.64) - x^2*(x^2 - 1) + 0.01", 1.6),
}


def four_eight(depths=(8, 10, 11)):
    print("== curve: four-eight vs uniform at the same depth (goal <= 1, fewer evaluations)")
    for name, (e, L) in CURVES.items():
        f = I.Function(e, "xy")
        box = (-L, L, -L, L)
        for d in depths:
            t_q, q = best(lambda: I.curve(f, box, method="four-eight", depth=d), 3)
            t_u, u = best(lambda: I.curve(f, box, method="uniform", depth=d), 3 if d < 11 else 1)
            ratio = row(f"{name}, depth {d}", t_q, t_u, goal=1.0, width=34)
            ev_q = q.stats["point_evaluations"] + q.stats["oracle_evaluations"]
            ev_u = u.stats["point_evaluations"]
            print(f"  {'':34s} evaluations {ev_q} vs {ev_u} ({ev_q / ev_u:.4f}); "
                  f"{len(q.polylines)} vs {len(u.polylines)} polylines"
                  f"{'' if ev_q < ev_u and ratio <= 1 else '  MISSES'}")


def trees(depths=(6, 8, 10, 12), queries=2000):
    print(f"== Quadtree.locate / neighbours per call ({queries} calls) on growing trees, vs a "
          "numpy scan of all leaves per query (the O(leaves) anchor)")
    rng = np.random.default_rng(1)
    for d in depths:
        r = I.region("(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5", (-1.8, 1.8, -1.8, 1.8), depth=d)
        q = r.quadtree
        leaves = q.leaves()
        lo = np.array([l for _, l, _, _ in leaves])
        hi = np.array([h for _, _, h, _ in leaves])
        pts = rng.uniform(-1.8, 1.8, (queries, 2))
        idx = rng.integers(0, len(leaves), queries)

        def locate():
            return [q.locate(p) for p in pts]

        def neighbours():
            return [q.neighbours(int(i), int(i) & 1, 1 if i & 2 else -1) for i in idx]

        def scan():  # the O(leaves) way: test every leaf for every query
            return [np.flatnonzero((lo <= p).all(1) & (p < hi).all(1)) for p in pts]

        t_l, _ = best(locate, 3)
        t_n, _ = best(neighbours, 3)
        t_s, _ = best(scan, 1)
        print(f"  depth {d:2d}, {len(leaves):7d} leaves: locate {t_l / queries * 1e6:6.2f} us, "
              f"neighbours {t_n / queries * 1e6:6.2f} us per call; linear scan "
              f"{t_s / queries * 1e6:8.2f} us (locate / scan {t_l / t_s:.4f})")


if __name__ == "__main__":
    four_eight()
    trees()
