"""Procedural cages: cubes, grids, tori, icosahedra, surfaces of revolution with crease rings, the
umbilic torus. Used by the gallery, the tests and the benchmarks."""
from __future__ import annotations

import numpy as np

from . import _lisse
from ._validate import check_elements, converted, count_argument, real_array, real_number

# bytes per face of a procedural cage (its numpy arrays and the half-edge Mesh): huge counts are
# refused by the memory limit before anything is built
_FACE_BYTES = 400


def _length(value, name):
    """A size, radius or distance: a finite number > 0. (0 collapsed the cage to a point, a
    negative one turned it inside out, inf made every point NaN: all without a word.)"""
    x = real_number(value, name)
    if not (np.isfinite(x) and x > 0):
        raise ValueError(f"{name}: expected a finite number > 0, got {x!r}")
    return x


def cube(size: float = 1.0) -> "_lisse.mesh.Mesh":
    """Axis-aligned cube of side `size` centred at the origin, 6 outward quads."""
    size = _length(size, "size")
    p = (np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float) - 0.5) * size
    f = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [1, 3, 7, 5], [3, 2, 6, 7], [2, 0, 4, 6]]
    return _lisse.mesh.Mesh(p, np.array(f))


def creased_cube(sharpness) -> "_lisse.mesh.Mesh":
    """A cube whose 12 edges all get `sharpness` (a number, or one per edge)."""
    m = cube()
    s = real_array(sharpness, "sharpness", convert=False)  # the shape before any copy
    if s.ndim != 0 and s.shape != (m.n_edges,):  # np.resize repeated or cut other lengths
        raise ValueError(f"sharpness: expected a number or {m.n_edges} values (one per edge), "
                         f"got shape {s.shape}")
    s = converted(s, "sharpness")
    m.edge_sharpness = np.broadcast_to(s, (m.n_edges,)).copy()
    return m


def grid(nx: int = 3, ny: int = 3, size: float = 1.0) -> "_lisse.mesh.Mesh":
    """Open nx x ny grid of quads in the z = 0 plane."""
    nx, ny = count_argument(nx, "nx", 1), count_argument(ny, "ny", 1)
    size = _length(size, "size")
    check_elements((nx + 1) * (ny + 1), f"grid: {nx} x {ny} quads", _FACE_BYTES)
    # int32 indices built by broadcasting, without (F,)-sized int64 temporaries: 30 million
    # quads take a few numpy passes, each short enough for Ctrl-C between them
    p = np.zeros(((ny + 1), (nx + 1), 3))
    p[:, :, 0] = np.linspace(0, size, nx + 1)[None, :]
    p[:, :, 1] = np.linspace(0, size, ny + 1)[:, None]
    a = (np.arange(ny, dtype=np.int32)[:, None] * np.int32(nx + 1)
         + np.arange(nx, dtype=np.int32)[None, :]).reshape(-1, 1)
    corners = np.array([0, 1, nx + 2, nx + 1], np.int32)
    return _lisse.mesh.Mesh(p.reshape(-1, 3), a + corners)


def torus(nu: int = 32, nv: int = 16, major: float = 1.0, minor: float = 0.3,
          crease_ring: float = 0.0) -> "_lisse.mesh.Mesh":
    """Closed nu x nv quad torus. crease_ring > 0 sharpens one ring of edges around the tube
    (the nv edges at u = 0) with that sharpness."""
    nu, nv = count_argument(nu, "nu", 3), count_argument(nv, "nv", 3)
    major, minor = _length(major, "major"), _length(minor, "minor")
    crease_ring = real_number(crease_ring, "crease_ring")
    if not (np.isfinite(crease_ring) and crease_ring >= 0):  # NaN made no crease, silently
        raise ValueError(f"crease_ring: expected a finite sharpness >= 0, got {crease_ring!r}")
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
    radius = _length(radius, "radius")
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
    prof = real_array(profile, "profile", convert=False)  # the shape before any copy
    if (prof.ndim != 2 or prof.shape[1] != 2 or len(prof) == 0
            or not np.isfinite(prof := converted(prof, "profile")).all()):
        raise ValueError(f"profile: expected finite (radius, z) pairs, got shape {prof.shape}")
    if (prof[:, 0] < 0).any():  # (a negative radius turned its rings inside out, silently)
        i = int(np.argmax(prof[:, 0] < 0))
        raise ValueError(f"profile[{i}]: radius {float(prof[i, 0])!r} is negative; expected radii >= 0")
    check_elements(len(prof) * segments, f"revolution: {segments} segments", _FACE_BYTES)
    # one ring of `segments` points per profile point, or one pole point where the radius is 0;
    # whole rings and bands at a time (no Python loop over the profile)
    a = np.arange(segments) * 2 * np.pi / segments
    pole = prof[:, 0] == 0
    ring_size = np.where(pole, 1, segments)
    first = np.concatenate([[0], np.cumsum(ring_size)[:-1]])
    ring_of = np.repeat(np.arange(len(prof)), ring_size)
    k_of = np.arange(ring_of.size) - first[ring_of]
    r, z = prof[ring_of, 0], prof[ring_of, 1]
    points = np.column_stack([r * np.cos(a[k_of]), r * np.sin(a[k_of]), z])
    k = np.arange(segments)
    k1 = (k + 1) % segments

    def index(ring, j):  # vertex j of ring `ring` (a pole ring has only its point 0)
        return first[ring] + np.where(pole[ring], 0, j)

    lo = np.repeat(np.arange(len(prof) - 1), segments)      # one face per band and segment
    j, j1 = np.tile(k, len(prof) - 1), np.tile(k1, len(prof) - 1)
    quad = np.column_stack([index(lo, j), index(lo, j1), index(lo + 1, j1), index(lo + 1, j)])
    # a band at a pole is a fan of triangles: the quad's two corners on the pole are one vertex
    keep = np.ones(quad.shape, bool)
    keep[:, 0] &= ~pole[lo]            # lo pole: corners 0 and 1 coincide, keep corner 1
    keep[:, 3] &= ~pole[lo + 1]        # hi pole: corners 2 and 3 coincide, keep corner 2
    sizes = keep.sum(axis=1)
    m = _lisse.mesh.Mesh(points, face_sizes=sizes, face_vertices=quad[keep])
    if ring_sharpness is not None:
        # one finite value >= 0 per profile point (other lengths were cut or ignored, NaN and
        # negative values dropped, all silently)
        s = real_array(ring_sharpness, "ring_sharpness")
        if s.shape != (len(prof),):
            raise ValueError(f"ring_sharpness: expected {len(prof)} values (one per profile "
                             f"point), got shape {s.shape}")
        if not (np.isfinite(s) & (s >= 0)).all():
            i = int(np.argmax(~(np.isfinite(s) & (s >= 0))))
            raise ValueError(f"ring_sharpness[{i}] = {float(s[i])!r}: expected a finite sharpness "
                             f">= 0")
        sharp = np.nonzero((s > 0) & ~pole)[0]
        if len(sharp):
            ids = first[sharp][:, None] + k
            edges = np.stack([ids, np.roll(ids, -1, axis=1)], axis=-1).reshape(-1, 2)
            m.set_edge_sharpness(edges, np.repeat(s[sharp], segments))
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
    # every cross-section at once: section i is turned by a third of its sweep angle
    phi = np.arange(segments) * 2 * np.pi / segments
    c, s = np.cos(phi / 3)[:, None], np.sin(phi / 3)[:, None]
    x, y = section[:, 0][None, :], section[:, 1][None, :]
    r, z = 1.0 + c * x - s * y, s * x + c * y
    points = np.stack([r * np.cos(phi)[:, None], r * np.sin(phi)[:, None], z], axis=-1)
    i = np.arange(segments)[:, None]
    i1 = (i + 1) % segments
    # after a full turn the section has rotated by one third: index shift of n/3
    shift = np.where(i1 == 0, n // 3, 0)
    j = np.arange(n)[None, :]
    j1 = (j + 1) % n
    faces = np.stack([i * n + j, i * n + j1, i1 * n + (j1 + shift) % n, i1 * n + (j + shift) % n],
                     axis=-1).reshape(-1, 4)
    m = _lisse.mesh.Mesh(points.reshape(-1, 3), faces)
    jc = np.arange(3)[None, :] * per_side        # the three corners of the section
    crease = np.stack([i * n + jc, i1 * n + (jc + shift) % n], axis=-1).reshape(-1, 2)
    m.set_edge_sharpness(crease, 10.0)
    return m
