"""Gallery figures of lisse.implicit (registered into lisse.demo's FIGURES on import)."""
from __future__ import annotations

import numpy as np

from .. import implicit as I
from . import figure, panels

_CASSINI = "(x^2 + y^2)^2 - 2*(x^2 - y^2) - (1.02^4 - 1)"
_BOX = (-1.8, 1.8, -1.8, 1.8)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _cells(ax, cells, colors, lw=0.3):
    from matplotlib.collections import PolyCollection

    polys = [[(c[0], c[2]), (c[1], c[2]), (c[1], c[3]), (c[0], c[3])] for c in cells]
    ax.add_collection(PolyCollection(polys, facecolors=colors, edgecolors=(0, 0, 0, 0.25),
                                     linewidths=lw))


def _lines(ax, r, color="k", lw=1.2):
    for p in r.polylines:
        ax.plot(p[:, 0], p[:, 1], color=color, lw=lw)


def _frame(ax, box, title):
    ax.set_xlim(box[0], box[1])
    ax.set_ylim(box[2], box[3])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=9)


@figure("implicit-uniform", "Marching squares on a uniform grid",
        "x y = 0.002 plus a circle on a 16 x 16 grid: saddle cells (orange) are decided by the "
        "value at the cell centre.")
def _uniform(path):
    plt = _plt()
    f = I.Function("((x - 0.03)*(y + 0.02) - 0.002)*(x^2 + y^2 - 0.7)", "xy")
    box = (-1, 1, -1, 1)
    r = I.curve(f, box, method="uniform", depth=4)
    fig, ax = plt.subplots(figsize=(5, 5))
    cols = np.where(r.cell_class[:, None] == 2, [0.85, 0.9, 1, 1], [1, 1, 1, 1])
    _cells(ax, r.cells, cols)
    if len(r.ambiguous):
        _cells(ax, r.ambiguous, [(1, 0.6, 0.2, 0.8)] * len(r.ambiguous))
    _lines(ax, r)
    _frame(ax, box, f"uniform, {r.stats['point_evaluations']} point evaluations")
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("implicit-quadtree", "Interval quadtree coloured by class",
        "A Cassini oval: cells proven empty (white) or full (blue) by rigorous intervals, "
        "boundary cells (red) and undecided cells (yellow) at the finest level.")
def _quadtree(path):
    plt = _plt()
    r = I.curve(_CASSINI, _BOX, method="interval", depth=6)
    palette = np.array([[1, 1, 1, 1], [0.6, 0.75, 1, 1], [1, 0.45, 0.4, 1], [1, 0.9, 0.3, 1]])
    fig, ax = plt.subplots(figsize=(5, 5))
    _cells(ax, r.cells, palette[r.cell_class])
    _lines(ax, r)
    s = r.stats
    _frame(ax, _BOX, f"interval: {s['interval_evaluations']} interval, "
                     f"{s['point_evaluations']} point evaluations")
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("implicit-semi-vs-hybrid", "Semi-adaptive and hybrid enumeration",
        "Suffern's semi-adaptive refinement (corner signs only) next to the hybrid method "
        "(interval pruning, then corner signs), with their evaluation counts.")
def _semi_hybrid(path):
    plt = _plt()
    f = "(x^2 + y^2)^2 - 2*(x^2 - y^2) - (1.02^4 - 1) + 0*((x-1.2)^2 + (y-1.2)^2 - 0.01)"
    fig, axs = plt.subplots(1, 2, figsize=(9, 4.6))
    palette = np.array([[1, 1, 1, 1], [0.6, 0.75, 1, 1], [1, 0.45, 0.4, 1], [1, 0.9, 0.3, 1]])
    for ax, m in zip(axs, ("semi-adaptive", "hybrid")):
        r = I.curve(f, _BOX, method=m, depth=6)
        _cells(ax, r.cells, palette[r.cell_class])
        _lines(ax, r)
        s = r.stats
        _frame(ax, _BOX, f"{m}: {s['point_evaluations']} point, {s['interval_evaluations']} "
                         "interval evaluations")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("implicit-locate", "Boundary location: midpoint, linear, bisection",
        "The same coarse cells (depth 3) with the crossing on each edge at the midpoint, by "
        "linear interpolation and by bisection; the true circle in grey.")
def _locate(path):
    plt = _plt()
    fig, axs = plt.subplots(1, 3, figsize=(11, 4))
    t = np.linspace(0, 2 * np.pi, 400)
    for ax, loc in zip(axs, I.LOCATE):
        r = I.curve("x^2 + y^2 - 1", (-1.5, 1.5, -1.5, 1.5), method="interval", depth=3, locate=loc)
        ax.plot(np.cos(t), np.sin(t), color="0.7", lw=3)
        _cells(ax, r.cells[r.cell_class == 2], [(0.9, 0.9, 1, 1)] * int((r.cell_class == 2).sum()))
        _lines(ax, r, "crimson")
        for p in r.polylines:
            ax.plot(p[:, 0], p[:, 1], ".", color="crimson")
        _frame(ax, (-1.5, 1.5, -1.5, 1.5), loc)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("implicit-four-eight", "Adaptive 4-8 mesh of a curve",
        "Conforming longest-edge bisection refined where intervals cannot exclude the curve; "
        "marching triangles on the leaves (no ambiguous cases, no cracks).")
def _four_eight(path):
    plt = _plt()
    r = I.curve(_CASSINI, _BOX, method="four-eight", depth=5)
    fig, ax = plt.subplots(figsize=(5, 5))
    from matplotlib.collections import PolyCollection

    ax.add_collection(PolyCollection(r.triangles, facecolors="none", edgecolors=(0, 0, 0, 0.4),
                                     linewidths=0.3))
    _lines(ax, r, "crimson")
    _frame(ax, _BOX, f"4-8 mesh: {len(r.triangles)} triangles")
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("implicit-surfaces", "Implicit surfaces by marching cubes",
        "Sphere, torus, a genus-2 union of tori and the gyroid (clipped by the box), meshed with "
        "the interval octree (same mesh as the uniform grid).")
def _surfaces(path):
    items = []
    for name, expr, box, n in [
        ("sphere", "x^2 + y^2 + z^2 - 1", (-1.2, 1.2) * 3, 24),
        ("torus", "(sqrt(x^2 + y^2) - 0.7)^2 + z^2 - 0.09", (-1.1, 1.1, -1.1, 1.1, -0.5, 0.5), 32),
        ("genus 2", "min((sqrt((x+0.9)^2 + y^2) - 0.9)^2 + z^2 - 0.09, "
                    "(sqrt((x-0.9)^2 + y^2) - 0.9)^2 + z^2 - 0.09)", (-2.3, 2.3, -1.3, 1.3, -0.5, 0.5), 40),
        ("gyroid", "sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)", (-3.2, 3.2) * 3, 28),
    ]:
        m = I.surface(expr, box, method="interval", resolution=n)
        items.append((m, f"{name}: chi = {m.euler_characteristic}"))
    panels(path, items, cols=4, wire=False, creases=False)


_ORACLE_CASES = [
    ("x^3 - 3 x y^2 + 0.7", "x^3 - 3*x*y^2 + 0.7", (0.6, 0.35)),
    ("Cassini oval", "(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5", (0.9, 0.4)),
    ("sin(3x + y) + cos(xy)", "sin(3*x + y) + cos(x*y)", (0.3, -0.4)),
]


@figure("implicit-oracle-convergence", "Overestimation of the four range oracles",
        "w(F(X)) / w(f(X)) - 1 on boxes c +- h shrinking around a point (w(f) from dense "
        "sampling), log-log; the legend gives each oracle's convergence order, the fitted slope of "
        "the excess width w(F) - w(f) against h (the plotted ratio - 1 falls with slope order - "
        "1): Moore's intervals keep a constant ratio above 1 (order 1), affine, mean-value and "
        "Taylor forms tend to 1 (order 2; affine arithmetic only where f is polynomial, as its "
        "sin and cos go through intervals).")
def _oracle_convergence(path):
    plt = _plt()
    sizes = np.geomspace(0.2, 3e-4, 9)
    fig, axs = plt.subplots(1, len(_ORACLE_CASES), figsize=(4.2 * len(_ORACLE_CASES), 4))
    styles = {"interval": "o-", "affine": "s-", "mean-value": "^-", "taylor": "v-", "best": "k--"}
    for ax, (name, expr, c) in zip(axs, _ORACLE_CASES):
        q = I.overestimation(expr, c, sizes)
        for o in I.ORACLES:
            ax.loglog(sizes, np.maximum(q["ratio"][o] - 1, 1e-7), styles[o], ms=4,
                      label=f"{o} (order {q['order'][o]:.2f})")
        ax.set_xlabel("half-width h")
        ax.set_title(f"{name} at {c}", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(True, which="both", lw=0.3)
    axs[0].set_ylabel("w(F) / w(f) - 1")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("implicit-oracle-cells", "Cells each oracle keeps",
        "The same Cassini oval at the same depth (6) on the interval quadtree, with each range "
        "oracle: the finest cells it cannot exclude (red: boundary, yellow: undecided), and "
        "their counts; the centred forms and affine arithmetic keep fewer than Moore's intervals.")
def _oracle_cells(path):
    plt = _plt()
    f = "(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5"
    palette = np.array([[1, 1, 1, 1], [0.6, 0.75, 1, 1], [1, 0.45, 0.4, 1], [1, 0.9, 0.3, 1]])
    fig, axs = plt.subplots(1, len(I.ORACLES), figsize=(3.3 * len(I.ORACLES), 3.6))
    for ax, o in zip(axs, I.ORACLES):
        r = I.curve(f, _BOX, method="interval", depth=6, oracle=o)
        _cells(ax, r.cells, palette[r.cell_class], lw=0.2)
        _lines(ax, r)
        kept = int((r.cell_class >= 2).sum())
        _frame(ax, _BOX, f"{o}\n{kept} cells kept, {r.stats['oracle_evaluations']} boxes tested")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
