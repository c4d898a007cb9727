"""The limit surface of a subdivision cage: limit points, exact evaluation at (face, u, v),
tessellation, closest points and face-varying (UV) data, from our own kernels or, for
cross-validation, through OpenSubdiv's Far and Bfr (``backend="opensubdiv"``).

Parameterisation (Bfr's): quads on [0,1]^2 (corner k of the face at (0,0), (1,0), (1,1), (0,1));
triangles (Loop) on u, v >= 0, u + v <= 1; n-gons (Catmull-Clark) as n quad sub-faces, sub-face i
on [c, c + 1/2] x [r, r + 1/2] with c = i % d, r = i // d, d = ceil(sqrt(n)).
"""
from __future__ import annotations

import math
from fractions import Fraction
from dataclasses import dataclass

import numpy as np

from . import _lisse
from ._validate import _int_array, option_word
from .memory import check_memory
from .subdivision import BACKENDS, MAX_LEVELS, _resolve

FVAR_MODES = ("none", "corners-only", "corners-plus1", "corners-plus2", "boundaries", "all")


@dataclass
class LimitPoints:
    """Limit positions, tangents (unnormalised, as OpenSubdiv's) and unit normals, each (N,3)."""
    positions: np.ndarray
    du: np.ndarray
    dv: np.ndarray

    @property
    def normals(self) -> np.ndarray:
        return _unit(np.cross(self.du, self.dv))


@dataclass
class SurfacePoints:
    """Evaluation results, each (N,3); derivatives are None unless asked for."""
    positions: np.ndarray
    du: np.ndarray | None = None
    dv: np.ndarray | None = None
    duu: np.ndarray | None = None
    duv: np.ndarray | None = None
    dvv: np.ndarray | None = None

    @property
    def normals(self) -> np.ndarray:
        if self.du is None:
            raise ValueError("normals: evaluate with derivatives=1 or 2")
        return _unit(np.cross(self.du, self.dv))


def _stitch(faces, keys):
    """Per-face rates: where a polygon side runs along a cage edge between two of its own
    samples, insert the samples the face across that edge put there (same exact fraction, so
    the same point id): both sides of every cage edge then carry the same points."""
    on_edge = {}  # cage edge (a, b) -> sorted fractions of the points on it
    for key in keys:
        if key[0] == "e":
            on_edge.setdefault((key[1], key[2]), []).append(key[3])
    for fr in on_edge.values():
        fr.sort()
    key_of = {i: k for k, i in keys.items()}

    def place(key, edge):
        """The fraction of `key` along `edge`, or None when the point is not on it."""
        if key[0] == "e" and (key[1], key[2]) == edge:
            return key[3]
        if key[0] == "v" and key[1] in edge:
            return Fraction(0) if key[1] == edge[0] else Fraction(1)
        return None

    out = []
    for poly in faces:
        new = []
        for p, q in zip(poly, poly[1:] + poly[:1]):
            new.append(p)
            kp, kq = key_of[p], key_of[q]
            cands = set()
            for k in (kp, kq):
                if k[0] == "e":
                    cands.add((k[1], k[2]))
            if kp[0] == "v" and kq[0] == "v":
                cands.add((min(kp[1], kq[1]), max(kp[1], kq[1])))
            for edge in cands:
                tp, tq = place(kp, edge), place(kq, edge)
                if tp is None or tq is None or edge not in on_edge:
                    continue
                lo, hi = min(tp, tq), max(tp, tq)
                between = [t for t in on_edge[edge] if lo < t < hi]
                if tp > tq:
                    between.reverse()
                new.extend(keys[("e", edge[0], edge[1], t)] for t in between)
        out.append(new)
    return out


def _unit(v):
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _fvar_mode(mode):
    if isinstance(mode, (int, np.integer)) and not isinstance(mode, bool) and 0 <= mode < 6:
        return int(mode)
    return FVAR_MODES.index(option_word(mode, "mode", FVAR_MODES))


class SubdivisionSurface:
    """The limit surface of `mesh` under a subdivision scheme.

    >>> surf = lisse.SubdivisionSurface(lisse.shapes.cube())
    >>> surf.evaluate([0, 1], [[0.5, 0.5], [0.0, 0.0]], derivatives=1).normals.shape
    (2, 3)
    """

    def __init__(self, mesh, scheme: str = "catmull-clark", *, boundary: str | None = None,
                 crease_method: str | None = None, triangle_rule: str | None = None,
                 backend: str = "lisse"):
        scheme, _, o = _resolve(mesh, scheme, 0, boundary, crease_method, triangle_rule, None)
        self.mesh, self.scheme, self.options = mesh, scheme, dict(o)
        self.backend = option_word(backend, "backend", BACKENDS)

    def _args(self):
        o = self.options
        return (self.mesh, self.scheme, o["boundary"], o["crease_method"], o["triangle_rule"])

    def _backend(self, backend):
        return self.backend if backend is None else option_word(backend, "backend", BACKENDS)

    def limit_points(self, level: int = 0, *, backend: str | None = None) -> LimitPoints:
        """Limit position, tangents and unit normal of every vertex of the mesh refined `level`
        times, in the vertex order of ``lisse.subdivide(mesh, levels=level)``. Exact once all
        semi-sharp values have decayed at that level (OpenSubdiv's Limit has the same rule)."""
        if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or not \
                0 <= level <= MAX_LEVELS:
            raise ValueError(f"level: expected an integer 0..{MAX_LEVELS}, got {level!r}")
        m, s, b, c, t = self._args()
        p, du, dv = _lisse._limit_points(m, s, int(level), b, c, t, self._backend(backend))
        return LimitPoints(p, du, dv)

    def _locations(self, faces, uv):
        f = np.asarray(faces)
        if f.ndim != 1 or not (np.issubdtype(f.dtype, np.integer) or f.size == 0):
            raise ValueError(f"faces: expected a 1-D integer array, got shape {f.shape} dtype {f.dtype}")
        a = np.asarray(uv, dtype=np.float64)
        if a.ndim != 2 or a.shape != (f.shape[0], 2):
            raise ValueError(f"uv: expected shape ({f.shape[0]}, 2), got {a.shape}")
        # range-checked at full width (int64 / uint64) before the int32 the kernel takes
        outside = (f < 0) | (f >= self.mesh.n_faces)
        if outside.any():
            bad = int(np.argmax(outside))
            raise ValueError(f"faces: face {f[bad]} at position {bad} is out of range "
                             f"(the mesh has {self.mesh.n_faces} faces)")
        return np.ascontiguousarray(f, dtype=np.int32), np.ascontiguousarray(a)

    def evaluate(self, faces, uv, derivatives: int = 0, *, backend: str | None = None,
                 approx_level: int = 10) -> SurfacePoints:
        """Positions (and derivatives) of the limit at points of base faces.

        faces (N,) ints, uv (N,2); derivatives 0, 1 (du, dv) or 2 (also duu, duv, dvv).
        (u,v) outside a face's domain, a face out of range or a hole raise ValueError.
        approx_level: Bfr's approximation levels (backend='opensubdiv' only)."""
        if derivatives not in (0, 1, 2) or isinstance(derivatives, bool):
            raise ValueError(f"derivatives: expected 0, 1 or 2, got {derivatives!r}")
        if isinstance(approx_level, bool) or not isinstance(approx_level, (int, np.integer)) \
                or not 1 <= approx_level <= 10:
            raise ValueError(f"approx_level: expected an integer 1..10 (Bfr's range), "
                             f"got {approx_level!r}")
        f, a = self._locations(faces, uv)
        m, s, b, c, t = self._args()
        r = _lisse._evaluate(m, s, b, c, t, f, a, int(derivatives), self._backend(backend),
                             int(approx_level), int(approx_level))
        keep = [True, derivatives >= 1, derivatives >= 1] + [derivatives >= 2] * 3
        return SurfacePoints(*[x if k else None for x, k in zip(r, keep)])

    def _face_domain(self, f, rate):
        """uv grid of one face: list of (uv (k,2), quads in local indices)."""
        size = int(self.mesh.face_sizes[f])
        g = np.linspace(0.0, 1.0, rate + 1)
        U, V = np.meshgrid(g, g)
        base = np.column_stack([U.ravel(), V.ravel()])
        i = np.arange(rate)
        a = (i[None, :] + (rate + 1) * i[:, None]).ravel()
        quads = np.column_stack([a, a + 1, a + rate + 2, a + rate + 1])
        if self.scheme == "loop":
            tri = base[base.sum(axis=1) <= 1.0 + 1e-12]
            return [("tri", tri)]
        if size == 4:
            return [("quad", base, quads)]
        d = math.ceil(math.sqrt(size))
        return [("quad", base * 0.5 + np.array([k % d, k // d]), quads) for k in range(size)]

    def tessellate(self, rate=4, *, backend: str | None = None):
        """A Mesh on the limit surface and its unit normals (V,3): rate x rate quads per quad
        face, (rate/2)^2 per quad sub-face of an n-gon (rates are then made even), rate^2
        triangles per Loop triangle. rate: an int, or one per face.

        Watertight: the points on an edge or vertex shared by faces are evaluated once and shared.
        With per-face rates, a cell along an edge whose neighbour samples it more finely takes
        the neighbour's points too (it becomes a polygon), so no T-junction is left. Holes are
        skipped. Returns (mesh, normals).

        >>> tess, normals = lisse.SubdivisionSurface(lisse.shapes.cube()).tessellate(8)"""
        mesh = self.mesh
        nf = mesh.n_faces
        rates = np.broadcast_to(_int_array(rate, "rate"), (nf,)).astype(np.int64)
        if (rates < 1).any():
            raise ValueError("rate: expected integers >= 1")
        # the samples, their keys and the output mesh: about 400 bytes per sample point
        samples = ((rates.astype(np.float64) + 1) ** 2 * np.asarray(mesh.face_sizes)).sum()
        check_memory(min(samples * 400, 2.0 ** 62), f"tessellate at rate {int(rates.max())}",
                     "; use a lower rate")
        if self.scheme != "loop" and (np.asarray(mesh.face_sizes) != 4).any():
            rates = rates + (rates % 2)  # n-gon sub-faces take half the rate: keep it even
        holes = np.asarray(mesh.holes, dtype=bool)
        if not holes.size:
            holes = np.zeros(nf, dtype=bool)
        if self.options["boundary"] == "none":  # Far's implicit holes have no surface either
            holes = holes | np.array([not self._live(f) for f in range(nf)], dtype=bool)
        fv = np.asarray(mesh.face_vertices)
        off = np.concatenate([[0], np.cumsum(mesh.face_sizes)])
        keys, faces_out, eval_f, eval_uv = {}, [], [], []

        def vid(key, f, uv):
            if key not in keys:
                keys[key] = len(eval_f)
                eval_f.append(f)
                eval_uv.append(uv)
            return keys[key]

        if self.scheme == "loop":
            return self._tessellate_triangles(rates, holes, fv, off, backend)
        for f in range(nf):
            if holes.size and holes[f]:
                continue
            n = int(mesh.face_sizes[f])
            r = int(rates[f])
            if n != 4:
                r = r // 2  # each quad sub-face of an n-gon spans half of each of its two edges
            verts = fv[off[f]:off[f] + n]
            for k, (_, uvs, quads) in enumerate(self._face_domain(f, r)):
                ids = []
                for j, uvp in enumerate(uvs):
                    ii, jj = j % (r + 1), j // (r + 1)  # ii along u, jj along v
                    key = self._point_key(f, n, k, ii, jj, r, verts, rates)
                    ids.append(vid(key, f, uvp))
                ids = np.asarray(ids)
                faces_out.extend(ids[quads].tolist())
        if not eval_f:
            raise ValueError("tessellate: every face is a hole")
        if (rates != rates[0]).any():
            faces_out = _stitch(faces_out, keys)
        tess, normals = self._finish(eval_f, eval_uv, faces_out, backend)
        return tess, normals

    def _finish(self, eval_f, eval_uv, faces_out, backend):
        """Evaluates the tessellation's points; where the tangents are degenerate (du x dv = 0,
        e.g. at a corner of a boundary or a valence-2 vertex) the normal is the limit of the
        normals approaching the point from inside its (sub-)face."""
        f, uv = np.asarray(eval_f), np.asarray(eval_uv, dtype=np.float64)
        res = self.evaluate(f, uv, derivatives=1, backend=backend)
        normals = res.normals
        cross = np.linalg.norm(np.cross(res.du, res.dv), axis=1)
        scale = max(float(np.abs(res.positions).max()), 1.0) ** 2
        bad = np.flatnonzero(cross <= 1e-14 * scale)
        if bad.size:
            sizes = np.asarray(self.mesh.face_sizes)[f[bad]]
            if self.scheme == "loop":
                centre = np.full((bad.size, 2), 1.0 / 3.0)
            else:
                # a sub-face's tile [c, c + 1/2] x [r, r + 1/2] starts at floor(uv)
                centre = np.where((sizes == 4)[:, None], 0.5, np.floor(uv[bad]) + 0.25)
            inner = uv[bad] + 1e-7 * (centre - uv[bad])
            normals = normals.copy()
            normals[bad] = self.evaluate(f[bad], inner, derivatives=1, backend=backend).normals
        if len({len(face) for face in faces_out}) == 1:
            tess = _lisse.Mesh(res.positions, np.asarray(faces_out, dtype=np.int32))
        else:  # stitched per-face rates: polygons of several sizes
            tess = _lisse.Mesh(res.positions, [list(face) for face in faces_out])
        return tess, normals

    def _point_key(self, f, n, k, ii, jj, r, verts, rates):
        """A key shared by the faces that meet at this grid point (vertex, edge or interior)."""
        if n == 4:
            if (ii in (0, r)) and (jj in (0, r)):
                corner = {(0, 0): 0, (r, 0): 1, (r, r): 2, (0, r): 3}[(ii, jj)]
                return ("v", int(verts[corner]))
            if jj == 0:
                return self._edge_key(verts[0], verts[1], ii, r)
            if ii == r:
                return self._edge_key(verts[1], verts[2], jj, r)
            if jj == r:
                return self._edge_key(verts[3], verts[2], ii, r)
            if ii == 0:
                return self._edge_key(verts[0], verts[3], jj, r)
            return ("f", f, k, ii, jj)
        # n-gon sub-face k at corner k: u runs along edge k (first half), v along edge k-1
        # (reversed, first half); (1,1) is the face centre.
        if ii == 0 and jj == 0:
            return ("v", int(verts[k]))
        if jj == 0:
            return self._edge_key(verts[k], verts[(k + 1) % n], ii, 2 * r)
        if ii == 0:
            return self._edge_key(verts[k], verts[(k - 1) % n], jj, 2 * r)
        if ii == r and jj == r:
            return ("c", f)
        if ii == r:  # towards the centre from edge k's midpoint: shared with sub-face k+1's v=1 line
            return ("s", f, (k + 1) % n, jj)
        if jj == r:
            return ("s", f, k, ii)
        return ("f", f, k, ii, jj)

    def _tessellate_triangles(self, rates, holes, fv, off, backend):
        """Loop: each triangle on u, v >= 0, u + v <= 1 as rate^2 triangles; points on an edge
        or at a vertex are evaluated once and shared by the faces that meet there."""
        keys, faces_out, eval_f, eval_uv = {}, [], [], []
        for f in range(self.mesh.n_faces):
            if holes.size and holes[f]:
                continue
            r = int(rates[f])
            a, b, c = (int(x) for x in fv[off[f]:off[f] + 3])
            ids = {}
            for j in range(r + 1):
                for i in range(r + 1 - j):
                    if (i, j) == (0, 0):
                        key = ("v", a)
                    elif (i, j) == (r, 0):
                        key = ("v", b)
                    elif (i, j) == (0, r):
                        key = ("v", c)
                    elif j == 0:
                        key = self._edge_key(a, b, i, r)
                    elif i + j == r:
                        key = self._edge_key(b, c, j, r)
                    elif i == 0:
                        key = self._edge_key(c, a, r - j, r)
                    else:
                        key = ("f", f, i, j)
                    if key not in keys:
                        keys[key] = len(eval_f)
                        eval_f.append(f)
                        eval_uv.append((i / r, j / r))
                    ids[i, j] = keys[key]
            for j in range(r):
                for i in range(r - j):
                    faces_out.append((ids[i, j], ids[i + 1, j], ids[i, j + 1]))
                    if i + j < r - 1:
                        faces_out.append((ids[i + 1, j], ids[i + 1, j + 1], ids[i, j + 1]))
        if not eval_f:
            raise ValueError("tessellate: every face is a hole")
        if (rates != rates[0]).any():
            faces_out = _stitch(faces_out, keys)
        return self._finish(eval_f, eval_uv, faces_out, backend)

    @staticmethod
    def _edge_key(a, b, i, r):
        """Point i of r along the edge a -> b, keyed by its exact fraction of the undirected edge
        (so faces tessellated at different steps per edge meet where their points coincide)."""
        a, b = int(a), int(b)
        t = Fraction(int(i), int(r))
        return ("e", a, b, t) if a < b else ("e", b, a, 1 - t)

    def _seeds(self, rate):
        """(face, uv) samples of every evaluable face: cell centres of each (sub-)domain."""
        holes = np.asarray(self.mesh.holes, dtype=bool)
        sizes = np.asarray(self.mesh.face_sizes)
        g = (np.arange(rate) + 0.5) / rate
        U, V = np.meshgrid(g, g)
        unit = np.column_stack([U.ravel(), V.ravel()])
        fs, uvs = [], []
        for f in range(self.mesh.n_faces):
            if holes.size and holes[f]:
                continue
            n = int(sizes[f])
            if self.scheme == "loop":
                tri = unit[unit.sum(1) < 1.0]
                fs.append(np.full(len(tri), f)), uvs.append(tri)
            elif n == 4:
                fs.append(np.full(len(unit), f)), uvs.append(unit)
            else:
                d = math.ceil(math.sqrt(n))
                for k in range(n):
                    fs.append(np.full(len(unit), f))
                    uvs.append(unit * 0.5 + np.array([k % d, k // d]))
        if not fs:
            raise ValueError("closest_point: every face is a hole")
        f = np.concatenate(fs)
        uv = np.concatenate(uvs)
        if self.options["boundary"] == "none":  # Far's implicit holes
            live = np.array([self._live(int(x)) for x in np.unique(f)])
            keep = np.isin(f, np.unique(f)[live])
            f, uv = f[keep], uv[keep]
        return f, uv

    def _live(self, f):
        try:
            self.evaluate([f], [[0.25, 0.25]])
            return True
        except ValueError:
            return False

    def closest_point(self, points, *, rate: int = 8, iterations: int = 20,
                      candidates: int = 4, backend: str | None = None):
        """Nearest points of the limit surface to `points` (P,3): seeded from rate x rate samples
        per (sub-)face, refined by Newton on the squared distance within the seed's (sub-)face
        domain, from each of the `candidates` nearest seeds (a minimum across a face boundary
        is found from a neighbour's seed); the nearest result is kept.

        Returns (faces (P,), uv (P,2), positions (P,3), distances (P,))."""
        q = np.asarray(points, dtype=np.float64)
        if q.ndim != 2 or q.shape[1] != 3:
            raise ValueError(f"points: expected shape (P, 3), got {q.shape}")
        seeds_f, seeds_uv = self._seeds(rate)
        sp = self.evaluate(seeds_f, seeds_uv, backend=backend).positions
        k = min(candidates, len(sp))
        best = np.empty((len(q), k), dtype=np.int64)
        for s in range(0, len(q), 256):
            d = ((q[s:s + 256, None, :] - sp[None, :, :]) ** 2).sum(-1)
            part = np.argpartition(d, k - 1, axis=1)[:, :k] if k < d.shape[1] else \
                np.tile(np.arange(d.shape[1]), (len(d), 1))
            best[s:s + 256] = part
        # Newton from each of the k nearest seeds (a minimum may lie across a (sub-)face
        # boundary from the nearest one); keep the nearest result
        fs = seeds_f[best.ravel()].astype(np.int32)
        uv0 = seeds_uv[best.ravel()]
        f, uv, pos = self._newton(np.repeat(q, k, axis=0), fs, uv0, iterations, backend)
        dist = np.linalg.norm(pos - np.repeat(q, k, axis=0), axis=1).reshape(len(q), k)
        pick = np.arange(len(q)) * k + dist.argmin(axis=1)
        return f[pick], uv[pick], pos[pick], dist.min(axis=1)

    def _newton(self, q, f, uv, iterations, backend):
        uv = uv.copy()
        sizes = np.asarray(self.mesh.face_sizes)[f]
        if self.scheme == "loop":
            lo, hi = np.zeros_like(uv), np.ones_like(uv)
        else:  # the seed's quad, or its n-gon sub-face's tile [c, c + 1/2] x [r, r + 1/2]
            quad = (sizes == 4)[:, None]
            lo = np.where(quad, 0.0, np.floor(uv))
            hi = lo + np.where(quad, 1.0, 0.5)
        for _ in range(iterations):
            r = self.evaluate(f, uv, derivatives=2, backend=backend)
            e = r.positions - q
            gu, gv = (e * r.du).sum(1), (e * r.dv).sum(1)
            huu = (r.du * r.du).sum(1) + (e * r.duu).sum(1)
            huv = (r.du * r.dv).sum(1) + (e * r.duv).sum(1)
            hvv = (r.dv * r.dv).sum(1) + (e * r.dvv).sum(1)
            det = huu * hvv - huv * huv
            ok = (det > 1e-300) & (huu > 0)
            step_u = np.where(ok, (hvv * gu - huv * gv) / np.where(ok, det, 1), 0.0)
            step_v = np.where(ok, (huu * gv - huv * gu) / np.where(ok, det, 1), 0.0)
            uv = np.clip(uv - np.column_stack([step_u, step_v]), lo, hi)
            if self.scheme == "loop":
                total = uv.sum(1)
                over = total > 1.0
                uv[over] /= total[over, None]
                uv[over, 1] = np.minimum(uv[over, 1], np.nextafter(1.0 - uv[over, 0], 0.0))
        pos = self.evaluate(f, uv, backend=backend).positions
        return f, uv, pos

    def evaluate_face_varying(self, faces, uv, values=None, indices=None, mode="all", *,
                              backend: str | None = None) -> np.ndarray:
        """Face-varying limit (e.g. UVs) at (face, u, v): (N,d).

        values (T,d), indices one per base corner (default: the mesh's OBJ ``vt`` data); mode:
        one of FVAR_MODES (OpenSubdiv's linear-interpolation modes). Ours evaluates the
        face-varying channel as a cage of its own (see refine_face_varying);
        backend="opensubdiv" uses Bfr's InitFaceVaryingSurface."""
        values, indices = self._fvar(values, indices)
        f, a = self._locations(faces, uv)
        m, s, b, c, t = self._args()
        mode = _fvar_mode(mode)
        if self._backend(backend) == "opensubdiv":
            return _lisse._evaluate_face_varying(m, s, b, c, t, mode, values, indices, f, a)
        cage, pv = _fvar_cage(m, values, indices, mode, b)
        if b == "none":  # the cage's boundary rule is edge-only: check Far's implicit holes here
            self.evaluate(f, a)
        out = np.empty((len(f), pv.shape[1]))
        for k in range(0, pv.shape[1], 3):
            chunk = np.zeros((len(pv), 3))
            w = min(3, pv.shape[1] - k)
            chunk[:, :w] = pv[:, k:k + w]
            cage.points = chunk
            r = _lisse._evaluate(cage, s, "edge-only", c, t, f, a, 0, "lisse", 10, 10)
            out[:, k:k + w] = r[0][:, :w]
        return out

    def _fvar(self, values, indices):
        if values is None:
            values, indices = self.mesh.uv, self.mesh.uv_indices
            if values is None:
                raise ValueError("values: the mesh has no face-varying data (OBJ vt)")
        v = np.ascontiguousarray(values, dtype=np.float64)
        if v.ndim == 1:
            v = v[:, None]
        idx = indices
        if isinstance(idx, (list, tuple)) and idx and not np.isscalar(idx[0]):
            idx = np.concatenate([np.asarray(x).ravel() for x in idx])
        return v, _int_array(np.asarray(idx).ravel(), "indices")


def _fvar_cage(mesh, values, indices, mode: int, boundary: str):
    """The face-varying channel as a cage of its own, for our kernel.

    Its vertices are the (vertex, value) pairs of the face corners (so a discontinuity — a seam
    — is a boundary of this cage), its faces are the mesh's faces, its edge and vertex sharpness
    are the vertex topology's, and the values OpenSubdiv's linear-interpolation mode makes
    linear (Vtr's FVarLevel rules) are infinitely sharp corners. Refining it with the same
    scheme refines the face-varying data as Far's InterpolateFaceVarying does.

    Returns (cage, pair_values (P,d))."""
    fv = np.asarray(mesh.face_vertices, dtype=np.int64)
    sizes = np.asarray(mesh.face_sizes, dtype=np.int64)
    off = np.concatenate([[0], np.cumsum(sizes)])
    C, nv = len(fv), mesh.n_vertices
    if indices.shape[0] != C:
        raise ValueError(f"indices: expected one per face corner ({C}), got {indices.shape[0]}")
    if C and (indices.min() < 0 or indices.max() >= len(values)):
        raise ValueError(f"indices: values out of range 0..{len(values) - 1}")
    nxt = np.arange(1, C + 1)
    nxt[off[1:] - 1] = off[:-1]
    idx = indices.astype(np.int64)
    # (vertex, value) pairs: the vertices of the face-varying cage
    pair_key = fv * len(values) + idx
    keys, pair = np.unique(pair_key, return_inverse=True)
    pair = pair.reshape(-1)
    P = len(keys)
    pair_vertex = keys // len(values)
    pair_values = np.asarray(values)[keys % len(values)]
    corners_of_pair = np.bincount(pair, minlength=P)             # span sizes (faces per value)
    faces_of_vertex = np.bincount(fv, minlength=nv)
    values_of_vertex = np.bincount(pair_vertex, minlength=nv)    # siblings per vertex

    # vertex edges and the face-varying edges of each corner
    va, vb = fv, fv[nxt]
    vkey = np.minimum(va, vb) * nv + np.maximum(va, vb)
    pa, pb = pair, pair[nxt]
    pkey = np.minimum(pa, pb) * P + np.maximum(pa, pb)
    E = np.asarray(mesh.edges, dtype=np.int64)
    es = np.asarray(mesh.edge_sharpness, dtype=np.float64)
    ekeys = np.minimum(E[:, 0], E[:, 1]) * nv + np.maximum(E[:, 0], E[:, 1])
    order = np.argsort(ekeys)
    corner_sharp = es[order][np.searchsorted(ekeys[order], vkey)]
    v_edge_faces = np.bincount(np.searchsorted(ekeys[order], vkey), minlength=len(E))
    corner_vfaces = v_edge_faces[np.searchsorted(ekeys[order], vkey)]
    uk, uinv, ucount = np.unique(pkey, return_inverse=True, return_counts=True)
    corner_pfaces = ucount[uinv.reshape(-1)]
    discts = (corner_vfaces >= 2) & (corner_pfaces < corner_vfaces)   # a seam
    mismatch = np.zeros(nv, dtype=bool)
    mismatch[va[discts]] = True
    mismatch[vb[discts]] = True
    # geometric boundary vertices: at a vertex edge with one face
    geo_boundary = np.zeros(nv, dtype=bool)
    geo_boundary[va[corner_vfaces == 1]] = True
    geo_boundary[vb[corner_vfaces == 1]] = True

    vsharp_v = np.asarray(mesh.vertex_sharpness, dtype=np.float64).copy()
    if boundary == "edge-and-corner":   # Far sharpens topological corners (1 face, 2 edges)
        vsharp_v[(faces_of_vertex == 1) & geo_boundary] = 10.0
    sharp_pair = vsharp_v[pair_vertex].copy()
    inf = np.zeros(P, dtype=bool)
    # interior infinitely sharp edges in a value's span
    interior_inf = (corner_pfaces >= 2) & (corner_sharp >= 10.0)
    inf_edges = np.bincount(np.concatenate([pa[interior_inf], pb[interior_inf]]), minlength=P)
    name = FVAR_MODES[mode]
    if name == "all":
        inf[:] = True
    elif name == "boundaries":
        inf |= (mismatch | geo_boundary)[pair_vertex]
    elif name != "none":
        inf |= corners_of_pair == 1
        if name in ("corners-plus1", "corners-plus2"):
            mv = mismatch[pair_vertex]
            nvals = values_of_vertex[pair_vertex]
            inf |= mv & (nvals > 2)
            two = mv & (nvals == 2)
            dep = np.zeros(nv, dtype=bool)
            np.logical_or.at(dep, pair_vertex[two], inf_edges[two] > 0)
            if name == "corners-plus2":
                np.logical_or.at(dep, pair_vertex[two], corners_of_pair[two] == 1)
                inf |= mv & (nvals == 1) & ~geo_boundary[pair_vertex]   # darts
            inf |= two & dep[pair_vertex]
    sharp_pair[inf] = 10.0

    faces = [pair[off[f]:off[f + 1]] for f in range(len(sizes))]
    pts = np.zeros((P, 3))
    cage = _lisse.Mesh(pts, faces)
    e2 = np.asarray(cage.edges, dtype=np.int64)
    c_key = np.minimum(e2[:, 0], e2[:, 1]) * P + np.maximum(e2[:, 0], e2[:, 1])
    pos = np.searchsorted(pkey[np.argsort(pkey)], c_key)
    s_sorted = corner_sharp[np.argsort(pkey)]
    esharp = s_sorted[pos] if name != "all" else np.full(len(e2), 10.0)
    if (esharp > 0).any():
        cage.set_edge_sharpness(e2[esharp > 0], esharp[esharp > 0])
    if (sharp_pair > 0).any():
        sel = np.flatnonzero(sharp_pair > 0)
        cage.set_vertex_sharpness(sel, sharp_pair[sel])
    holes = np.asarray(mesh.holes, dtype=bool)
    if holes.size and holes.any():
        cage.holes = holes
    return cage, pair_values


def _refine_fvar_lisse(mesh, values, indices, levels, mode, scheme, o):
    from .subdivision import SubdivisionPlan
    cage, pv = _fvar_cage(mesh, values, indices, mode, o["boundary"])
    # corners are sharpened explicitly in the cage, so its own boundary rule is edge-only
    plan = SubdivisionPlan(cage, scheme, levels, boundary="edge-only",
                           crease_method=o["crease_method"], triangle_rule=o["triangle_rule"])
    out = plan.refine(pv)
    return out.reshape(out.shape[0], -1), np.asarray(plan.mesh.face_vertices, dtype=np.int32)


def refine_face_varying(mesh, values=None, indices=None, *, level: int = 1, mode="all",
                        scheme: str = "catmull-clark", boundary=None, crease_method=None,
                        triangle_rule=None, backend: str = "lisse"):
    """Face-varying data (e.g. UVs) refined `level` times: returns (values (T',d), indices (one
    per corner of the refined faces, in the face order of ``lisse.subdivide``)).

    values (T,d) and indices (one per base corner) default to the mesh's OBJ ``vt`` data.
    mode: one of FVAR_MODES (OpenSubdiv's linear-interpolation modes). backend="opensubdiv"
    runs Far's PrimvarRefiner::InterpolateFaceVarying instead of our kernel. Values are
    numbered differently by the two backends; ``values[indices]`` (per corner) agree.

    >>> uv, idx = lisse.refine_face_varying(mesh, level=2, mode="corners-only")
    """
    scheme, level, o = _resolve(mesh, scheme, level, boundary, crease_method, triangle_rule, None)
    backend = option_word(backend, "backend", BACKENDS)
    surf = SubdivisionSurface.__new__(SubdivisionSurface)
    surf.mesh = mesh
    v, idx = surf._fvar(values, indices)
    m = _fvar_mode(mode)
    if scheme == "bilinear":
        m = FVAR_MODES.index("all")
    if backend == "lisse":
        return _refine_fvar_lisse(mesh, v, idx, level, m, scheme, o)
    return _lisse._refine_face_varying(mesh, scheme, level, o["boundary"], o["crease_method"],
                                       o["triangle_rule"], m, v, idx)


def add_limit_command(sub) -> None:
    """Adds `lisse limit IN -o OUT --rate N` to the CLI's subparsers."""
    s = sub.add_parser("limit", help="write the tessellated limit surface")
    s.add_argument("input")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--rate", type=int, default=4)
    s.add_argument("--scheme", default="catmull-clark", choices=["catmull-clark", "loop"])
    s.add_argument("--boundary", choices=["none", "edge-only", "edge-and-corner"])
    s.add_argument("--crease-method", choices=["uniform", "chaikin"])
    s.add_argument("--triangle-rule", choices=["catmull-clark", "smooth"])
    s.add_argument("--backend", default="lisse", choices=["lisse", "opensubdiv"])
    s.set_defaults(run=_limit_command)


def _limit_command(args) -> int:
    from ._lisse import read, write
    mesh = read(args.input)
    surf = SubdivisionSurface(mesh, args.scheme, boundary=args.boundary,
                              crease_method=args.crease_method, triangle_rule=args.triangle_rule,
                              backend=args.backend)
    tess, _ = surf.tessellate(args.rate)
    write(args.output, tess)
    print(f"{args.output}: {tess.n_vertices} vertices, {tess.n_faces} faces")
    return 0
