"""Gallery figures of the limit surface: evaluation, tessellation, closest points and
face-varying interpolation modes."""
from __future__ import annotations

import numpy as np

from .. import _lisse, shapes
from . import draw_mesh, figure, panels
from ..limit import FVAR_MODES, SubdivisionSurface, refine_face_varying
from ..subdivision import subdivide


def _creased_cube():
    """The figures' cage: a cube whose top edge loop is infinitely sharp, and its limit."""
    cage = shapes.cube()
    e = np.asarray(cage.edges)
    z = np.asarray(cage.points)[:, 2]
    top = np.flatnonzero((z[e[:, 0]] > 0) & (z[e[:, 1]] > 0))
    cage.set_edge_sharpness(e[top], np.full(len(top), 10.0))
    return cage, SubdivisionSurface(cage)


@figure("limit-surface", "Cage, level 2 and the exact limit surface",
        "A cube with one infinitely sharp edge loop: its Catmull-Clark cage, the mesh after two "
        "levels, and the limit surface evaluated exactly (8 x 8 isoparametric quads per face, "
        "unit normals in dark blue), with the closest limit points (orange) of points around it.")
def _limit(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    cage, surf = _creased_cube()
    tess, normals = surf.tessellate(8)
    fig = plt.figure(figsize=(9.6, 3.4))
    items = [(cage, "cage"), (subdivide(cage, levels=2), "level 2"), (tess, "limit, normals")]
    axes = []
    for i, (mesh, title) in enumerate(items):
        ax = fig.add_subplot(1, 3, i + 1, projection="3d")
        draw_mesh(ax, mesh, title, elev=24, azim=-58)
        axes.append(ax)
    p = np.asarray(tess.points)
    sel = np.arange(0, len(p), 5)
    seg = np.stack([p[sel], p[sel] + 0.12 * normals[sel]], axis=1)
    axes[2].add_collection3d(Line3DCollection(seg, colors="navy", linewidths=0.5))
    rng = np.random.default_rng(3)
    q = rng.normal(size=(24, 3))
    q = 0.75 * q / np.linalg.norm(q, axis=1, keepdims=True)
    _, _, pos, _ = surf.closest_point(q)
    axes[2].add_collection3d(Line3DCollection(np.stack([q, pos], axis=1), colors="darkorange",
                                              linewidths=0.8))
    axes[2].scatter(*pos.T, color="darkorange", s=6, depthshade=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def mean_curvature(r):
    """Mean curvature H = (E N - 2 F M + G L) / (2 (E G - F^2)) from an evaluation with
    derivatives=2 (first fundamental form E, F, G of du, dv; second L, M, N of the second
    derivatives along the unit normal); sign: positive where the surface bends away from the
    normal du x dv."""
    n = np.cross(r.du, r.dv)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    E, F, G = (np.einsum("ij,ij->i", a, b) for a, b in ((r.du, r.du), (r.du, r.dv), (r.dv, r.dv)))
    L, M, N = (np.einsum("ij,ij->i", a, n) for a in (r.duu, r.duv, r.dvv))
    return (E * N - 2 * F * M + G * L) / (2 * (E * G - F * F))


@figure("limit-curvature", "Cage, level 2 and the limit shaded by mean curvature",
        "A cube with one infinitely sharp edge loop: its Catmull-Clark cage, the mesh after two "
        "levels, and the exact limit surface (16 x 16 samples per face) coloured by its mean "
        "curvature H = (EN - 2FM + GL) / (2(EG - F^2)) from evaluate's second derivatives "
        "(outward normals, so the convex surface has H < 0: red is flat, as the top face bounded "
        "by the crease loop, blue the most bent), with the isoparametric lines u, v = k/4 of "
        "every face in black.")
def _curvature(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    cage, surf = _creased_cube()
    rate = 16
    g = np.linspace(0.0, 1.0, rate + 1)
    U, V = np.meshgrid(g, g)
    grid = np.column_stack([U.ravel(), V.ravel()])
    nf = cage.n_faces
    faces = np.repeat(np.arange(nf, dtype=np.int32), len(grid))
    r = surf.evaluate(faces, np.tile(grid, (nf, 1)), derivatives=2)
    P = r.positions.reshape(nf, rate + 1, rate + 1, 3)
    H = mean_curvature(r).reshape(nf, rate + 1, rate + 1)
    quads, hq = [], []
    for f in range(nf):
        for j in range(rate):
            for i in range(rate):
                quads.append([P[f, j, i], P[f, j, i + 1], P[f, j + 1, i + 1], P[f, j + 1, i]])
                hq.append(H[f, j:j + 2, i:i + 2].mean())
    quads, hq = np.asarray(quads), np.asarray(hq)
    elev, azim = 24, -58
    el, az = np.radians(elev), np.radians(azim)
    view = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    normal = np.cross(quads[:, 1] - quads[:, 0], quads[:, 3] - quads[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    light = 0.55 + 0.45 * np.abs(normal @ view)
    norm = matplotlib.colors.Normalize(vmin=np.percentile(hq, 2), vmax=np.percentile(hq, 98))
    cmap = plt.get_cmap("coolwarm")
    colours = cmap(norm(hq))
    colours[:, :3] *= light[:, None]
    fig = plt.figure(figsize=(10.4, 3.6))
    for k, (mesh, title) in enumerate([(cage, "cage"), (subdivide(cage, levels=2), "level 2")]):
        ax = fig.add_subplot(1, 3, k + 1, projection="3d")
        draw_mesh(ax, mesh, title, elev=elev, azim=azim)
    ax = fig.add_subplot(1, 3, 3, projection="3d")
    ax.add_collection3d(Poly3DCollection(quads, facecolors=colours, edgecolors="none"))
    # Isoparametric lines as segments between samples, the ones on the far side (normal away
    # from the viewer: the shape is convex) left out.
    Nn = r.normals.reshape(nf, rate + 1, rate + 1, 3)
    segs = []
    for f in range(nf):
        for k in range(0, rate + 1, rate // 4):
            for line, nrm in ((P[f, k, :], Nn[f, k, :]), (P[f, :, k], Nn[f, :, k])):
                front = (nrm[:-1] + nrm[1:]) @ view > 0
                segs.extend(np.stack([line[:-1], line[1:]], axis=1)[front])
    ax.add_collection3d(Line3DCollection(segs, colors="black", linewidths=0.5))
    lo, hi = P.reshape(-1, 3).min(axis=0), P.reshape(-1, 3).max(axis=0)
    c, h = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(c[0] - h, c[0] + h), ax.set_ylim(c[1] - h, c[1] + h), ax.set_zlim(c[2] - h, c[2] + h)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    ax.set_title("limit, mean curvature", fontsize=10)
    sm = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, shrink=0.6, pad=0.02, label="H")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _seam_grid():
    """A 3 x 3 quad grid whose UVs are two islands (a seam down the middle column's left edge)."""
    n = 4
    xs, ys = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float))
    pts = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(n * n)])
    faces = [[j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i]
             for j in range(n - 1) for i in range(n - 1)]
    mesh = _lisse.mesh.Mesh(pts, faces)
    uv, index = [], {}
    corners = []
    for f in faces:
        for v in f:
            x, y = pts[v, 0], pts[v, 1]
            island = 0 if (x < 1 or (x == 1 and any(pts[w, 0] < 1 for w in f))) else 1
            key = (v, island)
            if key not in index:
                index[key] = len(uv)
                wobble = 0.04 * ((x + y) % 2)  # a non-affine layout: smoothing shows
                uv.append((x / 3 + 0.08 * island + wobble, y / 3))
            corners.append(index[key])
    return mesh, np.asarray(uv), np.asarray(corners, dtype=np.int32)


@figure("fvar-modes", "Face-varying UVs under OpenSubdiv's six linear-interpolation modes",
        "A flat 3 x 3 grid whose UVs form two islands split by a seam, refined three levels; "
        "each panel draws the refined UV layout with a checker texture. 'none' smooths the "
        "island boundaries and shrinks their corners, 'corners-only' pins the corners, "
        "'boundaries' keeps boundaries piecewise linear, 'all' is bilinear.")
def _fvar(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    mesh, uv, idx = _seam_grid()
    fig, axes = plt.subplots(1, len(FVAR_MODES), figsize=(2.3 * len(FVAR_MODES), 2.6))
    for ax, mode in zip(axes, FVAR_MODES):
        values, indices = refine_face_varying(mesh, uv, idx, level=3, mode=mode,
                                              boundary="edge-and-corner")
        quads = values[indices.reshape(-1, 4)]
        centre = quads.mean(axis=1)
        checker = (np.floor(centre[:, 0] * 12) + np.floor(centre[:, 1] * 12)) % 2
        colours = np.where(checker[:, None] > 0, [0.2, 0.3, 0.5], [0.85, 0.88, 0.95])
        ax.add_collection(PolyCollection(quads, facecolors=colours, edgecolors="none"))
        ax.plot(*uv.T, ".", color="crimson", ms=3)
        ax.set_xlim(-0.05, 1.15)
        ax.set_ylim(-0.05, 1.05)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(mode, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ["panels"]
