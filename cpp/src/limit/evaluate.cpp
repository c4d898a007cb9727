// Exact evaluation at (face, u, v), Catmull-Clark: the face's sub-patch containing the point is
// found by local refinement of one-rings with our own kernel (refineLevel + interpolate) until it
// is a regular bicubic B-spline patch (interior, or with boundary / infinitely sharp crease /
// corner phantom points as OpenSubdiv's regular patches), then evaluated in closed form.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <glm/glm.hpp>

#include <type_traits>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/progress.hpp"
#include "lisse/limit/limit.hpp"
#include "limit/masks.hpp"
#include "limit/regular_patches.hpp"
#include "limit/unit_frame.hpp"
#include "subdiv/interpolate.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/rules.hpp"
#include "subdiv/topology.hpp"

namespace lisse::limit {
namespace {

using subdiv::Level;
using subdiv::Options;
using subdiv::Scheme;
namespace rules = subdiv::rules;

using glm::dvec3;
// A plain `dvec3 x;` is not zeroed (GLM without GLM_FORCE_CTOR_INIT): sums start from
// dvec3(0.0). Being trivial, value-initialisation (`std::array<dvec3, 16> G{}`) zeroes it.
// (Each expression below keeps the order of the per-coordinate arithmetic it replaced: GLM's
// operators work coordinate by coordinate, so the results are the same bit for bit.)
static_assert(std::is_trivially_default_constructible<dvec3>::value, "GLM_FORCE_CTOR_INIT set?");

// A level with its points and a vertex -> corners index (for one-ring extraction).
struct Stage {
  Level L;
  std::vector<double> pts;
  std::vector<int32_t> vcOffsets, vcCorners;
  void indexCorners() {
    vcOffsets.assign(L.numVertices + 1, 0);
    for (int32_t v : L.cornerVert) ++vcOffsets[v + 1];
    for (int32_t v = 0; v < L.numVertices; ++v) vcOffsets[v + 1] += vcOffsets[v];
    vcCorners.resize(L.cornerVert.size());
    std::vector<int32_t> fill(vcOffsets.begin(), vcOffsets.end() - 1);
    for (int32_t c = 0; c < static_cast<int32_t>(L.cornerVert.size()); ++c)
      vcCorners[fill[L.cornerVert[c]]++] = c;
  }
  dvec3 point(int32_t v) const { return {pts[3 * v], pts[3 * v + 1], pts[3 * v + 2]}; }
};

// Where a quad's corner k and its vertex's ring sit in the quad's 4 x 4 control grid ({row,
// column}, the column along u): the vertex, the far corners of the faces across the corner's
// incoming and outgoing edges (A, B) and the diagonal.
constexpr int kGridPos[4][2] = {{1, 1}, {1, 2}, {2, 2}, {2, 1}};
constexpr int kGridOppA[4][2] = {{1, 0}, {0, 2}, {2, 3}, {3, 1}};
constexpr int kGridOppB[4][2] = {{0, 1}, {1, 3}, {3, 2}, {2, 0}};
constexpr int kGridDiag[4][2] = {{0, 0}, {0, 3}, {3, 3}, {3, 0}};

// The ring of corner c's vertex beyond c's face, when four quads surround it (no fewer, no
// more): the vertices at kGridOppA, kGridOppB and kGridDiag. False otherwise.
bool quadRing(const Level& L, int32_t c, int32_t (&ring)[3]) {
  auto quad = [&](int32_t x) { return L.faceLength(L.faceOf(x)) == 4; };
  const int32_t c1 = L.cornerTwin[L.prev(c)];
  if (c1 < 0 || !quad(c1)) return false;
  const int32_t c2 = L.cornerTwin[L.prev(c1)];
  if (c2 < 0 || !quad(c2)) return false;
  const int32_t c3 = L.cornerTwin[L.prev(c2)];
  if (c3 < 0 || !quad(c3) || L.cornerTwin[L.prev(c3)] != c) return false;
  if (c1 == c || c2 == c || c3 == c) return false;  // valence 1, 2 or 3, not 4
  ring[0] = L.cornerVert[L.prev(c1)];
  ring[1] = L.cornerVert[L.prev(c2)];
  ring[2] = L.cornerVert[L.next(L.next(c2))];
  return true;
}

// The 3 x 3 block of quad face f's control grid about its corner k whose vertex V is smooth
// with four quads around it (the 4 x 4 grid's other row and column set to zero), or false.
// At that corner the bicubic patch's value and first and second derivatives take nothing from
// that row and column (B0, B0', B0'' vanish at 1 and B3, B3', B3'' at 0), so the block alone
// gives the exact limit there whatever the rest of f's neighbourhood (a non-manifold edge, a
// vertex of high valence).
bool smoothCornerBlock(const Stage& S, int32_t f, int k, std::array<dvec3, 16>& G) {
  const Level& L = S.L;
  if (L.faceLength(f) != 4) return false;
  const int32_t c = L.faceBegin(f) + k, V = L.cornerVert[c];
  if (L.vertRule[V] != rules::kRuleSmooth || L.vertCorner[V] < 0) return false;
  int32_t ring[3];
  if (!quadRing(L, c, ring)) return false;
  // V's four quads in turn (as quadRing walks them), their vertices in f's frame at corner k:
  // a step along f's outgoing edge at V is dn, along its incoming edge dp (grid rows, columns)
  const int r0 = kGridPos[k][0], c0 = kGridPos[k][1];
  const int dn[2] = {kGridPos[(k + 1) % 4][0] - r0, kGridPos[(k + 1) % 4][1] - c0};
  const int dp[2] = {kGridPos[(k + 3) % 4][0] - r0, kGridPos[(k + 3) % 4][1] - c0};
  G.fill(dvec3(0.0));
  auto set = [&](int a, int b, int32_t v) {
    G[4 * (r0 + a * dn[0] + b * dp[0]) + (c0 + a * dn[1] + b * dp[1])] = S.point(v);
  };
  const int32_t c1 = L.cornerTwin[L.prev(c)], c2 = L.cornerTwin[L.prev(c1)],
                c3 = L.cornerTwin[L.prev(c2)];
  set(0, 0, V);
  set(1, 0, L.cornerVert[L.next(c)]), set(1, 1, L.cornerVert[L.next(L.next(c))]);
  set(0, 1, L.cornerVert[L.prev(c)]), set(-1, 1, L.cornerVert[L.next(L.next(c1))]);
  set(-1, 0, ring[0]), set(-1, -1, ring[2]);
  set(0, -1, ring[1]), set(1, -1, L.cornerVert[L.next(L.next(c3))]);
  return true;
}

// The regular-patch control grid of quad face f, or false when the patch is not regular.
//
// anyValence: also at a corner whose vertex is non-manifold or has more than four faces
// (*crowdedCorner then tells whether f has one), when f's edges there make the patch a corner
// or crease patch whatever else meets at the vertex: an infinitely sharp vertex with both of
// f's edges there infinitely sharp (the vertex point is the vertex at every level), or a crease
// vertex (no vertex sharpness; exactly two sharp edges, its rule says) whose two sharp edges are
// f's cut edge there and the cut edge of the quad across f's other edge (the crease rule takes
// its point from those two edges alone). The vertex's other faces and edges then reach f's patch
// only through that vertex point, as they do at a boundary corner or crease of four faces. (A
// random triangle soup: every vertex non-manifold and every edge a boundary; edges shared by two
// triangles in the same direction, non-manifold creases.) Without it such a vertex is refused
// outright (the walk then refines on to the deepest level at it).
bool regularGrid(const Stage& S, int32_t f, std::array<dvec3, 16>& G, bool anyValence = false,
                 bool* crowdedCorner = nullptr) {
  const Level& L = S.L;
  if (L.faceLength(f) != 4) return false;
  const int32_t c0 = L.faceBegin(f);
  auto quad = [&](int32_t c) { return L.faceLength(L.faceOf(c)) == 4; };
  auto cut = [&](int32_t c) { return rules::isInfinite(L.edgeSharpness[L.edgeOf(c)]); };
  bool present[16] = {};
  auto set = [&](int r, int col, int32_t v) {
    G[4 * r + col] = S.point(v);
    present[4 * r + col] = true;
  };
  if (crowdedCorner) *crowdedCorner = false;
  thread_local std::vector<int32_t> edges;
  for (int k = 0; k < 4; ++k) {
    const int32_t c = c0 + k, V = L.cornerVert[c];
    const bool crowded = L.vertCorner[V] < 0 ||
                         (!S.vcOffsets.empty() && S.vcOffsets[V + 1] - S.vcOffsets[V] > 4);
    const float vs = L.vertSharpness[V];
    int sharpCount = 0;
    if (crowded) {
      // the rules below with what f's own edges tell, never walking the vertex's edges (a walk
      // per face at a vertex of many faces made each level quadratic in its valence)
      if (!anyValence) return false;
      const uint8_t rule = L.vertRule[V];
      if (!(rule == rules::kRuleCorner && rules::isInfinite(vs)) &&
          !(rule == rules::kRuleCrease && vs == 0))
        return false;
      // (a degenerate edge (V, V) counts twice among V's sharp edges: not these rules' case)
      auto degenerate = [&](int32_t x) {
        const int32_t e = L.edgeOf(x);
        return L.edgeVerts[2 * e] == L.edgeVerts[2 * e + 1];
      };
      if (degenerate(c) || degenerate(L.prev(c))) return false;
      if (cut(c) != cut(L.prev(c))) {  // a crease: the cut edge of the quad across, at V
        const int32_t t = cut(c) ? L.cornerTwin[L.prev(c)] : L.cornerTwin[c];
        if (t < 0 || degenerate(cut(c) ? L.prev(t) : L.next(t))) return false;
      }
      if (crowdedCorner) *crowdedCorner = true;
    } else if (L.vertRule[V] == rules::kRuleSmooth) {
      // No sharp edge and no vertex sharpness at a smooth vertex (its rule says so): regular
      // when its four faces are quads around it.
      int32_t ring[3];
      if (!quadRing(L, c, ring)) return false;
      set(kGridPos[k][0], kGridPos[k][1], V);
      set(kGridOppA[k][0], kGridOppA[k][1], ring[0]);
      set(kGridOppB[k][0], kGridOppB[k][1], ring[1]);
      set(kGridDiag[k][0], kGridDiag[k][1], ring[2]);
      continue;
    } else {
      if (vs > 0 && !rules::isInfinite(vs)) return false;
      edges.clear();
      subdiv::vertexEdges(L, V, edges);
      for (int32_t e : edges) {
        const float s = L.edgeSharpness[e];
        if (s > 0 && !rules::isInfinite(s)) return false;
        sharpCount += s > 0;
      }
    }
    set(kGridPos[k][0], kGridPos[k][1], V);
    const bool cutIn = cut(L.prev(c)), cutOut = cut(c);
    const uint8_t rule = L.vertRule[V];
    if (!cutIn && !cutOut) {
      return false;  // not smooth (handled above), yet neither of this face's edges is cut
    } else if (cutIn && !cutOut) {
      if (rule != rules::kRuleCrease || vs > 0) return false;
      const int32_t t = L.cornerTwin[c];
      if (t < 0) return false;
      const int32_t c3 = L.next(t);
      if (!quad(c3) || !cut(c3)) return false;
      set(kGridOppB[k][0], kGridOppB[k][1], L.cornerVert[L.next(c3)]);
    } else if (!cutIn && cutOut) {
      if (rule != rules::kRuleCrease || vs > 0) return false;
      const int32_t c1 = L.cornerTwin[L.prev(c)];
      if (c1 < 0 || !quad(c1) || !cut(L.prev(c1))) return false;
      set(kGridOppA[k][0], kGridOppA[k][1], L.cornerVert[L.prev(c1)]);
    } else {
      if (rule != rules::kRuleCorner) return false;
      if (!(rules::isInfinite(vs) || sharpCount >= 3)) return false;
    }
  }
  auto at = [&](int r, int col) -> dvec3& { return G[4 * r + col]; };
  const bool top = cut(c0), right = cut(c0 + 1), bottom = cut(c0 + 2), left = cut(c0 + 3);
  for (int r = 1; r <= 2; ++r) {
    if (left) at(r, 0) = 2.0 * at(r, 1) - at(r, 2);
    if (right) at(r, 3) = 2.0 * at(r, 2) - at(r, 1);
  }
  for (int col = 1; col <= 2; ++col) {
    if (top) at(0, col) = 2.0 * at(1, col) - at(2, col);
    if (bottom) at(3, col) = 2.0 * at(2, col) - at(1, col);
  }
  if (top) at(0, 0) = 2.0 * at(1, 0) - at(2, 0), at(0, 3) = 2.0 * at(1, 3) - at(2, 3);
  else {
    if (left) at(0, 0) = 2.0 * at(0, 1) - at(0, 2);
    if (right) at(0, 3) = 2.0 * at(0, 2) - at(0, 1);
  }
  if (bottom) at(3, 0) = 2.0 * at(2, 0) - at(1, 0), at(3, 3) = 2.0 * at(2, 3) - at(1, 3);
  else {
    if (left) at(3, 0) = 2.0 * at(3, 1) - at(3, 2);
    if (right) at(3, 3) = 2.0 * at(3, 2) - at(3, 1);
  }
  return true;
}

// Local derivatives: P, Pu, Pv, Puu, Puv, Pvv.
using Local = std::array<dvec3, 6>;

// The one-rings of the seed faces of S (the faces at their vertices; the seeds first, in their
// order, then the others ascending) as a level of their own with points: S.L restricted.
Stage extractRegion(const Stage& S, const std::vector<int32_t>& seeds, const Options&) {
  const Level& L = S.L;
  std::vector<int32_t> faces(seeds);
  const size_t ns = seeds.size();
  // each vertex's faces once (seeds sharing a vertex of many faces would repeat them, and so
  // would one face listing a vertex many times: `f 1 2 3 1 2 3 ...` of 30,000 corners pushed
  // 3e8 faces here, 1.2 GB, from a 60 KB file)
  std::vector<int32_t> verts;
  for (int32_t f : seeds) {
    const int32_t b = L.faceBegin(f), n = L.faceLength(f);
    for (int32_t c = b; c < b + n; ++c) verts.push_back(L.cornerVert[c]);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  for (int32_t v : verts)
    for (int32_t i = S.vcOffsets[v]; i < S.vcOffsets[v + 1]; ++i)
      faces.push_back(L.faceOf(S.vcCorners[i]));
  std::sort(faces.begin() + ns, faces.end());
  faces.erase(std::unique(faces.begin() + ns, faces.end()), faces.end());
  if (ns == 1) {
    faces.erase(std::remove(faces.begin() + 1, faces.end(), seeds[0]), faces.end());
  } else {
    std::vector<int32_t> sortedSeeds(seeds);
    std::sort(sortedSeeds.begin(), sortedSeeds.end());
    faces.erase(std::remove_if(faces.begin() + ns, faces.end(),
                               [&](int32_t g) {
                                 return std::binary_search(sortedSeeds.begin(), sortedSeeds.end(), g);
                               }),
                faces.end());
  }
  // The level's own topology and tags restricted to the region (a fresh base level of these
  // faces would lose the tags that Far keeps on refined children of non-manifold edges).
  std::vector<int32_t> vmap;
  Stage out;
  out.L = subdiv::restrictLevel(L, faces, vmap);
  out.pts.resize(3 * vmap.size());
  for (size_t i = 0; i < vmap.size(); ++i)
    for (int k = 0; k < 3; ++k) out.pts[3 * i + k] = S.pts[3 * static_cast<size_t>(vmap[i]) + k];
  return out;
}

// The one-ring of face f of S (faces at its vertices, f first) as a level of its own with points.
Stage extractRing(const Stage& S, int32_t f, const Options& options) {
  return extractRegion(S, std::vector<int32_t>{f}, options);
}

// The cage's level 0 with its points, indexed.
Stage baseStage(const Mesh& cage, const Options& options) {
  Stage base;
  base.L = subdiv::buildBaseLevel(cage, options);
  base.pts = cage.points();
  base.indexCorners();
  return base;
}

Stage refineStage(const Stage& S, const Options& options) {
  Stage out;
  out.L = subdiv::refineLevel(S.L, options, false, &out.pts, 3);
  subdiv::interpolate(S.L, out.L, options, S.pts.data(), out.pts.data(), 3);
  out.indexCorners();
  return out;
}

struct Affine {
  double m[2][2] = {{1, 0}, {0, 1}};
  void then(double a, double b, double c, double d) {  // new = [[a,b],[c,d]] * this
    const double r[2][2] = {{a * m[0][0] + b * m[1][0], a * m[0][1] + b * m[1][1]},
                            {c * m[0][0] + d * m[1][0], c * m[0][1] + d * m[1][1]}};
    std::copy(&r[0][0], &r[0][0] + 4, &m[0][0]);
  }
};

// The limit points of face f's first n corners (the deepest level's fallbacks blend them).
template <int N>
void cornerLimits(const Stage& S, int32_t f, Scheme scheme, dvec3 (&P)[N]) {
  std::vector<int32_t> edges, corners;
  VertexLimitMask mask;
  const int32_t b = S.L.faceBegin(f);
  for (int k = 0; k < N; ++k) {
    const int32_t V = S.L.cornerVert[b + k];
    limitMasks(S.L, scheme, V, edges, corners, mask);
    P[k] = limitPoint(mask, V, S.pts.data());
  }
}

// Bilinear blend of the corner limit points (the deepest level's fallback).
Local bilinearBlend(const dvec3 (&P)[4], double u, double v) {
  Local out{};
  const double w[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
  const double wu[4] = {-(1 - v), 1 - v, v, -v}, wv[4] = {-(1 - u), -u, u, 1 - u};
  const double wuv[4] = {1, -1, 1, -1};
  for (int k = 0; k < 4; ++k) {
    out[0] += w[k] * P[k];
    out[1] += wu[k] * P[k];
    out[2] += wv[k] * P[k];
    out[4] += wuv[k] * P[k];
  }
  return out;
}
Local bilinearLimit(const Stage& S, int32_t f, double u, double v, Scheme scheme) {
  dvec3 P[4]{};
  cornerLimits(S, f, scheme, P);
  return bilinearBlend(P, u, v);
}


// Loop: the regular patch of triangle f (its three corners smooth, valence 6, no sharp edge
// at them) is a quartic three-direction box spline over 12 points. In lattice coordinates
// (i along u, j along v; the triangle is (0,0), (1,0), (0,1)) the points are
//   0 (0,-1) 1 (1,-1) 2 (2,-1) | 3 (-1,0) 4 (0,0) 5 (1,0) 6 (2,0) | 7 (-1,1) 8 (0,1) 9 (1,1) |
//   10 (-1,2) 11 (0,2),
// and the basis is B = C M(u,v) / 12 with M the 15 monomials u^a v^b (a + b <= 4, by degree,
// then by falling a) and C the box spline's coefficient matrix (Stam 1998, bivariate form).
bool closedRingTriangle(const Stage& S, int32_t f, std::array<dvec3, 12>& G) {
  const Level& L = S.L;
  if (L.faceLength(f) != 3) return false;
  const int32_t c0 = L.faceBegin(f);
  thread_local std::vector<int32_t> edges;
  for (int k = 0; k < 3; ++k) {
    const int32_t V = L.cornerVert[c0 + k];
    if (L.vertCorner[V] < 0 || L.vertRule[V] != rules::kRuleSmooth || L.vertSharpness[V] > 0)
      return false;
    if (!S.vcOffsets.empty() && S.vcOffsets[V + 1] - S.vcOffsets[V] != 6) return false;  // (as above)
    edges.clear();
    subdiv::vertexEdges(L, V, edges);
    if (edges.size() != 6) return false;
    for (int32_t e : edges)
      if (L.edgeSharpness[e] > 0) return false;
  }
  for (int k = 0; k < 3; ++k) {  // closed rings: every twin exists
    int32_t c = L.vertCorner[L.cornerVert[c0 + k]], start = c, count = 0;
    do {
      const int32_t t = L.cornerTwin[L.prev(c)];
      if (t < 0 || L.faceLength(L.faceOf(t)) != 3) return false;
      c = t;
    } while (c != start && ++count < 7);
    if (count != 5) return false;
  }
  auto opposite = [&](int32_t c) {  // the vertex across the edge of corner c
    const int32_t t = L.cornerTwin[c];
    return t < 0 ? -1 : L.cornerVert[L.prev(t)];
  };
  const int32_t c1 = c0 + 1, c2 = c0 + 2;
  const int32_t t0 = L.cornerTwin[c0], t1 = L.cornerTwin[c1], t2 = L.cornerTwin[c2];
  const int32_t ids[12] = {opposite(L.next(t0)), opposite(c0),          opposite(L.prev(t0)),
                           opposite(L.prev(t2)), L.cornerVert[c0],      L.cornerVert[c1],
                           opposite(L.next(t1)), opposite(c2),          L.cornerVert[c2],
                           opposite(c1),         opposite(L.next(t2)),  opposite(L.prev(t1))};
  for (int i = 0; i < 12; ++i) {
    if (ids[i] < 0) return false;
    G[i] = S.point(ids[i]);
  }
  return true;
}

// Loop at a smooth boundary: triangle f whose corners are each regular, interior (as above) or
// on the boundary with three triangles and no sharp edge but its two boundary edges (the
// crease rule, no corner sharpness). The lattice above, walked around each corner by
// reflecting each triangle's apex through the edge it crosses (apex' = a + b - apex, in
// lattice and in space alike); a boundary edge's missing triangle gets its phantom apex by the
// same reflection, P = A + B - C. Applied to the phantom lattice, the interior rules give the
// boundary ones (boundary vertex 3/4, 1/8, 1/8; boundary edge 1/2, 1/2), so the box spline
// over it is the limit there (as Far's boundary box-spline patches). Without it a point on a
// boundary edge stays beside the boundary at every level and walked maxDepth levels
// (about 1 ms a point, derivatives 1e-7 off).
bool boundaryTriangle(const Stage& S, int32_t f, std::array<dvec3, 12>& G) {
  const Level& L = S.L;
  if (L.faceLength(f) != 3) return false;
  const int32_t c0 = L.faceBegin(f);
  if (L.cornerTwin[c0] >= 0 && L.cornerTwin[c0 + 1] >= 0 && L.cornerTwin[c0 + 2] >= 0 &&
      std::all_of(&L.cornerVert[c0], &L.cornerVert[c0] + 3,
                  [&](int32_t V) { return L.vertRule[V] == rules::kRuleSmooth; }))
    return false;  // no boundary at f's corners (closedRingTriangle's case)
  // lattice (i, j) in [-1, 2]^2 -> slot, -1 outside the 12
  static const int kSlot[4][4] = {{-1, 3, 7, 10}, {0, 4, 8, 11}, {1, 5, 9, -1}, {2, 6, -1, -1}};
  std::array<bool, 12> set{};
  bool consistent = true;
  std::array<int32_t, 12> id;
  auto place = [&](int i, int j, int32_t vertex, const dvec3& p) {
    if (i < -1 || i > 2 || j < -1 || j > 2 || kSlot[i + 1][j + 1] < 0) return;
    const int k = kSlot[i + 1][j + 1];
    if (set[k]) {
      consistent = consistent && id[k] == vertex &&
                   (vertex >= 0 || G[k] == p);
      return;
    }
    set[k] = true, id[k] = vertex, G[k] = p;
  };
  static const int kCorner[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  auto sharpEdge = [&](int32_t corner) {  // the edge of corner c (from its vertex on)
    return L.edgeSharpness[L.plainEdges ? L.cornerEdge[corner] : L.cornerEdge[corner] >> 1] > 0;
  };
  for (int k = 0; k < 3 && consistent; ++k) {
    const int32_t c = c0 + k, V = L.cornerVert[c];
    const uint8_t rule = L.vertRule[V];
    if (L.vertSharpness[V] > 0 || (rule != rules::kRuleSmooth && rule != rules::kRuleCrease))
      return false;
    // V's fan from f, walked below, holds every edge at V that is not sharp: V's rule then
    // takes only this fan (smooth) or its two sharp end edges (crease), even at a non-manifold
    // vertex on an edge of many faces, whose other fans are linked to f through V alone
    // the triangle at V: its corner, and the lattice places and vertices of V, next, prev
    struct At { int i, j; int32_t v; };
    const At pv{kCorner[k][0], kCorner[k][1], V};
    const At pn0{kCorner[(k + 1) % 3][0], kCorner[(k + 1) % 3][1], L.cornerVert[L.next(c)]};
    const At pp0{kCorner[(k + 2) % 3][0], kCorner[(k + 2) % 3][1], L.cornerVert[L.prev(c)]};
    place(pn0.i, pn0.j, pn0.v, S.point(pn0.v));
    place(pp0.i, pp0.j, pp0.v, S.point(pp0.v));
    int faces = 1;
    bool closed = false;
    for (int dir = 0; dir < 2 && !closed; ++dir) {  // forward (across V -> next), then back
      int32_t cur = c;
      At pn = pn0, pp = pp0;
      for (int step = 0; step < 6; ++step) {
        const At& across = dir == 0 ? pn : pp;  // the edge crossed: V and this
        const At& apex = dir == 0 ? pp : pn;    // reflected through it
        const int i = pv.i + across.i - apex.i, j = pv.j + across.j - apex.j;
        const int32_t crossed = dir == 0 ? cur : L.prev(cur);
        const int32_t t = L.cornerTwin[crossed];
        if (t < 0) {  // the boundary (or an edge of more faces): a phantom apex
          place(i, j, -1, S.point(V) + S.point(across.v) - S.point(apex.v));
          break;
        }
        if (sharpEdge(crossed) || L.faceLength(L.faceOf(t)) != 3) return false;
        const At a{i, j, L.cornerVert[L.prev(t)]};
        place(a.i, a.j, a.v, S.point(a.v));
        if (dir == 0) cur = L.next(t), pp = pn, pn = a;
        else cur = t, pn = pp, pp = a;
        if (cur == c) {
          closed = true;
          break;
        }
        ++faces;
      }
    }
    if (closed ? rule != rules::kRuleSmooth || faces != 6 : rule != rules::kRuleCrease || faces != 3)
      return false;
  }
  return consistent && std::all_of(set.begin(), set.end(), [](bool b) { return b; });
}

// Loop's regular patches: interior, or at a smooth boundary.
bool regularTriangle(const Stage& S, int32_t f, std::array<dvec3, 12>& G) {
  return closedRingTriangle(S, f, G) || boundaryTriangle(S, f, G);
}

constexpr int kMonoA[15] = {0, 1, 0, 2, 1, 0, 3, 2, 1, 0, 4, 3, 2, 1, 0};
constexpr double kBoxSpline[12][15] = {
    {1, -2, -4, 0, 6, 6, 2, 0, -6, -4, -1, -2, 0, 2, 1},
    {1, 2, -2, 0, -6, 0, -4, 0, 6, 2, 2, 4, 0, -2, -1},
    {0, 0, 0, 0, 0, 0, 2, 0, 0, 0, -1, -2, 0, 0, 0},
    {1, -4, -2, 6, 6, 0, -4, -6, 0, 2, 1, 2, 0, -2, -1},
    {6, 0, 0, -12, -12, -12, 8, 12, 12, 8, -1, -2, 0, -2, -1},
    {1, 4, 2, 6, 6, 0, -4, -6, -12, -4, -1, -2, 0, 4, 2},
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 0, 0, 0},
    {1, -2, 2, 0, -6, 0, 2, 6, 0, -4, -1, -2, 0, 4, 2},
    {1, 2, 4, 0, 6, 6, -4, -12, -6, -4, 2, 4, 0, -2, -1},
    {0, 0, 0, 0, 0, 0, 2, 6, 6, 2, -1, -2, 0, -2, -1},
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, -2, -1},
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 1}};
constexpr int kMonoDegree[15] = {0, 1, 1, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4};

Local evalBoxSpline(const std::array<dvec3, 12>& G, double u, double v) {
  // d^(p+q) / du^p dv^q of u^a v^b, for the six (p, q) of Local.
  static const int pq[6][2] = {{0, 0}, {1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}};
  auto power = [](double x, int k) {
    double r = 1;
    for (int i = 0; i < k; ++i) r *= x;
    return r;
  };
  double M[6][15];
  for (int m = 0; m < 15; ++m) {
    const int a = kMonoA[m], b = kMonoDegree[m] - a;
    for (int d = 0; d < 6; ++d) {
      const int p = pq[d][0], q = pq[d][1];
      if (p > a || q > b) {
        M[d][m] = 0;
        continue;
      }
      double c = 1;
      for (int i = 0; i < p; ++i) c *= a - i;
      for (int i = 0; i < q; ++i) c *= b - i;
      M[d][m] = c * power(u, a - p) * power(v, b - q);
    }
  }
  Local out{};
  for (int i = 0; i < 12; ++i)
    for (int d = 0; d < 6; ++d) {
      double w = 0;
      for (int m = 0; m < 15; ++m) w += kBoxSpline[i][m] * M[d][m];
      w *= 1.0 / 12.0;
      out[d] += w * G[i];
    }
  return out;
}

// Linear blend of a triangle's corner limit points (the deepest level's fallback, Loop).
Local linearBlend(const dvec3 (&P)[3], double u, double v) {
  Local out{};
  out[0] = (1 - u - v) * P[0] + u * P[1] + v * P[2];
  out[1] = P[1] - P[0];
  out[2] = P[2] - P[0];
  return out;
}
Local linearLimit(const Stage& S, int32_t f, double u, double v, Scheme scheme) {
  dvec3 P[3]{};
  cornerLimits(S, f, scheme, P);
  return linearBlend(P, u, v);
}


// Fast evaluation of a regular patch at many points: the rows of the grid contracted with the
// u basis first (4 points per row), then with the v basis. D: the derivative order asked for.
template <int D>
inline void gridPoint(const std::array<dvec3, 16>& G, double u, double v, Local& out) {
  const double su = 1 - u, u2 = u * u, u3 = u2 * u;
  const double sv = 1 - v, v2 = v * v, v3 = v2 * v;
  const double bu[4] = {su * su * su / 6, (3 * u3 - 6 * u2 + 4) / 6,
                        (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, u3 / 6};
  const double bv[4] = {sv * sv * sv / 6, (3 * v3 - 6 * v2 + 4) / 6,
                        (-3 * v3 + 3 * v2 + 3 * v + 1) / 6, v3 / 6};
  dvec3 R[4], Ru[4], Ruu[4];  // (each written before it is read)
  double du[4], ddu[4];
  if (D >= 1) du[0] = -su * su / 2, du[1] = (3 * u2 - 4 * u) / 2, du[2] = (-3 * u2 + 2 * u + 1) / 2,
              du[3] = u2 / 2;
  if (D >= 2) ddu[0] = su, ddu[1] = 3 * u - 2, ddu[2] = -3 * u + 1, ddu[3] = u;
  auto comb = [](const double w[4], const dvec3* X) -> dvec3 {
    return w[0] * X[0] + w[1] * X[1] + w[2] * X[2] + w[3] * X[3];
  };
  for (int r = 0; r < 4; ++r) {
    const dvec3* g = &G[4 * r];
    R[r] = comb(bu, g);
    if (D >= 1) Ru[r] = comb(du, g);
    if (D >= 2) Ruu[r] = comb(ddu, g);
  }
  out[0] = comb(bv, R);
  if (D >= 1) {
    const double dv[4] = {-sv * sv / 2, (3 * v2 - 4 * v) / 2, (-3 * v2 + 2 * v + 1) / 2, v2 / 2};
    out[1] = comb(bv, Ru);
    out[2] = comb(dv, R);
    if (D >= 2) {
      const double ddv[4] = {sv, 3 * v - 2, -3 * v + 1, v};
      out[3] = comb(bv, Ruu);
      out[4] = comb(dv, Ru);
      out[5] = comb(ddv, R);
    }
  }
}

inline void gridPoint(int D, const std::array<dvec3, 16>& G, double u, double v, Local& out) {
  if (D == 0) gridPoint<0>(G, u, v, out);
  else if (D == 1) gridPoint<1>(G, u, v, out);
  else gridPoint<2>(G, u, v, out);
}

// A point on its way down a face's refinement: output index and local coordinates.
struct Item {
  size_t i;
  double u, v;
};

// The corner of its (sub-)face a point is exactly at (a triangle's for Loop), or -1.
int cornerAt(bool loop, const Item& it) {
  if (it.u == 0 && it.v == 0) return 0;
  if (it.u == 1 && it.v == 0) return 1;
  if (loop) return it.u == 0 && it.v == 1 ? 2 : -1;
  if (it.u == 1 && it.v == 1) return 2;
  return it.u == 0 && it.v == 1 ? 3 : -1;
}

// Evaluates a face's points, each sub-patch (regular control grid or refined one-ring) built once
// for all the points in it. The path of each point (sub-face choices, affine map, depth of the
// fallback) is the one of the single-point walk, so each result is the same.
// The regions refineShared refines at the vertices of high valence, kept for the evaluate()
// calls on one EvaluationBase (closest points: Newton's every step is a call, and beside a
// vertex of thousands of faces each call refined the vertex's whole region at every level,
// whatever its number of points: 300 queries off an open fan of 6,000 quads took 9 s CPU).
// Level d holds the region of every face of level d near such a vertex (so of any call's
// faces there), refined once; only for cages with few such vertices (a soup has thousands,
// whose regions together are most of the cage at every level), down to kDepths levels.
struct SharedLevels {
  struct Depth {
    std::vector<int32_t> seeds;  // sorted
    Stage region, child;
  };
  // (Newton's runs start 1e-6 off a corner, 20 levels down, but few points go that deep: there
  // a region kept for every face near the vertex cost more than each call's own, 3.8 to 4.5 s
  // for the open fan's 300 queries with 30 levels kept, 2.2 to 3.5 s with 12, on a loaded
  // machine; in all at most kFaces faces are kept, about 100 bytes each)
  static constexpr int kDepths = 12, kVertices = 8;
  static constexpr int64_t kFaces = 2000000;
  int64_t faces = 0;
  bool enabled = false;
  std::mutex mutex;
  std::vector<std::unique_ptr<Depth>> depths;
};

struct FaceEvaluator {
  const Options& options;
  bool loop;
  int derivatives, maxDepth;
  Evaluation& out;
  SharedLevels* cache = nullptr;  // (refineShared's regions, when kept)

  void put(size_t i, const Local& loc, const Affine& A) const {
    auto put3 = [&](Buffer& dst, const dvec3& p) {
      dst[3 * i] = p.x, dst[3 * i + 1] = p.y, dst[3 * i + 2] = p.z;
    };
    const double (*m)[2] = A.m;
    put3(out.positions, loc[0]);
    if (derivatives >= 1) {
      put3(out.du, m[0][0] * loc[1] + m[1][0] * loc[2]);
      put3(out.dv, m[0][1] * loc[1] + m[1][1] * loc[2]);
    }
    if (derivatives >= 2) {
      auto second = [&](int a, int b) {
        const dvec3* H[2][2] = {{&loc[3], &loc[4]}, {&loc[4], &loc[5]}};
        dvec3 r(0.0);
        for (int j = 0; j < 2; ++j)
          for (int k2 = 0; k2 < 2; ++k2) r += (m[j][a] * m[k2][b]) * *H[j][k2];
        return r;
      };
      put3(out.duu, second(0, 0));
      put3(out.duv, second(0, 1));
      put3(out.dvv, second(1, 1));
    }
  }
  // Regular base face (identity map): the results written directly.
  void putIdentity(size_t i, const Local& loc) const {
    auto put3 = [&](Buffer& dst, const dvec3& p) {
      dst[3 * i] = p.x, dst[3 * i + 1] = p.y, dst[3 * i + 2] = p.z;
    };
    put3(out.positions, loc[0]);
    if (derivatives >= 1) put3(out.du, loc[1]), put3(out.dv, loc[2]);
    if (derivatives >= 2) put3(out.duu, loc[3]), put3(out.duv, loc[4]), put3(out.dvv, loc[5]);
  }

  // Points `items` in face f of S (not regular there), at refinement depth `depth`.
  // Region stages: levels[d] is the region refined d times (levels.size() - 1 times at most);
  // while depth + 1 < levels.size() the child is taken from there instead of a one-ring.
  const std::vector<Stage>* levels = nullptr;

  void refine(const Stage& S, int32_t f, int size0, int depth, std::vector<Item>& items,
              const Affine& A) const {
    if (depth >= maxDepth && S.L.faceLength(f) == (loop ? 3 : 4)) {
      for (const Item& it : items)
        put(it.i, loop ? linearLimit(S, f, it.u, it.v, options.scheme)
                       : bilinearLimit(S, f, it.u, it.v, options.scheme),
            A);
      return;
    }
    if (depth >= 1) {
      VertexLimits limits{S, options.scheme};
      resolveAtVertices(S, f, items, A, limits);
      if (items.empty()) return;
      if (!loop && fanCorner(S, f) >= 0) {  // (a smooth extraordinary vertex: walkFans)
        std::vector<Work> one{{f, size0, std::move(items), A}};
        walkFans(S, depth, one);
        if (one.empty()) return;
        items = std::move(one[0].items);
      }
    }
    const bool inRegion = levels && static_cast<size_t>(depth) + 1 < levels->size() &&
                          &S == &(*levels)[depth];
    Stage local;
    if (!inRegion) local = refineStage(extractRing(S, f, options), options);
    const Stage& child = inRegion ? (*levels)[depth + 1] : local;
    // The children of face f are the child faces at its corners (Loop: 4f + k).
    const int32_t firstChild = !inRegion ? 0 : loop ? 4 * f : S.L.faceBegin(f);
    std::vector<std::vector<Item>> parts;
    std::vector<Affine> maps;
    const int nk = split(size0, depth, items, A, parts, maps);
    for (int k = 0; k < nk; ++k) {
      if (parts[k].empty()) continue;
      const int32_t ck = firstChild + k;
      if (!evaluateRegular(child, ck, parts[k], maps[k], depth + 1))
        refine(child, ck, size0, depth + 1, parts[k], maps[k]);
      std::vector<Item>().swap(parts[k]);
    }
  }

  // The points of a face at `depth` sorted into its children (their coordinates and maps);
  // returns the number of children. Empties items.
  int split(int size0, int depth, std::vector<Item>& items, const Affine& A,
            std::vector<std::vector<Item>>& parts, std::vector<Affine>& maps) const {
    const int nk = loop ? 4 : (depth == 0 && size0 != 4 ? size0 : 4);
    parts.assign(nk, {});
    maps.assign(nk, A);
    std::vector<uint8_t> mapped(nk, 0);
    for (const Item& it : items) {
      double u = it.u, v = it.v;
      int k;
      double a = 2, d = 2;
      if (loop) {
        if (u >= 0.5) k = 1, u = 2 * u - 1, v = 2 * v;
        else if (v >= 0.5) k = 2, u = 2 * u, v = 2 * v - 1;
        else if (u + v <= 0.5) k = 0, u = 2 * u, v = 2 * v;
        else k = 3, u = 1 - 2 * u, v = 1 - 2 * v, a = -2, d = -2;
      } else if (depth == 0 && size0 != 4) {
        const int g = subfaceGrid(size0);
        const int col = std::min(static_cast<int>(std::floor(u)), g - 1);
        const int row = static_cast<int>(std::floor(v));
        k = row * g + col;
        u = 2 * (u - col), v = 2 * (v - row);
      } else {
        const bool hu = u > 0.5, hv = v > 0.5;
        k = hu ? (hv ? 2 : 1) : (hv ? 3 : 0);
        u = 2 * u - (hu ? 1 : 0), v = 2 * v - (hv ? 1 : 0);
      }
      if (!mapped[k]) maps[k].then(a, 0, 0, d), mapped[k] = 1;
      parts[k].push_back({it.i, u, v});
    }
    std::vector<Item>().swap(items);
    return nk;
  }

  // The points of face f of S (at `depth`) when its patch there is regular (then true, items
  // consumed), else false (items as they were).
  // A patch regular only by a crowded corner (regularGrid's anyValence) is one the walk used not
  // to see: it refined on there, one-ring by one-ring, down to the deepest level. Its points
  // first take the walk's next step (resolveAtVertices: those exactly at a corner whose limit
  // mask is exact are that limit, the sub-face's chords as tangents); the others are evaluated
  // on the patch, the polynomial the walk reached on ever smaller sub-faces. Where the walk
  // ended in the deepest level's blend instead (within 2^-maxDepth of such a vertex, or exactly
  // at a non-manifold crease vertex), the patch's value is the exact one (nearer Bfr's: see
  // tests/limit_identity.py). The base level (pass 1) keeps the strict rules: its points at
  // such a corner reach it at depth 1 through resolveAtVertices, as before.
  bool evaluateRegular(const Stage& S, int32_t f, std::vector<Item>& items, const Affine& A,
                       int depth) const {
    std::array<dvec3, 16> G{};
    std::array<dvec3, 12> T{};
    bool crowdedCorner = false;
    const bool relax = !loop && depth >= 1 && depth < maxDepth;
    if (!(loop ? regularTriangle(S, f, T) : regularGrid(S, f, G, relax, &crowdedCorner)))
      return false;
    if (crowdedCorner) {
      VertexLimits limits{S, options.scheme};
      resolveAtVertices(S, f, items, A, limits);
    }
    Local loc{};
    for (const Item& it : items) {
      if (loop) loc = evalBoxSpline(T, it.u, it.v);
      else gridPoint(derivatives, G, it.u, it.v, loc);
      put(it.i, loc, A);
    }
    return true;
  }

  // A face's points on their way down (refineShared).
  struct Work {
    int32_t f;
    int size0;
    std::vector<Item> items;
    Affine A;
  };

  // Faces whose one-ring holds a vertex of more than kHighValence faces: refining each one's
  // one-ring alone would cost the valence per face and per level (the ring, and restrictLevel
  // walking that vertex even where it is on the ring's border), so all such faces go down
  // together, one region (the union of their one-rings: the same points as each face's own
  // ring, as for `levels`) refined per level; a sub-face whose ring no longer reaches such a
  // vertex continues alone (refine). Cost per level: the region, linear in the faces there.
  static constexpr int32_t kHighValence = 32;
  static bool nearHighValence(const Stage& S, int32_t f) {
    const Level& L = S.L;
    auto count = [&](int32_t v) { return S.vcOffsets[v + 1] - S.vcOffsets[v]; };
    // A face of more than kHighValence corners is one too: its centre is such a vertex one
    // level down. Asking it first also bounds this test (a 16,000-gon cost 2.6e8 steps here).
    const int32_t b = L.faceBegin(f), n = L.faceLength(f);
    if (n > kHighValence) return true;
    for (int32_t c = b; c < b + n; ++c) {
      const int32_t v = L.cornerVert[c];
      if (count(v) > kHighValence) return true;
      for (int32_t i = S.vcOffsets[v]; i < S.vcOffsets[v + 1]; ++i) {
        const int32_t g = L.faceOf(S.vcCorners[i]), gb = L.faceBegin(g), gn = L.faceLength(g);
        if (gn > kHighValence) return true;
        for (int32_t d = gb; d < gb + gn; ++d)
          if (count(L.cornerVert[d]) > kHighValence) return true;
      }
    }
    return false;
  }

  // The faces in the one-rings of the works' faces (as many times as they are in them): what
  // refining each one's ring alone refines.
  static int64_t ringFaces(const Stage& S, const std::vector<Work>& works) {
    int64_t sum = 0;
    for (const Work& w : works)
      for (int32_t c = S.L.faceBegin(w.f); c < S.L.faceBegin(w.f) + S.L.faceLength(w.f); ++c)
        sum += S.vcOffsets[S.L.cornerVert[c] + 1] - S.vcOffsets[S.L.cornerVert[c]];
    return sum;
  }

  // The limit at vertex V of S, computed once per level (a high-valence mask costs the valence):
  // its point; whether it is exact and the walk would descend to maxDepth there; and the unit
  // normal of its tangent plane when the limit has one there.
  struct VertexLimit {
    dvec3 P{0.0}, N{0.0};
    bool shortcut = false, plane = false;
  };
  struct VertexLimits {
    const Stage& S;
    Scheme scheme;
    std::unordered_map<int32_t, VertexLimit> held{};
    std::vector<int32_t> edges{}, corners{};
    VertexLimitMask mask{};
    const VertexLimit& operator()(int32_t V) {
      auto found = held.find(V);
      if (found != held.end()) return found->second;
      limitMasks(S.L, scheme, V, edges, corners, mask);
      double p[3], t1[3], t2[3];
      applyMask(mask, V, S.pts.data(), p, t1, t2);
      VertexLimit r;
      r.P = {p[0], p[1], p[2]};
      const Level& L = S.L;
      const bool loop = scheme == Scheme::Loop;
      const float vs = L.vertSharpness[V];
      int sharp = 0, semi = !(vs == 0 || rules::isInfinite(vs)), first = -1, last = -1;
      const int ne = static_cast<int>(edges.size()), nf = static_cast<int>(corners.size());
      for (int i = 0; i < ne; ++i) {
        const float es = L.edgeSharpness[edges[i]];
        if (es > 0) sharp += 1, last = i, first = first < 0 ? i : first;
        semi += es > 0 && !rules::isInfinite(es);
      }
      const uint8_t rule = L.vertRule[V];
      // Sdc's mask is the exact limit unless a semi-sharp value is still to decay, or at a dart
      // and a smooth valence-2 vertex (tests/python/test_limit.py: Far's Limit is inexact there)
      const bool exact = semi == 0 && rule != rules::kRuleDart &&
                         !(rule == rules::kRuleSmooth && ne == 2) && ne > 0;
      // Where regularGrid / regularTriangle accept the sub-faces at V, the walk ends early
      const bool regular =
          loop ? (rule == rules::kRuleSmooth && nf == 6 && ne == 6) ||
                     (rule == rules::kRuleCrease && nf == 3 && ne == 4 && last - first == 3)
               : (rule == rules::kRuleSmooth && nf == 4 && ne == 4) ||
                     (rule == rules::kRuleCrease && nf == 2 && ne == 3) ||
                     (rule == rules::kRuleCrease && nf == 4 && ne == 4 && last - first == 2) ||
                     (rule == rules::kRuleCorner && nf == 1 && ne == 2);
      r.shortcut = exact && !regular;
      // One tangent plane holds every face there: a smooth interior vertex, or a crease whose
      // two sharp edges are the first and last (a boundary vertex: its faces on one side).
      const bool oneSide = (rule == rules::kRuleSmooth && nf == ne) ||
                           (rule == rules::kRuleCrease && nf == ne - 1 && sharp == 2 &&
                            first == 0 && last == ne - 1);
      const dvec3 n = glm::cross(dvec3(t1[0], t1[1], t1[2]), dvec3(t2[0], t2[1], t2[2]));
      const double len = glm::length(n);
      if (r.shortcut && oneSide && len > 0 && std::isfinite(len)) {
        r.plane = true;
        r.N = n / len;
      }
      return held.emplace(V, r).first->second;
    }
  };

  // Points exactly at a corner of sub-face f (depth >= 1) that is an extraordinary vertex with
  // an exact limit mask: the limit point there, instead of walking down maxDepth levels to the
  // same point (each level refining the vertex's ring: the whole ring at a high valence). The
  // tangents are the sub-face's chords to its other corners' limits (as the deepest level's
  // blend has them) projected onto the limit's tangent plane where it has one, so du x dv is
  // the limit normal. The other points stay in items.
  void resolveAtVertices(const Stage& S, int32_t f, std::vector<Item>& items, const Affine& A,
                         VertexLimits& limits) const {
    const Level& L = S.L;
    const int n = loop ? 3 : 4;
    if (L.faceLength(f) != n) return;
    const int32_t b = L.faceBegin(f);
    size_t kept = 0;
    for (size_t q = 0; q < items.size(); ++q) {
      const Item it = items[q];
      const int k = cornerAt(loop, it);
      const VertexLimit* at = k < 0 ? nullptr : &limits(L.cornerVert[b + k]);
      if (!at || !at->shortcut) {
        items[kept++] = it;
        continue;
      }
      dvec3 P[4]{};
      for (int j = 0; j < n; ++j) P[j] = j == k ? at->P : limits(L.cornerVert[b + j]).P;
      const dvec3 P3[3] = {P[0], P[1], P[2]};
      Local loc = loop ? linearBlend(P3, it.u, it.v) : bilinearBlend(P, it.u, it.v);
      if (at->plane)
        for (int d = 1; d <= 2; ++d) {
          const dvec3& N = at->N;
          loc[d] -= glm::dot(loc[d], N) * N;
        }
      put(it.i, loc, A);
    }
    items.resize(kept);
  }

  // Catmull-Clark: the points exactly at a corner of quad sub-face f whose vertex is smooth with
  // four quads around it, from the 3 x 3 block there (smoothCornerBlock). One level down they
  // are at a corner of a regular patch, but when f's other corners are at vertices of high
  // valence that level is the whole shared region's child (one triangle listed 120,000 times:
  // 5.8 million faces refined for the last 360,000 points, 1.5 GB).
  void resolveAtSmoothCorners(const Stage& S, int32_t f, std::vector<Item>& items,
                              const Affine& A) const {
    if (S.L.faceLength(f) != 4) return;
    std::array<dvec3, 16> G;
    int have = -1;  // the corner G holds
    Local loc{};
    size_t kept = 0;
    for (size_t q = 0; q < items.size(); ++q) {
      const Item it = items[q];
      const int k = cornerAt(false, it);
      if (k < 0 || (k != have && !smoothCornerBlock(S, f, k, G))) {
        items[kept++] = it;
        continue;
      }
      have = k;
      gridPoint(derivatives, G, it.u, it.v, loc);
      put(it.i, loc, A);
    }
    items.resize(kept);
  }

  // Loop: the points of sub-face f (depth >= 1) exactly at its corner 0, V, when V is a
  // regular vertex (smooth, six triangles around it, no sharp edge). The walk would evaluate
  // them one level down, on child 0: a regular patch (its other corners are midpoints of V's
  // smooth edges), whose value and derivatives at V depend on V's ring alone. Here that box
  // spline at V from V's ring at this level: the same limit (rounding aside, ~1e-15), without
  // refining a one-ring for them (60,000 of them in a Loop fan of 20,000: 2.3 of its 4 s).
  // (Below the first level a point at a vertex is at corner 0 of its sub-face, as split
  // sends it; corners 1 and 2 only at a base face's corners, left to the walk.)
  void resolveAtRegularCorner(const Stage& S, int32_t f, std::vector<Item>& items,
                              const Affine& A) const {
    const Level& L = S.L;
    if (L.faceLength(f) != 3) return;
    bool any = false;
    for (const Item& it : items) any = any || (it.u == 0 && it.v == 0);
    if (!any) return;
    const int32_t c = L.faceBegin(f), V = L.cornerVert[c];
    if (L.vertCorner[V] < 0 || L.vertRule[V] != rules::kRuleSmooth || L.vertSharpness[V] > 0)
      return;
    if (S.vcOffsets[V + 1] - S.vcOffsets[V] != 6) return;
    thread_local std::vector<int32_t> edges;
    edges.clear();
    subdiv::vertexEdges(L, V, edges);
    if (edges.size() != 6) return;
    for (int32_t e : edges)
      if (L.edgeSharpness[e] > 0) return;
    // V's neighbours from f's corner 1 on, in the face's orientation, at their slots of
    // regularTriangle's lattice with f = (0,0), (1,0), (0,1); the other slots have zero weight
    // at V (the box spline's support: V's ring).
    static const int kRing[6] = {5, 8, 7, 3, 0, 1};
    std::array<dvec3, 12> G;
    G.fill(S.point(V));
    int32_t cj = c;
    for (int j = 0; j < 6; ++j) {
      if ((j > 0 && cj == c) || L.faceLength(L.faceOf(cj)) != 3) return;
      G[kRing[j]] = S.point(L.cornerVert[L.next(cj)]);
      cj = L.cornerTwin[L.prev(cj)];
      if (cj < 0) return;
    }
    if (cj != c) return;
    const Local loc = evalBoxSpline(G, 0, 0);
    size_t kept = 0;
    for (size_t q = 0; q < items.size(); ++q) {
      const Item it = items[q];
      if (it.u == 0 && it.v == 0) put(it.i, loc, A);
      else items[kept++] = it;
    }
    items.resize(kept);
  }

  // The faces of `alone` (no longer near a high-valence vertex) of the shared level S, each
  // refined on its own, from its one-ring taken from S (restrictLevel's cost is the ring's:
  // it once walked the level's sharp-edge and sharp-vertex lists per ring, quadratic in a
  // 20,000-face Loop fan, which then went in chunks of one region each).
  void refineAlone(const Stage& S, int depth, std::vector<Work>& alone) const {
    if (loop && depth >= 1 && depth < maxDepth) {
      for (Work& w : alone) resolveAtRegularCorner(S, w.f, w.items, w.A);
      alone.erase(std::remove_if(alone.begin(), alone.end(),
                                 [](const Work& w) { return w.items.empty(); }),
                  alone.end());
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, alone.size(), 1), [&](const auto& r) {
      for (size_t q = r.begin(); q < r.end(); ++q) {
        core::pollInterrupt();
        refine(S, alone[q].f, alone[q].size0, depth, alone[q].items, alone[q].A);
      }
    });
  }

  // ---- Faces at a smooth extraordinary vertex (Catmull-Clark): the fan walk ----
  // At a smooth interior vertex V of valence n (no sharpness on V, its edges or the other
  // corners of its faces), the one-ring of a face f = (V, E_j, D_j, E_j+1) around V is V's ring
  // (V, its n edge neighbours E and the n far corners D of its faces) and seven points beyond f
  // (Stam 1998's 2n + 8 points). One level down, f's sub-face at V has the same shape: V's ring
  // refines in closed form (the smooth rules) and the rest of f's 4 x 4 grid by the regular
  // stencils, so a level costs O(n) for the ring and O(1) per face, where refining the ring's
  // region costs about 1.5 us per face and level (a point 1e-7 from the centre of a
  // 40,000-gon - a degenerate normal's second look - walked 24 such levels: 2 s). The points
  // take the path of the general walk (sub-face choices, maps, the deepest level's blend), in
  // a frame turned so that V is at (0, 0): the same values within rounding.
  struct FanFace {
    int32_t j;                // f is the ring's face j
    std::array<dvec3, 16> g;  // f's grid, g[4 Y + X] (X along u, from V at (1, 1))
    std::vector<Item> items;  // (u, v) in the turned frame
    Affine A;
  };
  // An open fan: V on the boundary (the crease rule on its two boundary edges, V - E[0] and
  // V - E[n]; its n faces in one fan, n + 1 edge neighbours). Its faces 0 and n - 1 stay on
  // the general walk (their grids reach beyond the boundary); the others' grids are all in the
  // fan. (An open fan of 30,000 quads refined its ring's region per level and per Newton step.)
  struct Fan {
    int32_t n = 0;
    bool open = false;
    dvec3 V{0.0};
    std::vector<dvec3> E, D;  // E[j], D[j]: face j is (V, E[j], D[j], E[j+1]) (j + 1 mod n if closed)
    std::vector<int32_t> corners;  // the corner at V of face j
  };

  // V's ring when V is a smooth interior vertex, or a boundary one of the crease rule (open),
  // whose faces are n distinct quads in one fan.
  static bool buildFan(const Stage& S, int32_t c0, Fan& fan) {
    const Level& L = S.L;
    const int32_t V = L.cornerVert[c0];
    const int32_t n = S.vcOffsets[V + 1] - S.vcOffsets[V];
    fan.open = L.vertRule[V] == rules::kRuleCrease;
    if ((L.vertRule[V] != rules::kRuleSmooth && !fan.open) || L.vertSharpness[V] != 0) return false;
    if (fan.open) {  // from the fan's first face (the one whose edge V - E[0] has no twin)
      for (int32_t j = 0; L.cornerTwin[c0] >= 0; ++j) {
        if (j == n) return false;
        c0 = L.next(L.cornerTwin[c0]);
      }
    }
    fan.n = n, fan.V = S.point(V);
    fan.E.resize(fan.open ? n + 1 : n), fan.D.resize(n), fan.corners.resize(n);
    int32_t c = c0;
    for (int32_t j = 0; j < n; ++j) {
      if (c < 0 || (j > 0 && c == c0) || L.faceLength(L.faceOf(c)) != 4) return false;
      fan.corners[j] = c;
      fan.E[j] = S.point(L.cornerVert[L.next(c)]);
      fan.D[j] = S.point(L.cornerVert[L.next(L.next(c))]);
      if (fan.open && j == n - 1) {
        fan.E[n] = S.point(L.cornerVert[L.prev(c)]);
        if (L.cornerTwin[L.prev(c)] >= 0) return false;
        c = c0;
      } else {
        c = L.cornerTwin[L.prev(c)];
      }
    }
    if (c != c0) return false;
    std::vector<int32_t> faces(n);
    for (int32_t j = 0; j < n; ++j) faces[j] = L.faceOf(fan.corners[j]);
    std::sort(faces.begin(), faces.end());
    return std::adjacent_find(faces.begin(), faces.end()) == faces.end();
  }

  // The points of f's grid beyond V's ring (the corners after V must be smooth, of valence 4),
  // as regularGrid walks them; false when a corner is not. c: f's corner at V.
  static bool fanGrid(const Stage& S, int32_t c, std::array<dvec3, 16>& g) {
    const Level& L = S.L;
    const int32_t b = L.faceBegin(L.faceOf(c)), k0 = c - b;
    for (int k = 1; k < 4; ++k) {
      const int32_t ck = b + (k0 + k) % 4, v = L.cornerVert[ck];
      int32_t ring[3];
      if (L.vertCorner[v] < 0 || L.vertRule[v] != rules::kRuleSmooth || L.vertSharpness[v] != 0 ||
          !quadRing(L, ck, ring))
        return false;
      const int* const at[3] = {kGridOppA[k], kGridOppB[k], kGridDiag[k]};
      for (int i = 0; i < 3; ++i) g[4 * at[i][0] + at[i][1]] = S.point(ring[i]);
    }
    return true;
  }

  // V's ring one level down: F (the face points, D's successors), E' and V' (smooth rules;
  // open: the boundary edges' midpoints and the crease rule at V).
  static Fan refineFan(const Fan& fan) {
    const int32_t n = fan.n;
    std::vector<dvec3> F(n), E(fan.E.size());
    const dvec3 V = fan.V;
    auto add4 = [](const dvec3& a, const dvec3& b, const dvec3& c, const dvec3& d) {
      return 0.25 * (a + b + c + d);
    };
    for (int32_t j = 0; j < n; ++j)
      F[j] = add4(V, fan.E[j], fan.D[j], fan.E[fan.open ? j + 1 : (j + 1) % n]);
    if (fan.open) {
      for (int32_t j = 1; j < n; ++j) E[j] = add4(V, fan.E[j], F[j - 1], F[j]);
      E[0] = 0.5 * (V + fan.E[0]), E[n] = 0.5 * (V + fan.E[n]);
      return {n, true, 0.75 * V + 0.125 * (fan.E[0] + fan.E[n]), std::move(E), std::move(F), {}};
    }
    dvec3 sum(0.0);
    for (int32_t j = 0; j < n; ++j) {
      E[j] = add4(V, fan.E[j], F[(j + n - 1) % n], F[j]);
      sum += fan.E[j] + F[j];
    }
    const double w = 1.0 / (static_cast<double>(n) * n);
    return {n, false, ((n - 2.0) / n) * V + w * sum, std::move(E), std::move(F), {}};
  }

  // f's ring entries in its grid, from the fan (open: 0 < j < n - 1).
  static void ringIntoGrid(const Fan& fan, int32_t j, dvec3* g, int stride) {
    const int32_t n = fan.open ? fan.n + 2 : fan.n;  // (open: no index wraps)
    auto at = [&](int X, int Y) -> dvec3& { return g[stride * Y + X]; };
    at(1, 1) = fan.V;
    at(2, 1) = fan.E[j], at(2, 2) = fan.D[j], at(1, 2) = fan.E[(j + 1) % n];
    at(1, 0) = fan.E[(j + n - 1) % n], at(2, 0) = fan.D[(j + n - 1) % n];
    at(0, 2) = fan.D[(j + 1) % n], at(0, 1) = fan.E[(j + 2) % n];
  }

  // One level of face q of the fan (its grid g at the level `fan` is still at, `next` the
  // ring one level down): the points leaving the sub-face at V are evaluated on their
  // (regular) sub-patch, the others stay, and g becomes the sub-face's grid.
  void fanLevel(const Fan& next, FanFace& q) const {
    auto& g = q.g;
    auto G = [&](int X, int Y) -> const dvec3& { return g[4 * Y + X]; };
    std::array<dvec3, 25> N;
    auto at = [&](int X, int Y) -> dvec3& { return N[5 * Y + X]; };
    for (int Y = 0; Y < 5; ++Y)
      for (int X = 0; X < 5; ++X) {
        const int a = X / 2, b = Y / 2;
        dvec3 r(0.0);
        if (X % 2 && Y % 2) {  // the vertex point of old (x, y)
          const int x = (X + 1) / 2, y = (Y + 1) / 2;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              r += ((dx ? 1 : 6) * (dy ? 1 : 6) / 64.0) * G(x + dx, y + dy);
        } else if (Y % 2) {  // the edge point between old (a, y) and (a + 1, y)
          const int y = (Y + 1) / 2;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = 0; dx <= 1; ++dx) r += ((dy ? 1 : 6) / 16.0) * G(a + dx, y + dy);
        } else if (X % 2) {  // the edge point between old (x, b) and (x, b + 1)
          const int x = (X + 1) / 2;
          for (int dy = 0; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) r += ((dx ? 1 : 6) / 16.0) * G(x + dx, b + dy);
        } else if (X || Y) {  // the face point of old cell (a, b)
          for (int dy = 0; dy <= 1; ++dy)
            for (int dx = 0; dx <= 1; ++dx) r += 0.25 * G(a + dx, b + dy);
        }
        at(X, Y) = r;
      }
    ringIntoGrid(next, q.j, N.data(), 5);  // (the entries whose stencils reach V's ring)
    Affine A = q.A;
    A.then(2, 0, 0, 2);
    std::array<dvec3, 16> sub[4];
    bool built[4] = {};
    size_t kept = 0;
    for (const Item& it : q.items) {
      const bool hu = it.u > 0.5, hv = it.v > 0.5;
      const double u = 2 * it.u - (hu ? 1 : 0), v = 2 * it.v - (hv ? 1 : 0);
      if (!hu && !hv) {
        q.items[kept++] = {it.i, u, v};
        continue;
      }
      const int k = hu ? (hv ? 2 : 1) : 3, x0 = hu ? 1 : 0, y0 = hv ? 1 : 0;
      if (!built[k]) {
        for (int Y = 0; Y < 4; ++Y)
          for (int X = 0; X < 4; ++X) sub[k][4 * Y + X] = at(x0 + X, y0 + Y);
        built[k] = true;
      }
      Local loc{};
      gridPoint(derivatives, sub[k], u, v, loc);
      put(it.i, loc, A);
    }
    q.items.resize(kept);
    q.A = A;
    for (int Y = 0; Y < 4; ++Y)
      for (int X = 0; X < 4; ++X) g[4 * Y + X] = at(X, Y);
  }

  // The deepest level's blend of the corner limits (as refineShared's).
  void fanBlend(const Fan& fan, const FanFace& q) const {
    auto G = [&](int X, int Y) -> const dvec3& { return q.g[4 * Y + X]; };
    auto regularLimit = [&](int x, int y) {
      dvec3 r(0.0);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) r += ((dx ? 1 : 4) * (dy ? 1 : 4) / 36.0) * G(x + dx, y + dy);
      return r;
    };
    const int32_t n = fan.n;
    dvec3 ring(0.0);
    for (int32_t j = 0; j < n && !fan.open; ++j) ring += 4.0 * fan.E[j] + fan.D[j];
    const double nn = static_cast<double>(n);
    const dvec3 atV = fan.open ? (4.0 * fan.V + fan.E[0] + fan.E[n]) / 6.0
                               : (nn / (nn + 5)) * fan.V + (1 / (nn * (nn + 5))) * ring;
    const dvec3 P[4] = {atV, regularLimit(2, 1), regularLimit(2, 2), regularLimit(1, 2)};
    for (const Item& it : q.items) put(it.i, bilinearBlend(P, it.u, it.v), q.A);
  }

  // The corner of quad f at an extraordinary vertex (not four faces) when it is f's only one,
  // else -1: the fan walk takes the faces there when that vertex is smooth. Points near it
  // otherwise walk down one-ring by one-ring, 1 ms a point at the deepest level: at a vertex of
  // two faces (its limit mask is not the limit, so points at it go that deep: 15 s for the rim
  // of two 15,000-gons glued into a pillow), a degenerate normal's second look 1e-7 from each
  // of 12,000 triangle centres of coincident points (6 s), or a valence of thousands (its
  // ring's region refined per level).
  static int32_t fanCorner(const Stage& S, int32_t f) {
    const Level& L = S.L;
    if (L.faceLength(f) != 4 || S.vcOffsets.empty()) return -1;
    int32_t at = -1, found = 0;
    for (int32_t c = L.faceBegin(f); c < L.faceBegin(f) + 4; ++c) {
      const int32_t v = L.cornerVert[c], k = S.vcOffsets[v + 1] - S.vcOffsets[v];
      if (k != 4) at = c, ++found;
    }
    return found == 1 ? at : -1;
  }

  // The works of `work` at a smooth extraordinary vertex (fanCorner; grouped by vertex: fans)
  // go down the fan walk; the others stay in `work`.
  void walkFans(const Stage& S, int depth, std::vector<Work>& work) const {
    const Level& L = S.L;
    std::unordered_map<int32_t, std::vector<size_t>> byVertex;  // V -> works
    for (size_t q = 0; q < work.size(); ++q) {
      const int32_t at = fanCorner(S, work[q].f);
      if (at >= 0) byVertex[L.cornerVert[at]].push_back(q);
    }
    std::vector<uint8_t> taken(work.size(), 0);
    for (auto& [V, qs] : byVertex) {
      core::pollInterrupt();
      Fan fan;
      if (!buildFan(S, S.vcCorners[S.vcOffsets[V]], fan)) continue;
      std::vector<std::pair<int32_t, int32_t>> faceToJ(fan.n);
      for (int32_t j = 0; j < fan.n; ++j) faceToJ[j] = {L.faceOf(fan.corners[j]), j};
      std::sort(faceToJ.begin(), faceToJ.end());
      const std::vector<int32_t> corners = std::move(fan.corners);  // (the levels below need none)
      std::vector<FanFace> faces;
      for (size_t q : qs) {
        Work& w = work[q];
        const int32_t j = std::lower_bound(faceToJ.begin(), faceToJ.end(),
                                           std::make_pair(w.f, int32_t{-1}))->second;
        FanFace ff{j, {}, {}, w.A};
        const int32_t c = corners[j], k = c - L.faceBegin(w.f);
        if ((fan.open && (j == 0 || j == fan.n - 1)) || !fanGrid(S, c, ff.g)) continue;
        ringIntoGrid(fan, j, ff.g.data(), 4);
        // the frame turned so that corner k (V) is at (0, 0) and corner k + 1 at (1, 0)
        static const double turn[4][4] = {{1, 0, 0, 1}, {0, 1, -1, 0}, {-1, 0, 0, -1}, {0, -1, 1, 0}};
        const double* t = turn[k];
        ff.A.then(t[0], t[1], t[2], t[3]);
        for (const Item& it : w.items) {
          double u = it.u, v = it.v;
          if (k == 1) u = it.v, v = 1 - it.u;
          else if (k == 2) u = 1 - it.u, v = 1 - it.v;
          else if (k == 3) u = 1 - it.v, v = it.u;
          ff.items.push_back({it.i, u, v});
        }
        faces.push_back(std::move(ff));
        taken[q] = 1;
      }
      for (int d = depth; !faces.empty(); ++d) {
        core::pollInterrupt();
        if (d >= maxDepth) {
          for (const FanFace& q : faces) fanBlend(fan, q);
          break;
        }
        Fan next = refineFan(fan);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, faces.size(), 256), [&](const auto& r) {
          for (size_t q = r.begin(); q < r.end(); ++q) fanLevel(next, faces[q]);
        });
        faces.erase(std::remove_if(faces.begin(), faces.end(),
                                   [](const FanFace& q) { return q.items.empty(); }),
                    faces.end());
        fan = std::move(next);
      }
    }
    size_t kept = 0;
    for (size_t q = 0; q < work.size(); ++q)
      if (!taken[q]) {
        if (kept != q) work[kept] = std::move(work[q]);
        ++kept;
      }
    work.resize(kept);
  }

  void refineShared(const Stage& base, std::vector<Work> work) const {
    const Stage* S = &base;
    Stage held;
    for (int depth = 0; !work.empty(); ++depth) {
      core::pollInterrupt();
      if (depth >= 1) {
        VertexLimits limits{*S, options.scheme};
        for (Work& w : work) {
          resolveAtVertices(*S, w.f, w.items, w.A, limits);
          if (!loop) resolveAtSmoothCorners(*S, w.f, w.items, w.A);
        }
        work.erase(std::remove_if(work.begin(), work.end(),
                                  [](const Work& w) { return w.items.empty(); }),
                   work.end());
        if (!loop) walkFans(*S, depth, work);
        if (work.empty()) return;
      }
      // Alone from here: the faces no longer at a high-valence vertex (in parallel).
      std::vector<Work> shared, alone;
      for (Work& w : work) (nearHighValence(*S, w.f) ? shared : alone).push_back(std::move(w));
      // ... unless their rings hold more faces than this level: then they fill it (every face
      // of a random triangle soup has points; each is in the rings of its neighbours), and the
      // level refined once for all (the shared region: the union of those rings) costs less
      // than refining each face's ring on its own, which would refine every face many times.
      if (!alone.empty() && ringFaces(*S, alone) > static_cast<int64_t>(S->L.numFaces)) {
        if (loop && depth >= 1 && depth < maxDepth)  // (refineAlone's first step, kept)
          for (Work& w : alone) resolveAtRegularCorner(*S, w.f, w.items, w.A);
        for (Work& w : alone)
          if (!w.items.empty()) shared.push_back(std::move(w));
        alone.clear();
      }
      refineAlone(*S, depth, alone);
      if (shared.empty()) return;
      if (depth >= maxDepth && depth >= 1) {  // (sub-faces: quads / triangles)
        // The deepest level's blend, each corner's limit point computed once.
        std::unordered_map<int32_t, dvec3> limits;
        std::vector<int32_t> edges, corners;
        VertexLimitMask mask;
        for (const Work& w : shared) {
          const int n = loop ? 3 : 4;
          dvec3 P[4]{};
          for (int k = 0; k < n; ++k) {
            const int32_t V = S->L.cornerVert[S->L.faceBegin(w.f) + k];
            auto found = limits.find(V);
            if (found == limits.end()) {
              limitMasks(S->L, options.scheme, V, edges, corners, mask);
              found = limits.emplace(V, limitPoint(mask, V, S->pts.data())).first;
            }
            P[k] = found->second;
          }
          const dvec3 P3[3] = {P[0], P[1], P[2]};
          for (const Item& it : w.items)
            put(it.i, loop ? linearBlend(P3, it.u, it.v) : bilinearBlend(P, it.u, it.v), w.A);
        }
        return;
      }
      const SharedLevels::Depth* kept = cached(base, S, depth, shared);
      std::vector<int32_t> ownSeeds;
      Stage ownRegion, ownChild;
      if (!kept) {
        for (const Work& w : shared) ownSeeds.push_back(w.f);
        std::sort(ownSeeds.begin(), ownSeeds.end());
        ownSeeds.erase(std::unique(ownSeeds.begin(), ownSeeds.end()), ownSeeds.end());
        ownRegion = extractRegion(*S, ownSeeds, options);
        ownChild = refineStage(ownRegion, options);
      }
      const std::vector<int32_t>& seeds = kept ? kept->seeds : ownSeeds;
      const Stage& region = kept ? kept->region : ownRegion;
      const Stage& child = kept ? kept->child : ownChild;
      std::vector<std::vector<Work>> next(shared.size());
      tbb::parallel_for(tbb::blocked_range<size_t>(0, shared.size(), 16), [&](const auto& r) {
        std::vector<std::vector<Item>> parts;
        std::vector<Affine> maps;
        for (size_t q = r.begin(); q < r.end(); ++q) {
          Work& w = shared[q];
          const int32_t fi = static_cast<int32_t>(
              std::lower_bound(seeds.begin(), seeds.end(), w.f) - seeds.begin());
          // faces of the region: seeds first, in their order; its children as in refine
          const int32_t firstChild = loop ? 4 * fi : region.L.faceBegin(fi);
          const int nk = split(w.size0, depth, w.items, w.A, parts, maps);
          for (int k = 0; k < nk; ++k)
            if (!parts[k].empty() &&
                !evaluateRegular(child, firstChild + k, parts[k], maps[k], depth + 1))
              next[q].push_back({firstChild + k, w.size0, std::move(parts[k]), maps[k]});
        }
      });
      work.clear();
      for (auto& v : next)
        for (Work& w : v) work.push_back(std::move(w));
      if (kept) {
        S = &kept->child;
      } else {
        held = std::move(ownChild);
        S = &held;
      }
    }
  }

  // The kept region of level `depth` (built on first use) when S is that level as kept (the
  // base, or the child of the kept level above) and it holds every face of `shared`; else null.
  const SharedLevels::Depth* cached(const Stage& base, const Stage* S, int depth,
                                    const std::vector<Work>& shared) const {
    if (!cache || !cache->enabled || depth >= SharedLevels::kDepths) return nullptr;
    std::lock_guard<std::mutex> lock(cache->mutex);
    auto& depths = cache->depths;
    if (S != (depth == 0 ? &base : (depth <= static_cast<int>(depths.size()) ? &depths[depth - 1]->child : nullptr)))
      return nullptr;
    if (static_cast<int>(depths.size()) == depth) {
      // (full: asked before the scan of the level's faces, which every call would otherwise
      // repeat for nothing, 30% of a call's time beside an open fan of 30,000 quads)
      if (cache->faces > SharedLevels::kFaces) return nullptr;
      auto d = std::make_unique<SharedLevels::Depth>();
      const Level& L = S->L;
      for (int32_t f = 0; f < L.numFaces; ++f)
        if ((!L.hasHoles() || !L.holes[f]) && nearHighValence(*S, f)) d->seeds.push_back(f);
      if (d->seeds.empty()) return nullptr;
      d->region = extractRegion(*S, d->seeds, options);
      cache->faces += d->region.L.numFaces;
      d->child = refineStage(d->region, options);
      cache->faces += d->child.L.numFaces;
      depths.push_back(std::move(d));
    }
    const SharedLevels::Depth* d = depths[depth].get();
    for (const Work& w : shared)
      if (!std::binary_search(d->seeds.begin(), d->seeds.end(), w.f)) return nullptr;
    return d;
  }
};

// The faces of one region of pass 2's shared levels (below): about 100 MB at most.
constexpr size_t kRegionFaces = 4096;

}  // namespace

// evaluate() on the base level `given` (prepareEvaluationBase), or on its own when null.
static Evaluation evaluateOn(const Stage* given, const Mesh& cage, const Options& options,
                             const int32_t* faces, const double* uv, int64_t n, int derivatives,
                             int maxDepth, SharedLevels* cache = nullptr) {
  if (derivatives < 0 || derivatives > 2)
    throw std::invalid_argument("derivatives: expected 0, 1 or 2, got " + std::to_string(derivatives));
  if (options.scheme == Scheme::Bilinear)
    throw std::invalid_argument(
        "scheme: our own evaluate() supports catmull-clark and loop; use backend='opensubdiv' "
        "for " + subdiv::toString(options.scheme));
  const bool loop = options.scheme == Scheme::Loop;
  // The checks of checkLocations in parallel; on any bad request checkLocations names the first.
  {
    const int32_t nf = cage.numFaces();
    const auto bad = unevaluableFaces(cage, options);
    const auto& sizes = cage.faceSizes();
    const bool allOk = tbb::parallel_reduce(
        tbb::blocked_range<int64_t>(0, n, 16384), true,
        [&](const tbb::blocked_range<int64_t>& r, bool ok) {
          for (int64_t i = r.begin(); ok && i < r.end(); ++i) {
            const int32_t f = faces[i];
            if (f < 0 || f >= nf || bad[f]) return false;
            const double u = uv[2 * i], v = uv[2 * i + 1];
            if (!(std::isfinite(u) && std::isfinite(v) && u >= 0 && v >= 0)) return false;
            const int size = sizes[f];
            if (loop) {
              ok = u + v <= 1.0;
            } else if (size == 4) {
              ok = u <= 1.0 && v <= 1.0;
            } else {
              const int d = subfaceGrid(size);
              const int c = std::min(static_cast<int>(std::floor(u)), d),
                        rr = static_cast<int>(std::floor(v));
              ok = rr * d + c < size && c < d && u - c <= 0.5 && v - rr <= 0.5;
            }
          }
          return ok;
        },
        [](bool a, bool b) { return a && b; });
    if (!allOk) checkLocations(cage, options, faces, uv, n);
  }
  Stage own;
  if (!given) own = baseStage(cage, options);
  const Stage& base = given ? *given : own;
  Evaluation out;
  const size_t N = static_cast<size_t>(n);
  out.positions.resize(N * 3);
  if (derivatives >= 1) out.du.resize(N * 3), out.dv.resize(N * 3);
  if (derivatives >= 2) out.duu.resize(N * 3), out.duv.resize(N * 3), out.dvv.resize(N * 3);
  if (N == 0) return out;

  // Points grouped by face, in input order within a face (none needed when already sorted).
  const bool sorted = std::is_sorted(faces, faces + N);
  std::vector<size_t> order;
  if (!sorted) {
    std::vector<size_t> start(static_cast<size_t>(cage.numFaces()) + 1, 0);
    for (size_t i = 0; i < N; ++i) ++start[faces[i] + 1];
    for (size_t f = 1; f < start.size(); ++f) start[f] += start[f - 1];
    order.resize(N);
    for (size_t i = 0; i < N; ++i) order[start[faces[i]]++] = i;
  }
  auto index = [&](size_t j) { return sorted ? j : order[j]; };
  FaceEvaluator ev{options, loop, derivatives, maxDepth, out, cache};
  // Ctrl-C and progress= (points evaluated): polled per chunk of both passes.
  core::Progress* progress = core::currentProgress();
  if (progress) progress->addTotal(static_cast<int64_t>(N));

  // Pass 1, in chunks of the grouped order: the regular faces, each face's patch built once for
  // its run of points (a face cut by a chunk boundary is set up in both chunks; each output is
  // still written once, by the chunk holding it). Runs on other faces are kept for pass 2.
  using Run = std::pair<size_t, size_t>;
  tbb::enumerable_thread_specific<std::vector<Run>> pending;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 2048), [&](const tbb::blocked_range<size_t>& r) {
    std::array<dvec3, 16> G{};
    std::array<dvec3, 12> T{};
    Local loc{};
    core::pollInterrupt();
    size_t j = r.begin(), deferred = 0;
    while (j < r.end()) {
      const int32_t f0 = faces[index(j)];
      size_t e = j + 1;
      while (e < r.end() && faces[index(e)] == f0) ++e;
      const int size0 = base.L.faceLength(f0);
      if (!(loop ? regularTriangle(base, f0, T) : (size0 == 4 && regularGrid(base, f0, G)))) {
        pending.local().emplace_back(j, e);
        deferred += e - j;
      } else if (loop) {
        for (; j < e; ++j) {
          const size_t i = index(j);
          ev.putIdentity(i, evalBoxSpline(T, uv[2 * i], uv[2 * i + 1]));
        }
      } else {
        auto all = [&](auto D) {
          for (; j < e; ++j) {
            const size_t i = index(j);
            gridPoint<decltype(D)::value>(G, uv[2 * i], uv[2 * i + 1], loc);
            ev.putIdentity(i, loc);
          }
        };
        if (derivatives == 0) all(std::integral_constant<int, 0>{});
        else if (derivatives == 1) all(std::integral_constant<int, 1>{});
        else all(std::integral_constant<int, 2>{});
      }
      j = e;
    }
    if (progress) progress->advance(static_cast<int64_t>(r.size() - deferred));
  });
  std::vector<Run> runs;
  for (auto& v : pending) runs.insert(runs.end(), v.begin(), v.end());
  if (runs.empty()) return out;
  std::sort(runs.begin(), runs.end());

  // Pass 2a: the faces at a vertex of high valence, refined together (refineShared).
  {
    std::vector<FaceEvaluator::Work> shared;
    int64_t sharedPoints = 0;
    runs.erase(std::remove_if(runs.begin(), runs.end(), [&](const Run& r) {
      const int32_t f0 = faces[index(r.first)];
      if (!FaceEvaluator::nearHighValence(base, f0)) return false;
      FaceEvaluator::Work w{f0, base.L.faceLength(f0), {}, Affine{}};
      for (size_t j = r.first; j < r.second; ++j) {
        const size_t i = index(j);
        w.items.push_back({i, uv[2 * i], uv[2 * i + 1]});
      }
      sharedPoints += static_cast<int64_t>(r.second - r.first);
      shared.push_back(std::move(w));
      return true;
    }), runs.end());
    if (!shared.empty()) ev.refineShared(base, std::move(shared));
    if (progress) progress->advance(sharedPoints);
    if (runs.empty()) return out;
  }

  // Pass 2: the other faces, in batches of at most kRegionFaces faces (in face order, so that a
  // batch is usually a patch of the surface). When a batch holds enough points, the one-rings of
  // all its faces are refined together as one region for the first levels (the same points as
  // the face-by-face rings: every sub-face's one-ring lies inside), then deeper levels face by
  // face. A region's levels take about 200 bytes a face: at most 16 sub-faces per point and 128
  // per face of the batch (where the batch's one-rings cover a large mesh, as in a soup, the
  // deeper levels go face by face). In one region, 180,000 triangles of a grid took 1.9 GB for
  // tessellate(4), 30,000 random triangles on 5,000 vertices 410 MB.
  for (size_t b0 = 0; b0 < runs.size();) {
    std::vector<int32_t> seeds, regionFace;  // regionFace: run - b0 -> its face in the region
    size_t irregularPoints = 0, b1 = b0;
    for (; b1 < runs.size(); ++b1) {
      const int32_t f = faces[index(runs[b1].first)];
      if (seeds.empty() || seeds.back() != f) {
        if (seeds.size() == kRegionFaces) break;
        seeds.push_back(f);
      }
      regionFace.push_back(static_cast<int32_t>(seeds.size() - 1));
      irregularPoints += runs[b1].second - runs[b1].first;
    }
    std::vector<Stage> levels;
    ev.levels = nullptr;
    if (irregularPoints >= 4 * seeds.size()) {
      levels.push_back(extractRegion(base, seeds, options));
      levels[0].indexCorners();
      const double budget = std::min(16.0 * static_cast<double>(irregularPoints),
                                     128.0 * static_cast<double>(seeds.size()));
      double next = 4.0 * levels[0].L.numFaces;
      while (levels.size() < 4 && next <= budget) {
        levels.push_back(refineStage(levels.back(), options));
        next *= 4;
      }
      ev.levels = &levels;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(b0, b1, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t q = r.begin(); q < r.end(); ++q) {
        core::pollInterrupt();
        const auto [j0, e] = runs[q];
        const int32_t f0 = faces[index(j0)];
        std::vector<Item> items;
        items.reserve(e - j0);
        for (size_t j = j0; j < e; ++j) {
          const size_t i = index(j);
          items.push_back({i, uv[2 * i], uv[2 * i + 1]});
        }
        if (ev.levels) ev.refine(levels[0], regionFace[q - b0], base.L.faceLength(f0), 0, items, Affine{});
        else ev.refine(base, f0, base.L.faceLength(f0), 0, items, Affine{});
        if (progress) progress->advance(static_cast<int64_t>(e - j0));
      }
    });
    b0 = b1;
  }
  return out;
}

Evaluation evaluate(const Mesh& cage, const Options& options, const int32_t* faces,
                    const double* uv, int64_t n, int derivatives, int maxDepth) {
  return detail::inUnitFrame(cage, [&](const Mesh& c) {
    return evaluateOn(nullptr, c, options, faces, uv, n, derivatives, maxDepth);
  });
}

}  // namespace lisse::limit

namespace lisse::limit {

// (regular_patches.hpp) The base level evaluate() builds, kept for several calls.
struct EvaluationBase {
  Stage stage;
  bool catmullClark;
  mutable SharedLevels shared;  // (refineShared's regions, kept when asked)
};

void EvaluationBaseDeleter::operator()(EvaluationBase* base) const { delete base; }

EvaluationBasePtr prepareEvaluationBase(const Mesh& cage, const Options& options,
                                        bool keepSharedLevels) {
  EvaluationBasePtr base(
      new EvaluationBase{baseStage(cage, options), options.scheme == Scheme::CatmullClark, {}});
  const Stage& S = base->stage;
  int high = 0;  // the vertices of high valence (and the large faces: such vertices one level down)
  for (int32_t v = 0; v < S.L.numVertices && high <= SharedLevels::kVertices; ++v)
    if (S.vcOffsets[v + 1] - S.vcOffsets[v] > FaceEvaluator::kHighValence) ++high;
  for (int32_t f = 0; f < S.L.numFaces && high <= SharedLevels::kVertices; ++f)
    if (S.L.faceLength(f) > FaceEvaluator::kHighValence) ++high;
  base->shared.enabled = keepSharedLevels && high > 0 && high <= SharedLevels::kVertices;
  return base;
}

bool regularQuadPatch(const EvaluationBase& base, int32_t f, std::array<glm::dvec3, 16>& grid) {
  grid = {};  // (as evaluate()'s pass 1 starts)
  return base.catmullClark && regularGrid(base.stage, f, grid);
}

Evaluation evaluate(const EvaluationBase& base, const Mesh& cage, const Options& options,
                    const int32_t* faces, const double* uv, int64_t n, int derivatives,
                    int maxDepth) {
  return evaluateOn(&base.stage, cage, options, faces, uv, n, derivatives, maxDepth,
                    &base.shared);
}

}  // namespace lisse::limit
