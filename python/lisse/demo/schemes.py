"""Gallery figures for lisse.schemes: one cage through every scheme, the curve schemes on one
control polygon, the icosphere levels with their table. Registered on import."""
from __future__ import annotations

import numpy as np

from .. import _lisse, schemes
from . import figure, panels


def _triangulated_cube():
    """The unit cube as 12 triangles, stretched a little so the schemes' differences show."""
    from .. import shapes

    c = shapes.cube()
    f = np.asarray(c.face_vertices).reshape(-1, 4)
    p = np.asarray(c.points) * [1.4, 1.0, 0.8]
    return _lisse.mesh.Mesh(p, np.vstack([f[:, [0, 1, 2]], f[:, [0, 2, 3]]]))


@figure("schemes-surfaces", "One cage through every scheme",
        "A stretched, triangulated cube (12 triangles) refined 3 levels by each scheme lisse has "
        "beyond OpenSubdiv: Doo-Sabin (dual), sqrt3 (Kobbelt), 4-8 (Velho-Zorin, 2 bisections "
        "per level), modified butterfly (interpolating), Loop with Warren's weights and the "
        "linear midpoint split.")
def _surfaces(path):
    cage = _triangulated_cube()
    items = [(cage, "cage")]
    for scheme in schemes.SURFACE_SCHEMES:
        levels = 2 if scheme == "four-eight" else 3
        r = schemes.subdivide(cage, scheme, levels)
        items.append((r, f"{scheme} L{levels} ({r.n_faces} faces)"))
    panels(path, items, cols=4, wire=False)


@figure("schemes-curves", "Curve schemes on one control polygon",
        "The same closed polygon (grey) after 5 levels of Chaikin, de Rham (ratio 0.1), "
        "Lane-Riesenfeld degree 5, cubic B-spline and the four-point scheme (interpolating); "
        "the last panel keeps two tagged corners sharp.")
def _curves(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    poly = np.array([[0, 0], [2, -0.5], [3, 1], [2.2, 2.4], [1, 1.6], [-0.4, 2.2], [-0.8, 0.8]], float)
    runs = [("chaikin", {}), ("de-rham", {"ratio": 0.1}), ("lane-riesenfeld", {"degree": 5}),
            ("cubic-bspline", {}), ("four-point", {}), ("cubic-bspline", {"corners": [1, 4]})]
    fig, axes = plt.subplots(1, len(runs), figsize=(3 * len(runs), 3.2))
    closed = np.vstack([poly, poly[:1]])
    for ax, (scheme, kw) in zip(axes, runs):
        c = schemes.subdivide_curve(poly, scheme, 5, closed=True, **kw)
        c = np.vstack([c, c[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "-o", color="0.6", lw=0.8, ms=3)
        ax.plot(c[:, 0], c[:, 1], color="tab:blue", lw=1.6)
        title = scheme + ("" if not kw else " " + ", ".join(f"{k}={v}" for k, v in kw.items()))
        ax.set_title(title, fontsize=8)
        ax.set_aspect("equal")
        ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("schemes-icosphere", "The icosphere, levels 0-4",
        "The icosahedron split 1->4 with new vertices pushed to the unit sphere; per level: "
        "triangles, edge length (min / mean / max) and the largest distance of the flat "
        "triangles from the sphere over the whole surface.")
def _icosphere(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from . import draw_mesh

    rows = schemes.icosphere_table(range(5))
    fig = plt.figure(figsize=(15, 4.2))
    for i, row in enumerate(rows):
        ax = fig.add_subplot(1, 5, i + 1, projection="3d")
        draw_mesh(ax, schemes.icosphere(i), f"level {i}", wire=i < 4)
        ax.text2D(0.02, -0.08,
                  f"{row['triangles']} triangles\nedge {row['edge_min']:.3f} / {row['edge_mean']:.3f}"
                  f" / {row['edge_max']:.3f}\ndeviation {row['deviation']:.4f}",
                  transform=ax.transAxes, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
