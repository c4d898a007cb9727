"""Procedural cages: cubes, grids, tori, icosahedra, surfaces of revolution with crease rings, the
umbilic torus. Used by the gallery, the tests and the benchmarks."""
from __future__ import annotations

import numpy as np

from . import _lisse
from ._validate import check_elements, count_argument, real_array

# bytes per face of a procedural cage (its numpy arrays and the half-edge Mesh): huge counts are
# refused by the memory limit before anything is built
_FACE_BYTES = 400


def cube(size: float = 1.0) -> "_lisse.mesh.Mesh":
    """Axis-aligned cube of side `size` centred at the origin, 6 outward quads."""
    p = (np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float) - 0.5) * size
    f = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [1, 3, 7, 5], [3, 2, 6, 7], [2, 0, 4, 6]]
    return _lisse.mesh.Mesh(p, np.array(f))


def creased_cube(sharpness) -> "_lisse.mesh.Mesh":
    """A cube whose 12 edges all get `sharpness` (a number, or one per edge)."""
    m = cube()
    s = real_array(sharpness, "sharpness")
    m.edge_sharpness = np.broadcast_to(s, (m.n_edges,)).copy() if s.ndim == 0 \
        else np.resize(s, m.n_edges)
    return m


def grid(nx: int = 3, ny: int = 3, size: float = 1.0) -> "_lisse.mesh.Mesh":
    """Open nx x ny grid of quads in the z = 0 plane."""
    nx, ny = count_argument(nx, "nx", 1), count_argument(ny, "ny", 1)
    check_elements((nx + 1) * (ny + 1), f"grid: {nx} x {ny} quads", _FACE_BYTES)
    xs, ys = np.meshgrid(np.linspace(0, size, nx + 1), np.linspace(0, size, ny + 1))
    p = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    a = (j * (nx + 1) + i).ravel()
    return _lisse.mesh.Mesh(p, np.column_stack([a, a + 1, a + nx + 2, a + nx + 1]))


def torus(nu: int = 32, nv: int = 16, major: float = 1.0, minor: float = 0.3,
          crease_ring: float = 0.0) -> "_lisse.mesh.Mesh":
    """Closed nu x nv quad torus. crease_ring > 0 sharpens one ring of edges around the tube
    (the nv edges at u = 0) with that sharpness."""
    nu, nv = count_argument(nu, "nu", 3), count_argument(nv, "nv", 3)
    check_elements(nu * nv, f"torus: {nu} x {nv} quads", _FACE_BYTES)
    u = np.arange(nu) * 2 * np.pi / nu
    v = np.arange(nv) * 2 * np.pi / nv
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r = major + minor * np.cos(vv)
    p = np.column_stack([(r * np.cos(uu)).ravel(), (r * np.sin(uu)).ravel(), (minor * np.sin(vv)).ravel()])
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    idx = lambda a, b: (a % nu) * nv + (b % nv)
    faces = np.column_stack([idx(i, j).ravel(), idx(i + 1, j).ravel(), idx(i + 1, j + 1).ravel(),
                             idx(i, j + 1).ravel()])
    m = _lisse.mesh.Mesh(p, faces)
    if crease_ring > 0:
        ring = np.column_stack([idx(0, np.arange(nv)), idx(0, np.arange(nv) + 1)])
        m.set_edge_sharpness(ring, crease_ring)
    return m


def icosahedron(radius: float = 1.0) -> "_lisse.mesh.Mesh":
    """Regular icosahedron (20 outward triangles) inscribed in a sphere of `radius`."""
    t = (1 + 5 ** 0.5) / 2
    p = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    p *= radius / np.linalg.norm(p[0])
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    return _lisse.mesh.Mesh(p, np.array(f))


def revolution(profile, segments: int = 16, ring_sharpness=None) -> "_lisse.mesh.Mesh":
    """Surface of revolution about z of a profile polyline [(radius, z), ...] from bottom to top,
    capped by a single pole vertex at each end whose radius is 0. ring_sharpness: one value per
    profile point (0 = smooth) to sharpen the ring of edges at that height."""
    segments = count_argument(segments, "segments", 3)
    prof = real_array(profile, "profile")
    if prof.ndim != 2 or prof.shape[1] != 2 or not np.isfinite(prof).all():
        raise ValueError(f"profile: expected finite (radius, z) pairs, got shape {prof.shape}")
    check_elements(len(prof) * segments, f"revolution: {segments} segments", _FACE_BYTES)
    a = np.arange(segments) * 2 * np.pi / segments
    # one ring of points per profile point (a pole: one point), whole rings at a time
    rings, ring_ids, count = [], [], 0
    for r, z in prof:
        ring = np.array([[0.0, 0.0, z]]) if r == 0 else \
            np.column_stack([r * np.cos(a), r * np.sin(a), np.full(segments, z)])
        rings.append(ring)
        ring_ids.append(np.arange(count, count + len(ring)))
        count += len(ring)
    k = np.arange(segments)
    k1 = (k + 1) % segments
    sizes, verts = [], []
    for lo, hi in zip(ring_ids[:-1], ring_ids[1:]):
        if len(lo) == 1:
            f = np.column_stack([np.full(segments, lo[0]), hi[k1], hi[k]])
        elif len(hi) == 1:
            f = np.column_stack([lo[k], lo[k1], np.full(segments, hi[0])])
        else:
            f = np.column_stack([lo[k], lo[k1], hi[k1], hi[k]])
        sizes.append(np.full(segments, f.shape[1]))
        verts.append(f.ravel())
    m = _lisse.mesh.Mesh(np.vstack(rings), face_sizes=np.concatenate(sizes),
                    face_vertices=np.concatenate(verts))
    if ring_sharpness is not None:
        for ids, s in zip(ring_ids, ring_sharpness):
            if s > 0 and len(ids) > 1:
                m.set_edge_sharpness(np.column_stack([ids, np.roll(ids, -1)]), s)
    return m


def chess_king(segments: int = 16) -> "_lisse.mesh.Mesh":
    """A chess king as a surface of revolution, with crease rings of different sharpness at the
    base, the collar and the crown."""
    profile = [(0, 0), (1.0, 0), (1.0, 0.22), (0.82, 0.32), (0.62, 0.55), (0.45, 1.5), (0.66, 1.62),
               (0.5, 1.75), (0.42, 1.9), (0.66, 2.45), (0.6, 2.55), (0.3, 2.6), (0.16, 2.75),
               (0.24, 2.95), (0, 3.1)]
    sharp = [0, 3.0, 1.0, 0, 0, 0, 2.0, 0.5, 0, 4.0, 1.5, 0, 0, 0, 0]
    return revolution(profile, segments, sharp)


def umbilic_torus(segments: int = 48) -> "_lisse.mesh.Mesh":
    """The umbilic torus: a triangle with concave sides swept around the z axis while turning by
    2*pi/3, so its three corners join into one crease curve that wraps three times around the
    axis. Quads between consecutive cross-sections; the corner edges along the sweep are
    infinitely sharp."""
    segments = count_argument(segments, "segments", 3)
    check_elements(9 * segments, f"umbilic_torus: {segments} segments", _FACE_BYTES)
    per_side = 3  # points per concave side, corners included once
    t = np.linspace(0, 1, per_side, endpoint=False)
    corners = np.array([[np.cos(k * 2 * np.pi / 3), np.sin(k * 2 * np.pi / 3)] for k in range(3)])
    section = []
    for k in range(3):
        a, b = corners[k], corners[(k + 1) % 3]
        for s in t:  # pulled towards the centre: concave sides
            q = (1 - s) * a + s * b
            section.append(q * (1 - 0.45 * np.sin(np.pi * s)))
    section = 0.55 * np.array(section)
    n = len(section)
    points = []
    for i in range(segments):
        phi = i * 2 * np.pi / segments
        twist = phi / 3  # a third of a turn per revolution
        c, s = np.cos(twist), np.sin(twist)
        for x, y in section:
            r = 1.0 + c * x - s * y
            z = s * x + c * y
            points.append([r * np.cos(phi), r * np.sin(phi), z])
    faces = []
    for i in range(segments):
        i1 = (i + 1) % segments
        # after a full turn the section has rotated by one third: index shift of n/3
        shift = n // 3 if i1 == 0 else 0
        for j in range(n):
            j1 = (j + 1) % n
            faces.append([i * n + j, i * n + j1, i1 * n + (j1 + shift) % n, i1 * n + (j + shift) % n])
    m = _lisse.mesh.Mesh(np.array(points), faces)
    crease = []
    for i in range(segments):
        i1 = (i + 1) % segments
        shift = n // 3 if i1 == 0 else 0
        for k in range(3):
            j = k * per_side
            crease.append([i * n + j, i1 * n + (j + shift) % n])
    m.set_edge_sharpness(np.array(crease), 10.0)
    return m
