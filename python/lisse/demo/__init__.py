"""`lisse demo`: a gallery of real work, rendered off-screen with matplotlib (Agg) into PNG files
and an index.html that shows them. Each figure is one function registered in FIGURES; later
features add theirs."""
from __future__ import annotations

import html
import os
from pathlib import Path

import numpy as np

from .. import shapes

FIGURES = []  # (file stem, title, caption, function(path))


def figure(stem, title, caption):
    def register(fn):
        FIGURES.append((stem, title, caption, fn))
        return fn
    return register


def _corpus_dir():
    """OpenSubdiv's regression shapes: LISSE_CORPUS, else the copy in a checkout's tests/data
    (a wheel does not carry them)."""
    env = os.environ.get("LISSE_CORPUS")
    candidates = [Path(env)] if env else []
    here = Path(__file__).resolve()
    candidates += [p / "tests" / "data" / "opensubdiv" for p in here.parents]
    for c in candidates:
        if (c / "catmark_cube.obj").exists():
            return c
    return None


def _shade(mesh, view_dir):
    """Per-triangle colours from a headlight, plus the fan triangles."""
    from ..convert import triangulate

    p = np.asarray(mesh.points)
    tris = triangulate(mesh)
    n = np.cross(p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    light = np.abs(n @ view_dir)
    return tris, 0.25 + 0.7 * light


def draw_mesh(ax, mesh, title=None, creases=True, wire=True, elev=25, azim=-60, color=(0.55, 0.7, 0.9)):
    """Draws a lisse.Mesh on a 3-D matplotlib axis; crease edges in red, thicker when sharper."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    p = np.asarray(mesh.points)
    e, a = np.radians(elev), np.radians(azim)
    view = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    tris, light = _shade(mesh, view)
    holes = np.asarray(mesh.holes)
    if holes.any():
        keep = np.repeat(~holes, np.asarray(mesh.face_sizes) - 2)
        tris, light = tris[keep], light[keep]
    rgb = np.clip(np.outer(light, color), 0, 1)
    ax.add_collection3d(Poly3DCollection(p[tris], facecolors=rgb, edgecolors="none", linewidths=0))
    edges = np.asarray(mesh.edges)
    if wire and mesh.n_faces < 5000:
        ax.add_collection3d(Line3DCollection(p[edges], colors=(0.1, 0.1, 0.2, 0.35), linewidths=0.4))
    if creases:
        s = np.asarray(mesh.edge_sharpness)
        sharp = s > 0
        if sharp.any():
            # thinner on fine meshes, where crease edges are short and many
            scale = 1.0 if mesh.n_faces < 2000 else 0.4
            widths = scale * (0.8 + 2.2 * np.minimum(s[sharp], 10) / 10)
            ax.add_collection3d(Line3DCollection(p[edges[sharp]], colors="crimson", linewidths=widths))
        c = np.asarray(mesh.vertex_sharpness) > 0
        if c.any():
            ax.scatter(*p[c].T, color="darkorange", s=18, depthshade=False)
    lo, hi = p.min(axis=0), p.max(axis=0)
    mid, r = (lo + hi) / 2, (hi - lo).max() / 2 or 1.0
    ax.set_xlim(mid[0] - r, mid[0] + r)
    ax.set_ylim(mid[1] - r, mid[1] + r)
    ax.set_zlim(mid[2] - r, mid[2] + r)
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=9)


def panels(path, items, cols=None, size=3.0, **kw):
    """Saves a row (or grid) of meshes: items are (mesh, title) pairs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = cols or len(items)
    rows = (len(items) + cols - 1) // cols
    fig = plt.figure(figsize=(size * cols, size * rows))
    for i, (mesh, title) in enumerate(items):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        draw_mesh(ax, mesh, title, **kw)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@figure("control-meshes", "Control meshes with their creases",
        "OpenSubdiv regression shapes read from OBJ with their `t crease` / `t corner` tags: "
        "crease edges in red (thicker = sharper), corners in orange.")
def _control_meshes(path):
    from .. import read

    corpus = _corpus_dir()
    names = ["catmark_cube_creases1", "catmark_torus_creases0", "catmark_pyramid_creases0",
             "catmark_chaikin0", "catmark_tent_creases0", "loop_icos_semisharp"]
    if corpus is not None:
        items = [(read(str(corpus / f"{n}.obj")), n) for n in names]
    else:  # a fresh clone without the corpus beside it: the same ideas, built here
        items = [(shapes.creased_cube([0, 1, 2, 3]), "cube, creases 0-3"),
                 (shapes.torus(16, 8, crease_ring=2.5), "torus, crease ring 2.5")]
    panels(path, items, cols=3)


# The figures of each area register themselves when their module is imported.
FIGURE_MODULES = ["subdiv", "schemes", "curves", "implicit", "limit"]


def build_gallery(out_dir="gallery") -> Path:
    """Renders every registered figure into out_dir and writes out_dir/index.html."""
    import importlib

    for name in FIGURE_MODULES:
        importlib.import_module(f"{__package__}.{name}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    blocks = []
    for stem, title, caption, fn in FIGURES:
        png = out / f"{stem}.png"
        fn(png)
        blocks.append(f"<section><h2>{html.escape(title)}</h2><p>{html.escape(caption)}</p>"
                      f"<img src=\"{png.name}\" alt=\"{html.escape(title)}\"></section>")
    page = ("<!doctype html><html><head><meta charset=\"utf-8\"><title>lisse gallery</title>"
            "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}img{max-width:100%}"
            "</style></head><body><h1>lisse gallery</h1>" + "\n".join(blocks) + "</body></html>")
    index = out / "index.html"
    index.write_text(page, encoding="utf-8")
    return index
