"""The four range oracles of lisse.implicit, measured: overestimation w(F(X)) / w(f(X)) on boxes
shrinking around a point with the fitted convergence order of each oracle, the cells each oracle
keeps for the same curve at the same depth, and the cost of one enclosure.

    .venv/bin/python benchmarks/bench_oracles.py
"""
from __future__ import annotations

import numpy as np

from lisse import implicit as I

from bench_common import best

CASES = {
    "cubic x^3 - 3xy^2 + 0.7 at (0.6, 0.35)": ("x^3 - 3*x*y^2 + 0.7", (0.6, 0.35)),
    "Cassini oval at (0.9, 0.4)": ("(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5", (0.9, 0.4)),
    "sin(3x + y) + cos(xy) at (0.3, -0.4)": ("sin(3*x + y) + cos(x*y)", (0.3, -0.4)),
    "exp(-x^2 - y^2) sin(2x) at (0.2, 0.5)": ("exp(-x^2 - y^2)*sin(2*x)", (0.2, 0.5)),
}
SIZES = (1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4)


def overestimation_table():
    print("== overestimation w(F(X)) / w(f(X)) on boxes c +- h (w(f) from 401^2 samples); "
          "order = slope of log(w(F) - w(f)) vs log h")
    for name, (expr, c) in CASES.items():
        q = I.overestimation(expr, c, SIZES)
        print(f"{name}")
        print("  oracle      " + " ".join(f"h={h:<8.0e}" for h in SIZES) + "  order")
        for o in I.ORACLES:
            print(f"  {o:11s} " + " ".join(f"{r:10.5f}" for r in q["ratio"][o]) +
                  f"  {q['order'][o]:5.2f}")


def cells_kept(depth=7):
    expr = "(x^2 + y^2)^2 - 2*(x^2 - y^2) - (1.02^4 - 1)"
    box = (-1.8, 1.8, -1.8, 1.8)
    print(f"== cells each oracle keeps, Cassini oval a=1 b=1.02, interval quadtree depth {depth}")
    for o in I.ORACLES:
        t, r = best(lambda: I.curve(expr, box, method="interval", depth=depth, oracle=o), 3)
        s = r.stats
        kept = int((r.cell_class == 2).sum() + (r.cell_class == 3).sum())
        print(f"  {o:11s} finest cells kept {kept:6d}  leaves {s['leaves']:6d}  boxes tested "
              f"{s['oracle_evaluations']:6d}  ({t * 1e3:6.1f} ms)")


def cost(n=20_000):
    print("== cost of one enclosure (boxes of width 0.02, 2 and 3 variables), us per box")
    rng = np.random.default_rng(0)
    for expr, d in (("(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5", 2),
                    ("sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)", 3)):
        f = I.Function(expr, "xyz"[:d])
        c = rng.uniform(-1, 1, (n, d))
        lo, hi = c - 0.01, c + 0.01
        row = []
        for o in I.ORACLES:
            t, _ = best(lambda: f.enclose(lo, hi, o), 3)
            row.append(f"{o} {t / n * 1e6:6.2f}")
        print(f"  {expr}: " + ", ".join(row))


if __name__ == "__main__":
    overestimation_table()
    cells_kept()
    cost()
