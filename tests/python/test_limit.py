"""The limit surface against OpenSubdiv, every reference computed in this run: Far's
PrimvarRefinerReal<double>::Limit (limit points, and at a deep level the exact limit at the
parametric positions of refined vertices), Bfr::Surface<double> (approximation levels 10) and
PrimvarRefiner::InterpolateFaceVarying / Bfr's face-varying surfaces, all through
backend="opensubdiv"."""
from __future__ import annotations

import math

import numpy as np
import pytest

import lisse
from lisse.limit import FVAR_MODES, SubdivisionSurface, refine_face_varying

from conftest import CORPUS, NOT_HALF_EDGE, read_quiet
from subdiv_helpers import corpus_options, diagonal

# Every Catmull-Clark and Loop shape, the non-manifold ones (NOT_HALF_EDGE) included.
SHAPES = [p for p in sorted(CORPUS.glob("*.obj")) if not p.stem.startswith("bilinear")]
IDS = [p.stem for p in SHAPES]
assert NOT_HALF_EDGE <= set(IDS)
# Far's PrimvarRefiner::Limit (positions and tangents together) keeps its limit masks in
# buffers sized for valence 102 at most: this shape's non-manifold edge has 100 faces, so the
# vertices at its ends have 200 at level 1 and later, and the OpenSubdiv backend refuses them
# (RuntimeError) rather than overrun. Far's limit points cannot be the reference there; Bfr can
# (test_evaluate_matches_bfr and test_second_derivatives_match_differences_of_bfr take it).
FAR_LIMIT_TOO_FEW_MASK_SLOTS = {"catmark_nonman_edge100"}
# Bfr's approximation of semi-sharp Chaikin creases is not the limit: on these shapes Bfr
# differs from Far's exact limit points (test_evaluate_exact_at_refined_vertices measures it).
BFR_APPROXIMATE = {"catmark_chaikin1", "loop_chaikin1"}
# Debian's OpenSubdiv 3.5.0 Bfr crashes (segmentation fault in IrregularPatchBuilder::Build ->
# Vtr::Level::findEdge) on the irregular patches around this shape's valence-2 interior
# vertices, so Bfr cannot be the reference there; our evaluation of it is checked against Far's
# exact limit in test_evaluate_exact_at_refined_vertices.
BFR_CRASHES = {"catmark_val2_interior"}
BFR_SHAPES = [p for p in SHAPES if p.stem not in BFR_CRASHES]


def _surface(path):
    m = read_quiet(path)
    o = corpus_options(path.stem, m)
    return m, SubdivisionSurface(m, o["scheme"], boundary=o["boundary"],
                                 crease_method=o["crease_method"], triangle_rule=o["triangle_rule"])


def _decayed_level(m):
    s = np.concatenate([np.asarray(m.edge_sharpness), np.asarray(m.vertex_sharpness)])
    s = s[s < 10]
    return max(1, math.ceil(s.max())) if s.size else 1


def _live_faces(surf, m):
    """Faces with a limit surface (not holes, not Far's implicit holes of boundary 'none')."""
    out = []
    for f in range(m.n_faces):
        try:
            surf.evaluate([f], [[0.25, 0.25]])
            out.append(f)
        except ValueError:
            pass
    return np.asarray(out)


def _random_locations(surf, m, n, seed):
    """n random (face, uv) in the domains: quads [0,1]^2, n-gon sub-faces, Loop triangles."""
    rng = np.random.default_rng(seed)
    faces = rng.choice(_live_faces(surf, m), n)
    uv = rng.random((n, 2))
    sizes = np.asarray(m.face_sizes)[faces]
    if surf.scheme == "loop":
        flip = uv.sum(1) > 1
        uv[flip] = 1 - uv[flip]
    else:
        d = np.ceil(np.sqrt(sizes)).astype(int)
        k = rng.integers(0, 1 << 30, n) % sizes
        ngon = sizes != 4
        uv[ngon] = uv[ngon] * 0.5 + np.column_stack([k % d, k // d])[ngon]
    return faces, uv


def _parallel(a, b, scale):
    """Rows of a and b point the same way (or both vanish)."""
    na, nb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    live = nb > 1e-12 * scale
    assert (na[~live] <= 1e-10 * scale).all()
    cos = (a[live] * b[live]).sum(1) / (na[live] * nb[live])
    return float(np.abs(1 - cos).max()) if live.any() else 0.0


# Faces a limit-points comparison may refine to (both backends and the refined mesh side by
# side stay well below 1 GB there).
REFINED_FACE_BUDGET = 1_000_000


def _refined_faces(m, scheme, level):
    """Faces of `m` refined `level` times (an n-gon gives n quads at the first level)."""
    if level == 0:
        return m.n_faces
    sizes = np.asarray(m.face_sizes, dtype=np.int64)
    first = 4 * m.n_faces if scheme != "catmull-clark" else int(np.where(sizes == 4, 4, sizes).sum())
    return first * 4 ** (level - 1)


def _sharpest_one_ring(m, ring=True):
    """The faces sharing a vertex with the faces at the slowest-decaying semi-sharp value (the
    one that sets the decayed level; with ring=False those faces only), as a cage of their own
    with their creases, corners and holes: the property holds on any cage, and this one reaches
    the decayed level cheaply."""
    es, vs = np.asarray(m.edge_sharpness), np.asarray(m.vertex_sharpness)
    semi_e = np.where(es < 10, es, 0)
    semi_v = np.where(vs < 10, vs, 0)
    fv = np.asarray(m.face_vertices)
    sizes = np.asarray(m.face_sizes)
    face_of_corner = np.repeat(np.arange(m.n_faces), sizes)
    if semi_e.max(initial=0) >= semi_v.max(initial=0):
        seed_vertices = np.asarray(m.edges)[int(np.argmax(semi_e))]
    else:
        seed_vertices = np.array([int(np.argmax(semi_v))])
    hits = np.bincount(face_of_corner[np.isin(fv, seed_vertices)], minlength=m.n_faces)
    seeds = np.flatnonzero(hits == len(seed_vertices))  # the faces on that edge (at that vertex)
    ring = np.unique(face_of_corner[np.isin(fv, fv[np.isin(face_of_corner, seeds)])]) if ring \
        else seeds
    keep = np.isin(face_of_corner, ring)
    used, local = np.unique(fv[keep], return_inverse=True)
    off = np.concatenate([[0], np.cumsum(sizes[ring])])
    faces = [local[off[i]:off[i + 1]].tolist() for i in range(len(ring))]
    sub = lisse.Mesh(np.asarray(m.points)[used], faces)
    e = np.asarray(m.edges)
    inside = np.isin(e, used).all(axis=1) & (es > 0)
    lookup = {int(v): i for i, v in enumerate(used)}
    pairs = np.array([[lookup[int(a)], lookup[int(b)]] for a, b in e[inside]], dtype=np.int64)
    sub_edges = {tuple(sorted(x)) for x in np.asarray(sub.edges).tolist()}
    present = np.array([tuple(sorted(p)) in sub_edges for p in pairs.tolist()], dtype=bool)
    if present.any():
        sub.set_edge_sharpness(pairs[present], es[inside][present])
    sharp = np.flatnonzero(vs[used] > 0)
    if sharp.size:
        sub.set_vertex_sharpness(sharp, vs[used][sharp])
    holes = np.asarray(m.holes, dtype=bool)
    if holes.size and holes[ring].any():
        sub.holes = holes[ring]
    return sub


def _compare_limit_points(m, surf, level, label):
    ours = surf.limit_points(level)
    ref = surf.limit_points(level, backend="opensubdiv")
    refined = lisse.subdivide(m, surf.scheme, level, **{k: surf.options[k] for k in
                              ("boundary", "crease_method", "triangle_rule")})
    assert ours.positions.shape == ref.positions.shape == (refined.n_vertices, 3)
    d = diagonal(m)
    dev = np.abs(ours.positions - ref.positions).max() / d
    # Tangents: the same pair as Far's (parallel, same sense; magnitudes are not promised)
    t1 = _parallel(ours.du, ref.du, d)
    t2 = _parallel(ours.dv, ref.dv, d)
    print(f"{label}: level {level} positions {dev:.1e}, 1-cos du {t1:.1e} dv {t2:.1e}")
    assert dev <= 1e-12
    assert t1 < 1e-12 and t2 < 1e-12


FAR_LIMIT_SHAPES = [p for p in SHAPES if p.stem not in FAR_LIMIT_TOO_FEW_MASK_SLOTS]


@pytest.mark.parametrize("path", FAR_LIMIT_SHAPES, ids=[p.stem for p in FAR_LIMIT_SHAPES])
def test_limit_points_match_far(path):
    """Our limit points equal Far's at the level where every semi-sharp value has decayed. Where
    that level of the whole shape is beyond the budget (catmark_rook: 51 million faces), the
    whole shape is compared at the deepest level within it, and the one-ring of its sharpest
    feature (a cage of its own, a few faces) at the decayed level."""
    m, surf = _surface(path)
    level = _decayed_level(m)
    if _refined_faces(m, surf.scheme, level) <= REFINED_FACE_BUDGET:
        _compare_limit_points(m, surf, level, path.stem)
        return
    within = max(k for k in range(level) if _refined_faces(m, surf.scheme, k) <= REFINED_FACE_BUDGET)
    _compare_limit_points(m, surf, within, path.stem)
    sub = _sharpest_one_ring(m)
    if _refined_faces(sub, surf.scheme, level) > REFINED_FACE_BUDGET:
        sub = _sharpest_one_ring(m, ring=False)
    assert _decayed_level(sub) == level
    assert _refined_faces(sub, surf.scheme, level) <= REFINED_FACE_BUDGET
    sub_surf = SubdivisionSurface(sub, surf.scheme, **surf.options)
    _compare_limit_points(sub, sub_surf, level, f"{path.stem} (one-ring of its sharpest feature)")


@pytest.mark.parametrize("path", BFR_SHAPES, ids=[p.stem for p in BFR_SHAPES])
def test_evaluate_matches_bfr(path):
    m, surf = _surface(path)
    faces, uv = _random_locations(surf, m, 1000, len(path.stem))
    a = surf.evaluate(faces, uv, derivatives=2)
    b = surf.evaluate(faces, uv, derivatives=2, backend="opensubdiv")
    d = diagonal(m)
    dev = np.abs(a.positions - b.positions).max() / d
    d1 = max(np.abs(a.du - b.du).max(), np.abs(a.dv - b.dv).max()) / d
    print(f"{path.stem}: max |P - Bfr| / diag = {dev:.2e}, first derivatives {d1:.2e}")
    if path.stem in BFR_APPROXIMATE:
        assert dev < 1e-3
        return
    assert dev <= 1e-10
    assert d1 <= 1e-10
    # second derivatives: relative to their size (they grow without bound at extraordinary
    # vertices, where both sides refine to a regular patch); for Loop the backend's corrected
    # ones (Bfr negates them on rotated sub-triangles: see opensubdiv_limit.cpp)
    for k in ("duu", "duv", "dvv"):
        x, y = getattr(a, k), getattr(b, k)
        scale = np.maximum(np.linalg.norm(y, axis=1), d)
        assert (np.linalg.norm(x - y, axis=1) / scale).max() <= 1e-8, k


@pytest.mark.parametrize("path", BFR_SHAPES, ids=[p.stem for p in BFR_SHAPES])
def test_second_derivatives_match_differences_of_bfr(path):
    """Second derivatives against central differences of Bfr's first derivatives (a reference
    independent of Bfr's own second derivatives, which OpenSubdiv 3.5 negates on the rotated
    sub-triangles of Loop patches; the backend corrects them)."""
    m, surf = _surface(path)
    faces, uv = _random_locations(surf, m, 300, 11)
    sizes = np.asarray(m.face_sizes)[faces]
    if surf.scheme == "loop":
        centre = np.full_like(uv, 1.0 / 3.0)
    else:
        centre = np.where((sizes == 4)[:, None], 0.5, np.floor(uv * 2) / 2 + 0.25)
    uv = centre + 0.98 * (uv - centre)  # room for the differences
    h = 1e-6
    a = surf.evaluate(faces, uv, derivatives=2)
    # where Bfr only approximates the limit (its first derivatives too), differences of ours,
    # which test_evaluate_exact_at_refined_vertices checks against Far's exact limit
    ref_backend = "lisse" if path.stem in BFR_APPROXIMATE else "opensubdiv"
    ev = lambda du: surf.evaluate(faces, uv + du, derivatives=1, backend=ref_backend)
    up, um, vp, vm = ev([h, 0]), ev([-h, 0]), ev([0, h]), ev([0, -h])
    ref = {"duu": (up.du - um.du) / (2 * h), "duv": (vp.du - vm.du) / (2 * h),
           "dvv": (vp.dv - vm.dv) / (2 * h)}
    d = diagonal(m)
    worst = 0.0
    for k, y in ref.items():
        x = getattr(a, k)
        scale = np.maximum(np.linalg.norm(y, axis=1), d)
        worst = max(worst, float((np.linalg.norm(x - y, axis=1) / scale).max()))
    print(f"{path.stem}: second derivatives vs differences of Bfr's first: {worst:.1e}")
    assert worst <= 1e-5


def _refined_vertex_locations(m, scheme, levels, rng, count):
    """(face, uv, vertex index at the deepest level) of corner 0 of random nested child faces:
    the parametric position of a refined vertex, whose exact limit Far's Limit gives."""
    sizes = np.asarray(m.face_sizes)
    off = np.concatenate([[0], np.cumsum(sizes)])
    quadrant = [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5)]
    faces, uvs, verts = [], [], []
    live = np.flatnonzero(~np.asarray(m.holes, dtype=bool)) if np.asarray(m.holes).size \
        else np.arange(m.n_faces)
    for _ in range(count):
        f = int(rng.choice(live))
        depth = int(rng.integers(1, len(levels)))
        n = int(sizes[f])
        if scheme == "loop":
            k = int(rng.integers(0, 4))
            g = 4 * f + k
            origin = np.array([(0, 0), (0.5, 0), (0, 0.5), (0.5, 0.5)][k], float)
            M = 0.5 * (np.eye(2) if k < 3 else -np.eye(2))
        else:
            k = int(rng.integers(0, n))
            g = off[f] + k
            if n == 4:
                origin, M = np.array(quadrant[k]), 0.5 * np.eye(2)
            else:
                dd = math.ceil(math.sqrt(n))
                origin, M = np.array([k % dd, k // dd], float), 0.5 * np.eye(2)
        for _ in range(depth - 1):
            k = int(rng.integers(0, 4))
            g = 4 * g + k
            if scheme == "loop":
                loc = [(0, 0), (1, 0), (0, 1), (1, 1)][k]
                origin = origin + M @ (0.5 * np.array(loc, float))
                M = M @ (0.5 * (np.eye(2) if k < 3 else -np.eye(2)))
            else:
                origin = origin + M @ np.array(quadrant[k])
                M = M * 0.5
        refined = levels[depth]
        fo = np.asarray(refined.face_offsets)
        verts.append(int(np.asarray(refined.face_vertices)[fo[g]]))
        faces.append(f)
        uvs.append(origin)
    return np.asarray(faces), np.asarray(uvs), np.asarray(verts)


# Far's Limit is exact once the sharpness has decayed; catmark_rook needs 8 levels (51 million
# faces), more than a test may use: Bfr (approximation level 10 > its sharpness 7.9) checks it.
EXACT_SHAPES = [p for p in FAR_LIMIT_SHAPES if _decayed_level(read_quiet(p)) <= 5]


@pytest.mark.parametrize("path", EXACT_SHAPES, ids=[p.stem for p in EXACT_SHAPES])
def test_evaluate_exact_at_refined_vertices(path):
    """An exact reference independent of Bfr: at the parametric position of a vertex of level
    k, the limit is Far's Limit of that vertex (vertices keep their index through the levels),
    taken at a level where every semi-sharp value has decayed."""
    m, surf = _surface(path)
    opts = {k: surf.options[k] for k in ("boundary", "crease_method", "triangle_rule")}
    deep = max(_decayed_level(m), 3)
    levels = [m] + [lisse.subdivide(m, surf.scheme, k, **opts) for k in range(1, 4)]
    rng = np.random.default_rng(7)
    faces, uv, verts = _refined_vertex_locations(m, surf.scheme, levels, rng, 300)
    keep = np.isin(faces, _live_faces(surf, m))
    # Far's Limit is exact except where Sdc applies a mask that is not the limit: darts (one
    # sharp edge; the smooth mask) and smooth valence-2 vertices (the corner mask)
    R = lisse.subdivide(m, surf.scheme, deep, **opts)
    e = np.asarray(R.edges)
    sharp = np.asarray(R.edge_sharpness) > 0
    nsharp = np.bincount(e[sharp].ravel(), minlength=R.n_vertices)
    valence = np.bincount(e.ravel(), minlength=R.n_vertices)
    vs = np.asarray(R.vertex_sharpness) > 0
    inexact = ((nsharp == 1) & ~vs) | ((valence == 2) & (nsharp == 0) & ~vs)
    keep &= ~inexact[verts]
    faces, uv, verts = faces[keep], uv[keep], verts[keep]
    assert len(verts) > 100
    exact = surf.limit_points(deep, backend="opensubdiv").positions[verts]
    d = diagonal(m)
    ours = np.abs(surf.evaluate(faces, uv).positions - exact).max() / d
    bfr = float("nan") if path.stem in BFR_CRASHES else \
        np.abs(surf.evaluate(faces, uv, backend="opensubdiv").positions - exact).max() / d
    print(f"{path.stem}: |ours - Far limit| {ours:.1e}, |Bfr - Far limit| {bfr:.1e} (of diag)")
    assert ours <= 1e-12
    if path.stem in BFR_APPROXIMATE:
        assert bfr > 1e-6  # Bfr's own approximation error, the cause of its deviation above


def test_regular_torus_exact_with_derivatives():
    m, surf = _surface(CORPUS / "catmark_torus.obj")
    rng = np.random.default_rng(1)
    f = rng.integers(0, m.n_faces, 500)
    uv = rng.random((500, 2))
    a = surf.evaluate(f, uv, derivatives=2)
    b = surf.evaluate(f, uv, derivatives=2, backend="opensubdiv")
    for k in ("positions", "du", "dv", "duu", "duv", "dvv"):
        assert np.abs(getattr(a, k) - getattr(b, k)).max() < 1e-10 * diagonal(m)


@pytest.mark.parametrize("name", ["catmark_cube", "loop_icosahedron", "catmark_inf_crease0",
                                  "loop_icos_infsharp", "catmark_pyramid"])
def test_convergence_to_limit_points(name):
    """The cage's vertices, refined, approach their limit points geometrically: the exact limit
    of each vertex is our evaluation at its corner of a face (checked above against Far)."""
    m, surf = _surface(CORPUS / f"{name}.obj")
    sizes = np.asarray(m.face_sizes)
    off = np.concatenate([[0], np.cumsum(sizes)])
    fv = np.asarray(m.face_vertices)
    faces, uv = np.zeros(m.n_vertices, np.int64), np.zeros((m.n_vertices, 2))
    quad = [(0, 0), (1, 0), (1, 1), (0, 1)]
    for f in range(m.n_faces):
        n = int(sizes[f])
        d = math.ceil(math.sqrt(n))
        for k in range(n):
            v = fv[off[f] + k]
            faces[v] = f
            uv[v] = (quad[k] if n == 4 else (k % d, k // d)) if surf.scheme != "loop" \
                else [(0, 0), (1, 0), (0, 1)][k]
    limit = surf.evaluate(faces, uv).positions
    errs = []
    for level in range(1, 7):
        refined = lisse.subdivide(m, surf.scheme, level, boundary=surf.options["boundary"])
        errs.append(np.abs(np.asarray(refined.points)[:m.n_vertices] - limit).max())
    ratios = np.array(errs[1:]) / np.array(errs[:-1])
    assert (ratios < 0.75).all(), ratios
    if name in ("catmark_cube", "loop_icosahedron"):  # no darts, no valence 2: Far's masks exact
        assert np.allclose(surf.limit_points(1).positions[:m.n_vertices], limit, atol=1e-13)


@pytest.mark.parametrize("path", [CORPUS / f"{n}.obj" for n in
                                  ("catmark_cube", "catmark_pyramid", "catmark_nonquads",
                                   "catmark_hole_test1", "loop_icosahedron", "loop_saddle_edgeonly",
                                   "catmark_val2_back2back")],
                         ids=lambda p: p.stem)
def test_tessellation_watertight(path):
    m, surf = _surface(path)
    for backend in ("lisse", "opensubdiv"):
        tess, normals = surf.tessellate(4, backend=backend)
        assert normals.shape == (tess.n_vertices, 3)
        assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
        # shared edges are shared vertices: the tessellation has the cage's boundary loops (and,
        # with holes, is still a manifold mesh)
        assert tess.is_manifold
        if not np.asarray(m.holes).any():
            assert len(tess.boundary_loops) == len(m.boundary_loops)
            assert tess.is_closed == m.is_closed
    a, _ = surf.tessellate(4)
    b, _ = surf.tessellate(4, backend="opensubdiv")
    assert np.abs(np.asarray(a.points) - np.asarray(b.points)).max() <= 1e-10 * diagonal(m)


def test_tessellation_normals_converge():
    """Vertex normals of the tessellated mesh (area-weighted face normals) approach the
    analytic normals of the smooth (regular, torus-like) limit at second order."""
    m, surf = _surface(CORPUS / "catmark_torus.obj")
    errs = []
    for rate in (4, 8, 16):
        tess, normals = surf.tessellate(rate)
        p = np.asarray(tess.points)
        fv = np.asarray(tess.face_vertices).reshape(-1, 4)
        acc = np.zeros_like(p)
        for k in range(4):
            a, b, c = fv[:, k], fv[:, (k + 1) % 4], fv[:, (k + 3) % 4]
            w = np.cross(p[b] - p[a], p[c] - p[a])
            np.add.at(acc, a, w)
        acc /= np.linalg.norm(acc, axis=1, keepdims=True)
        errs.append(np.abs(acc - normals).max())
    assert errs[0] / errs[1] > 3.0 and errs[1] / errs[2] > 3.0, errs


@pytest.mark.parametrize("name", ["catmark_cube", "catmark_pyramid", "catmark_nonquads",
                                  "catmark_tent", "loop_icosahedron", "loop_saddle_edgeonly"])
def test_tessellation_per_face_rates_stay_watertight(name):
    """Random rates per face: neighbours of different rates share their edge's points (no
    T-junction), so the tessellation is a manifold with the cage's boundary loops."""
    m, surf = _surface(CORPUS / f"{name}.obj")
    rates = np.random.default_rng(3).integers(1, 7, m.n_faces)
    tess, normals = surf.tessellate(rates)
    assert normals.shape == (tess.n_vertices, 3)
    assert tess.is_manifold
    assert tess.is_closed == m.is_closed
    assert len(tess.boundary_loops) == len(m.boundary_loops)
    uniform, _ = surf.tessellate(int(rates.max()))
    assert tess.n_vertices < uniform.n_vertices


def test_tessellation_per_face_rates():
    m, surf = _surface(CORPUS / "catmark_cube.obj")
    tess, _ = surf.tessellate([2] * m.n_faces)
    assert tess.n_faces == 4 * m.n_faces and tess.is_closed
    with pytest.raises(ValueError, match="rate"):
        surf.tessellate(0)


@pytest.mark.parametrize("name", ["catmark_nonman_quadpole8", "loop_nonman_edges", None])
def test_tessellation_of_faces_repeating_a_vertex_has_no_unused_points(name):
    """A face that lists a vertex twice (a quad pole's '4 3 5 5', Loop's '66 66 66') has one
    point there, not one per corner: every point of the tessellation is a polygon corner (the
    second corner's point was left unused, an isolated vertex in the written mesh), and the
    shared point is Bfr's."""
    if name is None:
        pts = np.random.default_rng(0).normal(size=(5, 3))
        m = lisse.Mesh(pts, [[0, 1, 0, 2], [0, 2, 3, 4]])
        surf = SubdivisionSurface(m)
    else:
        m, surf = _surface(CORPUS / f"{name}.obj")
    for rates in (1, 2, 3, np.random.default_rng(1).integers(1, 3, m.n_faces)):  # (two rates:
        # a non-manifold edge takes no more)
        tess, _ = surf.tessellate(rates)
        used = np.zeros(tess.n_vertices, bool)
        used[np.asarray(tess.face_vertices)] = True
        assert used.all(), (rates, np.flatnonzero(~used))
    ref, _ = surf.tessellate(3, backend="opensubdiv")
    a, _ = surf.tessellate(3)
    assert np.abs(np.asarray(a.points) - np.asarray(ref.points)).max() <= 1e-10 * diagonal(m)


def test_far_limit_refuses_the_edge_with_100_faces():
    """The reason FAR_LIMIT_TOO_FEW_MASK_SLOTS leaves catmark_nonman_edge100 to Bfr."""
    m, surf = _surface(CORPUS / "catmark_nonman_edge100.obj")
    with pytest.raises(RuntimeError, match="max valence 102"):
        surf.limit_points(1, backend="opensubdiv")


def test_evaluate_one_point_per_face_next_to_degenerate_edges():
    """Faces repeating a vertex in a row (degenerate edges), one point per face, so that each
    face is refined on its own one-ring: the smallest cage of the kind, then every face of
    catmark_nonman_edges at the points along and next to its sides, against Bfr."""
    pts = np.array([[0.0, 0, 0], [1, 0, 0.2], [1, 1, -0.3], [0, 1, 0.4]])
    surf = SubdivisionSurface(lisse.Mesh(pts, [[0, 0, 1, 1], [3, 0, 1, 2]]))
    for uv in ([0.5, 0.0], [0.3, 0.1], [0.5, 0.5], [0.9, 0.95]):
        for f in (0, 1):
            a = surf.evaluate([f], [uv], derivatives=1)
            b = surf.evaluate([f], [uv], derivatives=1, backend="opensubdiv")
            assert np.abs(a.positions - b.positions).max() <= 1e-14, (f, uv)
            assert np.abs(a.du - b.du).max() <= 1e-12 and np.abs(a.dv - b.dv).max() <= 1e-12
    m, surf = _surface(CORPUS / "catmark_nonman_edges.obj")
    d = diagonal(m)
    faces = _live_faces(surf, m)
    faces = faces[np.asarray(m.face_sizes)[faces] == 4]
    for uv in ([0.5, 0.0], [0.125, 0.125], [0.75, 0.375], [0.375, 0.625], [0.125, 0.875]):
        loc = np.tile(uv, (len(faces), 1))
        # one call per face: the one-ring path (a call with many points per face refines the
        # faces' rings together as one region)
        a = np.concatenate([surf.evaluate([f], [uv]).positions for f in faces])
        b = surf.evaluate(faces, loc, backend="opensubdiv").positions
        assert np.abs(a - b).max() <= 1e-12 * d, uv


def _edge_face_counts(m):
    """How many edges have k faces, k = 0, 1, 2, ..."""
    return np.bincount(np.bincount(np.asarray(m.face_edges).ravel(), minlength=m.n_edges))


@pytest.mark.parametrize("name", ["catmark_fan", "catmark_nonman_edges", "catmark_nonman_edge100",
                                  "loop_nonman_edges", "loop_nonman_edge100"])
def test_tessellate_and_closest_point_on_non_manifold_cages(name):
    """Non-manifold cages: the tessellation is watertight where the cage is (each cage edge with
    k != 2 faces, boundary or non-manifold, becomes `rate` tessellation edges with k faces, and
    no interior edge opens: a crack would add boundary edges), its points are Bfr's, and
    closest points lie on the limit as Bfr evaluates it."""
    m, surf = _surface(CORPUS / f"{name}.obj")
    d = diagonal(m)
    rate = 4
    tess, normals = surf.tessellate(rate)
    ref, _ = surf.tessellate(rate, backend="opensubdiv")
    p = np.asarray(tess.points)
    assert np.abs(p - np.asarray(ref.points)).max() <= 1e-10 * d
    # unit normals, except where degenerate edges collapse the limit: a side of a face to one
    # point (the limit point of the vertex the face repeats), or a whole face to a curve (its
    # cells have no area); the tessellation gives no normal (zero) there
    length = np.linalg.norm(normals, axis=1)
    unit = np.isclose(length, 1.0)
    assert (unit | (length == 0)).all()
    if (~unit).any():
        fv, off = np.asarray(m.face_vertices), np.asarray(m.face_offsets)
        nxt = np.arange(len(fv)) + 1
        nxt[off[1:] - 1] = off[:-1]
        collapsed = surf.limit_points(0).positions[np.unique(fv[fv == fv[nxt]])]
        at_point = np.linalg.norm(p[:, None, :] - collapsed[None], axis=2).min(axis=1) <= 1e-9 * d
        tv, toff = np.asarray(tess.face_vertices), np.asarray(tess.face_offsets)
        tnxt = np.arange(len(tv)) + 1
        tnxt[toff[1:] - 1] = toff[:-1]
        cell = np.repeat(np.arange(tess.n_faces), np.diff(toff))
        area = np.zeros((tess.n_faces, 3))
        np.add.at(area, cell, np.cross(p[tv], p[tv[tnxt]]))
        flat = np.linalg.norm(area, axis=1) <= 1e-12 * d * d
        on_flat_cell = np.zeros(len(p), bool)
        on_flat_cell[tv[flat[cell]]] = True
        assert (at_point | on_flat_cell)[~unit].all()
    cage, fine = _edge_face_counts(m), _edge_face_counts(tess)
    assert len(cage) >= 4 or (len(cage) == 4 and cage[3] > 0)  # some edge has 3+ faces
    assert len(fine) == len(cage)
    for k in range(len(cage)):
        if k != 2:
            assert fine[k] == rate * cage[k], (k, fine[k], cage[k])
    assert len(tess.non_manifold_edges()) > 0

    faces, uv = _random_locations(surf, m, 200, 3)
    r = surf.evaluate(faces, uv, derivatives=1)
    h = 1e-3 * d
    q = r.positions + h * r.normals
    f, uv2, pos, dist = surf.closest_point(q)
    assert np.abs(pos - surf.evaluate(f, uv2).positions).max() <= 1e-14 * d
    # Bfr's reference away from the corners of the (sub-)face domains: within 2^-10 (its
    # approximation level) of an irregular vertex Bfr evaluates a linear approximation (on
    # loop_nonman_edges next to vertex 66, repeated by face 79, it parts from our exact
    # refinement exactly below that distance, by up to 3e-5 of the diagonal)
    sizes = np.asarray(m.face_sizes)[f]
    if surf.scheme == "loop":
        corners = np.array([[0.0, 0.0], [1, 0], [0, 1]])[None]
    else:
        quad = np.array([[0.0, 0.0], [1, 0], [1, 1], [0, 1]])
        base = np.where((sizes == 4)[:, None], 0.0, np.floor(uv2 * 2) / 2)
        corners = base[:, None, :] + np.where((sizes == 4)[:, None, None], quad, 0.5 * quad)
    apart = np.abs(uv2[:, None, :] - corners).max(axis=2).min(axis=1) > 2.0 ** -10
    assert apart.sum() >= 150
    on_limit = surf.evaluate(f[apart], uv2[apart], backend="opensubdiv").positions
    assert np.abs(pos[apart] - on_limit).max() <= 1e-10 * d
    assert np.abs(np.linalg.norm(q - pos, axis=1) - dist).max() <= 1e-12 * d
    # never farther than the point it was offset from (sheets meeting at a non-manifold edge
    # may be nearer); on catmark_fan, whose sheets stay apart, that point itself
    assert (dist <= h * (1 + 1e-9)).all()
    if name == "catmark_fan":
        assert np.abs(pos - r.positions).max() <= 1e-6 * d


@pytest.mark.parametrize("name", ["catmark_cube", "catmark_pyramid", "loop_icosahedron"])
def test_closest_point_recovers_offset_points(name):
    m, surf = _surface(CORPUS / f"{name}.obj")
    faces, uv = _random_locations(surf, m, 200, 3)
    r = surf.evaluate(faces, uv, derivatives=1)
    h = 0.02 * diagonal(m)
    q = r.positions + h * r.normals
    f, uv2, pos, dist = surf.closest_point(q)
    assert np.abs(dist - h).max() <= 1e-7 * diagonal(m)
    assert np.abs(pos - r.positions).max() <= 1e-6 * diagonal(m)
    again = surf.evaluate(f, uv2).positions
    assert np.abs(again - pos).max() <= 1e-14 * diagonal(m)


def test_bad_input():
    surf = SubdivisionSurface(lisse.shapes.cube())
    with pytest.raises(ValueError, match="outside"):
        surf.evaluate([0], [[1.5, 0.2]])
    with pytest.raises(ValueError, match="outside"):
        surf.evaluate([0], [[-0.1, 0.2]], backend="opensubdiv")
    with pytest.raises(ValueError, match="out of range"):
        surf.evaluate([99], [[0.5, 0.2]])
    with pytest.raises(ValueError, match="out of range"):
        surf.evaluate([-1], [[0.5, 0.2]], backend="opensubdiv")
    with pytest.raises(ValueError, match="uv"):
        surf.evaluate([0, 1], [[0.5, 0.2]])
    with pytest.raises(ValueError, match="uv"):
        surf.evaluate([0], [0.5, 0.2])
    with pytest.raises(ValueError, match="faces"):
        surf.evaluate([[0]], [[0.5, 0.2]])
    with pytest.raises(ValueError, match="faces"):
        surf.evaluate([0.5], [[0.5, 0.2]])
    with pytest.raises(ValueError, match="outside"):
        surf.evaluate([0], [[np.nan, 0.2]], backend="opensubdiv")
    with pytest.raises(ValueError, match="derivatives"):
        surf.evaluate([0], [[0.5, 0.5]], derivatives=3)
    with pytest.raises(ValueError, match="approx_level"):
        surf.evaluate([0], [[0.5, 0.5]], backend="opensubdiv", approx_level=12)
    with pytest.raises(ValueError, match="level"):
        surf.limit_points(-1)
    with pytest.raises(ValueError, match="points"):
        surf.closest_point([1.0, 2.0])
    m, hs = _surface(CORPUS / "catmark_hole_test1.obj")
    hole = int(np.flatnonzero(np.asarray(m.holes))[0])
    for backend in ("lisse", "opensubdiv"):
        with pytest.raises(ValueError, match="hole"):
            hs.evaluate([hole], [[0.5, 0.5]], backend=backend)
    # n-gon: outside the sub-faces; Loop: outside the triangle
    m, ng = _surface(CORPUS / "catmark_pyramid.obj")
    tri = int(np.flatnonzero(np.asarray(m.face_sizes) == 3)[0])
    with pytest.raises(ValueError, match="outside"):
        ng.evaluate([tri], [[1.2, 1.2]])  # sub-face 3 of a triangle does not exist
    m, lp = _surface(CORPUS / "loop_cube.obj")
    with pytest.raises(ValueError, match="outside"):
        lp.evaluate([0], [[0.7, 0.7]])
    with pytest.raises(ValueError, match="mode"):
        corners = int(np.asarray(m.face_sizes).sum())
        lp.evaluate_face_varying([0], [[0.1, 0.1]], values=np.zeros((corners, 2)),
                                 indices=np.arange(corners, dtype=np.int32), mode="sometimes")


FVAR = sorted(CORPUS.glob("*_fvar_*.obj"))


@pytest.mark.parametrize("mode", FVAR_MODES)
@pytest.mark.parametrize("path", FVAR, ids=[p.stem for p in FVAR])
def test_face_varying_refinement_matches_far(path, mode):
    m = read_quiet(path)
    o = corpus_options(path.stem, m)
    kw = dict(mode=mode, scheme=o["scheme"], boundary=o["boundary"],
              crease_method=o["crease_method"], triangle_rule=o["triangle_rule"])
    for level in (1, 3):
        values, indices = refine_face_varying(m, level=level, **kw)
        ref_values, ref_indices = refine_face_varying(m, level=level, backend="opensubdiv", **kw)
        refined = lisse.subdivide(m, o["scheme"], level, boundary=o["boundary"])
        assert indices.shape == ref_indices.shape == (int(np.asarray(refined.face_sizes).sum()),)
        assert values.shape[1] == np.asarray(m.uv).shape[1]
        # per corner of the refined faces (the two backends number the values differently)
        dev = np.abs(values[indices] - ref_values[ref_indices]).max()
        assert dev <= 1e-12, (level, dev)
    plan = lisse.SubdivisionPlan(m, o["scheme"], 3, boundary=o["boundary"])
    pv, pi = plan.refine_face_varying(mode=mode)
    assert np.abs(pv[pi] - values[indices]).max() <= 1e-15


@pytest.mark.parametrize("mode", FVAR_MODES)
@pytest.mark.parametrize("path", FVAR, ids=[p.stem for p in FVAR])
def test_face_varying_evaluation_matches_bfr(path, mode):
    m, surf = _surface(path)
    faces, uv = _random_locations(surf, m, 300, 5)
    ours = surf.evaluate_face_varying(faces, uv, mode=mode)
    ref = surf.evaluate_face_varying(faces, uv, mode=mode, backend="opensubdiv")
    assert ours.shape == ref.shape == (300, np.asarray(m.uv).shape[1])
    assert np.abs(ours - ref).max() <= 1e-12


def test_face_varying_modes_differ():
    """The corpus shapes distinguish the modes (so the checks above are not vacuous)."""
    m = read_quiet(CORPUS / "catmark_fvar_bound1.obj")
    results = [refine_face_varying(m, level=2, mode=mode, backend="opensubdiv", boundary="edge-only")
               for mode in FVAR_MODES]
    per_corner = [v[i] for v, i in results]
    distinct = {tuple(np.round(x, 12).ravel()) for x in per_corner}
    assert len(distinct) == len(FVAR_MODES)


def test_cli_limit(tmp_path):
    from lisse.cli import main
    src = tmp_path / "cube.obj"
    lisse.write(str(src), lisse.shapes.cube())
    out = tmp_path / "limit.obj"
    assert main(["limit", str(src), "-o", str(out), "--rate", "3"]) == 0
    tess = lisse.read(str(out))
    assert tess.n_faces == 6 * 9 and tess.is_closed
