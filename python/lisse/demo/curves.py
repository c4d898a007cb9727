"""Gallery figures for curves and surfaces (registered into lisse.demo.FIGURES on import)."""
from __future__ import annotations

import numpy as np

from .. import curves as C
from .. import surfaces as S
from .. import svg
from . import draw_mesh, figure


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)


@figure("curves-de-casteljau", "De Casteljau's construction",
        "A cubic Bézier at t = 0.4: the control polygon, the repeated convex combinations of each "
        "level and the point they converge to; right, the split halves.")
def _de_casteljau(path):
    plt = _plt()
    P = np.array([[0, 0], [1, 2.2], [3, 2.4], [4, 0.2]])
    b = C.Bezier(P)
    t = 0.4
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    x = b.evaluate(np.linspace(0, 1, 200))
    ax[0].plot(*x.T, "k", lw=2)
    Q = P.astype(float)
    colors = ["tab:gray", "tab:blue", "tab:green", "tab:red"]
    for level in range(4):
        ax[0].plot(*Q.T, "o-", color=colors[level], ms=5, lw=1)
        Q = (1 - t) * Q[:-1] + t * Q[1:]
    ax[0].set_title("levels of (1-t) P_i + t P_{i+1}, t = 0.4", fontsize=9)
    left, right = b.split(t)
    for c, col in ((left, "tab:blue"), (right, "tab:orange")):
        ax[1].plot(*c.evaluate(np.linspace(0, 1, 100)).T, color=col, lw=2)
        ax[1].plot(*c.control_points.T, "o--", color=col, ms=4, lw=0.8)
    ax[1].set_title("split at t = 0.4: two cubics, same curve", fontsize=9)
    for a in ax:
        a.set_aspect("equal")
    _save(fig, path)


@figure("curves-bernstein", "Bernstein basis and Bernstein approximation",
        "The Bernstein polynomials of degree 1 to 5 (a partition of unity), and the Bernstein "
        "polynomials B_n(f) of f(x) = |x - 1/2| + sin(6x)/4 for n = 5, 20, 100: uniform but slow "
        "convergence.")
def _bernstein(path):
    plt = _plt()
    fig, ax = plt.subplots(1, 6, figsize=(18, 3))
    x = np.linspace(0, 1, 300)
    for n in range(1, 6):
        B = C.bernstein_basis(n, x)
        ax[n - 1].plot(x, B)
        ax[n - 1].set_title(f"n = {n}", fontsize=9)
    f = lambda s: np.abs(s - 0.5) + np.sin(6 * s) / 4
    ax[5].plot(x, f(x), "k", lw=2, label="f")
    for n in (5, 20, 100):
        nodes = np.arange(n + 1) / n
        approx = C.Bezier(np.column_stack([nodes, f(nodes)])).evaluate(x, method="de-casteljau")
        ax[5].plot(approx[:, 0], approx[:, 1], label=f"B_{n}(f)")
    ax[5].legend(fontsize=7)
    ax[5].set_title("Bernstein approximation", fontsize=9)
    _save(fig, path)


@figure("curves-degree-elevation", "Degree elevation",
        "A cubic elevated to degrees 4, 6 and 12: the same curve, control polygons converging "
        "to it.")
def _elevation(path):
    plt = _plt()
    b = C.Bezier([[0, 0], [1, 3], [3, -1], [4, 2]])
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(*b.evaluate(np.linspace(0, 1, 200)).T, "k", lw=2.5, label="curve")
    for k, col in ((0, "tab:gray"), (1, "tab:blue"), (3, "tab:green"), (9, "tab:red")):
        e = b.elevate(k)
        ax.plot(*e.control_points.T, "o-", color=col, ms=3, lw=1, label=f"degree {e.degree}")
    ax.legend(fontsize=8)
    ax.set_aspect("equal")
    _save(fig, path)


@figure("curves-bspline-basis", "B-spline basis functions: clamped vs uniform",
        "Cubic B-spline basis functions over their knots (ticks): clamped (end knots repeated, "
        "the curve interpolates its end points) and uniform unclamped (all translates of one "
        "function); below, a non-uniform clamped vector with a double knot.")
def _bspline_basis(path):
    plt = _plt()
    fig, ax = plt.subplots(3, 1, figsize=(8, 7))
    for a, (U, title) in zip(ax, [(C.uniform_knots(8, 3), "clamped uniform"),
                                  (C.uniform_knots(8, 3, clamped=False), "uniform (unclamped)"),
                                  (np.array([0, 0, 0, 0, .2, .5, .5, .8, 1, 1, 1, 1]), "non-uniform, double knot at 0.5")]):
        lo, hi = U[3], U[len(U) - 4]
        x = np.linspace(lo, hi, 600)
        M = C.bspline_basis_matrix(U, 3, x)
        a.plot(x, M)
        a.plot(U, np.zeros_like(U) - 0.05, "k|", ms=12)
        a.set_title(title, fontsize=9)
    _save(fig, path)


@figure("curves-nurbs-circle", "The NURBS circle",
        "The 9-point quadratic NURBS circle (weights 1 and sqrt(2)/2) with its control polygon, "
        "and its radius error over 100,000 samples: a few units in the last place.")
def _circle(path):
    plt = _plt()
    c = C.nurbs_circle()
    t = np.linspace(0, 1, 100_000)
    p = c.evaluate(t)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(*p.T, "k", lw=2)
    ax[0].plot(*c.control_points.T, "o--", color="tab:red")
    for q, w in zip(c.control_points[:-1], c.weights[:-1]):
        ax[0].annotate(f"{w:.3f}", q, fontsize=7, xytext=(4, 4), textcoords="offset points")
    ax[0].set_aspect("equal")
    ax[1].plot(t, np.linalg.norm(p, axis=1) - 1, lw=0.3)
    ax[1].set_title(f"|C(t)| - 1, max {np.abs(np.linalg.norm(p, axis=1) - 1).max():.1e}", fontsize=9)
    _save(fig, path)


def _net(ax, P):
    for i in range(P.shape[0]):
        ax.plot(*P[i].T, color="tab:red", lw=0.8, marker="o", ms=2)
    for j in range(P.shape[1]):
        ax.plot(*P[:, j].T, color="tab:red", lw=0.8)


@figure("surfaces-bicubic-patch", "A bicubic Bézier patch and its control net",
        "16 control points (red net) and the patch tessellated on a 24 x 24 grid.")
def _bicubic(path):
    plt = _plt()
    g = np.linspace(0, 3, 4)
    P = np.zeros((4, 4, 3))
    P[..., 0], P[..., 1] = g[:, None], g[None, :]
    P[..., 2] = [[0, 0.5, 0.5, 0], [0.5, 2, 1.5, 0.5], [0.3, 1.5, -1, 0.3], [0, 0.2, 0.5, 0]]
    m = S.tessellate(S.BezierPatch(P), 24, 24)
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    draw_mesh(ax, m, wire=False)
    _net(ax, P)
    _save(fig, path)


@figure("surfaces-bezier-triangle", "A cubic Bézier triangle",
        "Barycentric de Casteljau on 10 control points, tessellated on a triangular grid.")
def _triangle(path):
    plt = _plt()
    n = 3
    pts = []
    for j in range(n + 1):
        for i in range(n + 1 - j):
            s, t = i / n, j / n
            pts.append([s + 0.5 * t, t * np.sqrt(3) / 2, 0.8 * np.sin(np.pi * s) * np.sin(np.pi * t) * 3 if 0 < i and 0 < j and i + j < n else 0.0])
    P = np.array(pts)
    tri = S.BezierTriangle(P, n)
    m = S.tessellate_triangle(tri, 16)
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    draw_mesh(ax, m, wire=True, elev=30)
    ax.plot(*P.T, "o", color="tab:red", ms=4)
    _save(fig, path)


@figure("surfaces-coons", "A Coons patch",
        "Bilinearly blended from four boundary curves (a cubic, a quadratic NURBS, a B-spline "
        "and a line); the patch reproduces each boundary exactly.")
def _coons(path):
    plt = _plt()
    bottom = C.Bezier([[0, 0, 0], [1, -0.3, 0.8], [2, 0.3, -0.5], [3, 0, 0]])
    top = C.Bezier([[0, 3, 0.5], [1.5, 3.5, 1.5], [3, 3, 0.2]], [1, 2, 1])
    left = C.BSpline([[0, 0, 0], [-0.4, 1, 0.6], [0.3, 2, -0.4], [0, 3, 0.5]], C.uniform_knots(4, 2), 2)
    right = C.Bezier([[3, 0, 0], [3, 3, 0.2]])
    patch = S.CoonsPatch(bottom, top, left, right)
    m = S.tessellate(patch, 24, 24)
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    draw_mesh(ax, m, wire=False)
    for c in (bottom, top, left, right):
        ax.plot(*c.evaluate(np.linspace(*c.domain, 100)).T, color="crimson", lw=2.5)
    _save(fig, path)


@figure("surfaces-revolution", "The revolution surface of g",
        "g(x) = -4/9 x^6 + 17/9 x^4 - 22/9 x^2 + 1 on [-1, 1] revolved about its axis: a closed "
        "surface (seam welded, both poles single vertices), shown with its profile.")
def _revolution(path):
    plt = _plt()
    g = lambda x: -4 / 9 * x ** 6 + 17 / 9 * x ** 4 - 22 / 9 * x ** 2 + 1
    rev = S.RevolutionSurface(g, (-1, 1))
    m = S.tessellate(rev, 48, 48)
    fig = plt.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    x = np.linspace(-1, 1, 300)
    ax.plot(x, g(x), "k", lw=2)
    ax.set_title("profile g", fontsize=9)
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    draw_mesh(ax, m, wire=False, elev=15, title=f"closed: {m.is_closed}")
    _save(fig, path)


@figure("curves-adaptive-sampling", "Uniform vs adaptive sampling",
        "The same chord tolerance 1e-3: uniform samples need many more points than adaptive "
        "sampling (flatness test at randomised probes, split at a randomised middle).")
def _sampling(path):
    plt = _plt()
    f = lambda t: np.column_stack([t, np.exp(-200 * (t - 0.7) ** 2) + 0.1 * t])
    tol = 1e-3
    t, pts = C.sample_adaptive(f, (0, 1), tol)
    dense = f(np.linspace(0, 1, 20001))
    n = 4
    while C.polyline_distance(dense, f(np.linspace(0, 1, n))).max() > tol:
        n = int(n * 1.25) + 1
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.5), sharey=True)
    ax[0].plot(*f(np.linspace(0, 1, n)).T, ".-", ms=3, lw=0.7)
    ax[0].set_title(f"uniform: {n} points", fontsize=9)
    ax[1].plot(*pts.T, ".-", ms=3, lw=0.7, color="tab:green")
    ax[1].set_title(f"adaptive: {len(t)} points", fontsize=9)
    _save(fig, path)


@figure("surfaces-48-mesh", "An adaptive 4-8 mesh",
        "Conforming longest-edge bisection of a flat sheet with a local bump (tolerance 2e-3): "
        "the parameter domain (left) and the surface (right).")
def _mesh48(path):
    plt = _plt()
    n = 10
    U = C.uniform_knots(n, 3)
    g = np.array([U[i + 1:i + 4].mean() for i in range(n)])  # Greville: x(u) = u, y(v) = v
    P = np.zeros((n, n, 3))
    P[..., 0], P[..., 1] = g[:, None], g[None, :]
    P[2, 2, 2] = 0.6
    P[7, 6, 2] = -0.3
    U = C.uniform_knots(n, 3)
    surf = S.BSplineSurface(P, U, U, 3, 3)
    m, uv = S.tessellate_48(surf, 2e-3, return_uv=True)
    fig = plt.figure(figsize=(11, 5))
    ax = fig.add_subplot(1, 2, 1)
    tris = np.asarray(m.faces)
    ax.triplot(uv[:, 0], uv[:, 1], tris, lw=0.3)
    ax.set_aspect("equal")
    ax.set_title(f"{m.n_faces} triangles", fontsize=9)
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    draw_mesh(ax, m, wire=True, elev=35)
    _save(fig, path)


def glyph_path_data(text: str = "g&S") -> str:
    """SVG path data of a text's outline (DejaVu Sans via matplotlib's TextPath: moves, lines,
    quadratic and cubic Béziers, closes); also the SVG tests' input."""
    from matplotlib.path import Path as MPath
    from matplotlib.textpath import TextPath

    tp = TextPath((0, 0), text, size=100)
    v, codes = tp.vertices.tolist(), tp.codes
    letters = {MPath.MOVETO: "M", MPath.LINETO: "L", MPath.CURVE3: "Q", MPath.CURVE4: "C"}
    points = {MPath.MOVETO: 1, MPath.LINETO: 1, MPath.CURVE3: 2, MPath.CURVE4: 3}
    out, i = [], 0
    while i < len(codes):
        c = codes[i]
        if c in letters:
            k = points[c]
            out.append(letters[c] + " ".join(f"{x!r} {y!r}" for x, y in v[i:i + k]))
            i += k
        else:
            if c == MPath.CLOSEPOLY:
                out.append("Z")
            i += 1
    return " ".join(out)


@figure("svg-glyph", "An SVG glyph flattened",
        "The outline of 'g&S' (DejaVu Sans via matplotlib's TextPath) written as SVG path data, "
        "parsed into quadratic and cubic Bézier segments and flattened to tolerances 2 and 0.05.")
def _glyph(path):
    plt = _plt()
    p = svg.parse_path(glyph_path_data("g&S"))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for a, tol in zip(ax, (2.0, 0.05)):
        lines = svg.flatten_path(p, tol)
        for ln in lines:
            a.plot(*ln.T, ".-", ms=2, lw=0.8)
        a.set_title(f"tolerance {tol}: {sum(len(x) for x in lines)} points", fontsize=9)
        a.set_aspect("equal")
    _save(fig, path)
