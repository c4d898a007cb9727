// The OpenSubdiv references for the limit layer: Far's PrimvarRefiner::Limit, Bfr's Surface<double>
// and InterpolateFaceVarying. A plain, literal use of OpenSubdiv's API (see
// subdivision-anchors.md §3.1-3.3), kept apart from our own kernels.
#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/core/errors.hpp"
#include "lisse/limit/limit.hpp"
#include "backend/opensubdiv_refiner.hpp"
#include "limit/unit_frame.hpp"

namespace lisse::limit {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;
namespace Bfr = OpenSubdiv::Bfr;
using subdiv::Options;
using subdiv::Scheme;

using subdiv::osd::baseRefiner;  // the cage's Far refiner, shared with the subdivision backend
using subdiv::osd::refineUniform;
using subdiv::osd::Rows;

// OpenSubdiv 3.5's PrimvarRefiner::limit sizes its mask buffers by the level's maxValence,
// which a refined level does not raise for vertex faces; the child of an edge with k >= 3 faces
// has 2k faces, and its Catmull-Clark crease tangent mask writes one weight per face. When that
// reaches past the buffers (StackBuffer<Weight, 99> of 3 (1 + 2 maxValence) weights,
// StackBuffer<Index, 33> of 1 + 2 maxValence indices) Far corrupts the heap, so refuse instead
// (catmark_nonman_edge100 at level 1 and beyond).
void requireLimitBuffersFit(const Far::TopologyRefiner& refiner, int level) {
  if (refiner.GetSchemeType() != Sdc::SCHEME_CATMARK) return;
  const Far::TopologyLevel& L = refiner.GetLevel(level);
  const int maxValence = refiner.GetMaxValence(), perMask = 1 + 2 * maxValence;
  const int weights = std::max(99, 3 * perMask), indices = std::max(33, perMask);
  for (int v = 0; v < L.GetNumVertices(); ++v) {
    const int nf = L.GetVertexFaces(v).size(), ne = L.GetVertexEdges(v).size();
    if (nf <= maxValence || L.GetVertexRule(v) != Sdc::Crease::RULE_CREASE) continue;
    if (2 * perMask + maxValence + nf >= weights || ne + nf > indices)
      throw std::runtime_error(
          "OpenSubdiv 3.5 cannot compute limit tangents of this mesh at level " +
          std::to_string(level) + ": vertex " + std::to_string(v) + " has " + std::to_string(nf) +
          " faces, more than its limit-mask buffers hold (max valence " +
          std::to_string(maxValence) + "); use the lisse backend");
  }
}

LimitPoints limitPointsOpenSubdivInFrame(const Mesh& cage, const Options& options, int level) {
  auto refiner = baseRefiner(cage, options);
  refineUniform(*refiner, level);
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  std::vector<double> points = cage.points();
  for (int l = 1; l <= level; ++l) {
    std::vector<double> next(static_cast<size_t>(refiner->GetLevel(l).GetNumVertices()) * 3);
    Rows src{points.data(), 3}, dst{next.data(), 3};
    primvar.Interpolate(l, src, dst);
    points.swap(next);
  }
  const size_t nv = static_cast<size_t>(refiner->GetLevel(level).GetNumVertices());
  LimitPoints out;
  out.positions.assign(nv * 3, 0.0);
  out.du.assign(nv * 3, 0.0);
  out.dv.assign(nv * 3, 0.0);
  Rows src{points.data(), 3}, p{out.positions.data(), 3}, t1{out.du.data(), 3},
      t2{out.dv.data(), 3};
  if (options.scheme == Scheme::Bilinear) {
    out.positions = points;  // Far's bilinear limit is the point itself (no tangents defined)
    return out;
  }
  requireLimitBuffersFit(*refiner, level);
  primvar.Limit(src, p, t1, t2);
  return out;
}

// Bfr builds a face's surface at a vertex of k faces in time growing as k^2 (measured on this
// 2-core machine under a load of 8-14: a fan of triangles under Catmull-Clark, every face asked,
// 1.4 s at k = 200, 11 s at 300, 33 s at 400; a fan of quads 3 s at 200, 22 s at 300;
// OpenSubdiv's catmark_pole360, its 360 triangles at the pole, 7.5 s), so a request touching
// every face there costs k^3. The work, the sum over the distinct faces asked of the largest
// such k^2, is bounded by 5e7: the tests compare every pole face of catmark_pole360 and
// loop_pole360 with Bfr (4.7e7), so the bound cannot be lower without refusing them (all faces
// of a fan of 368 at most; a few seconds unloaded). A quad whose other corners are regular
// (four faces, four edges) costs Bfr about 30 times less (catmark_nonman_quadpole360, 4.7e7 of
// k^2, in 0.3 s), so it counts k^2 / 30. At a non-manifold vertex Bfr builds each face's
// surface from its manifold fan there, so k counts that fan. Larger faces around the vertex
// cost in proportion to their points beyond the corner and its two edges: a fan of k n-gons
// costs (n - 2) times a fan of k triangles (at k = 200: 0.32 s for triangles, 0.62 quads, 0.94
// pentagons, 2.1 octagons; octagons at 290 took 5.9 s), so k^2 is weighed by the mean n - 2 of
// the vertex's faces. One surface costs k^2 (0.22 GB and 1-3 s at k = 1,000; 0.70 GB and
// 5-9 s at 2,000), so a single face is bounded too: k <= 1,000.
constexpr double kMaxBfrWork = 5e7;
constexpr int32_t kMaxBfrValence = 1000;
constexpr double kRegularQuadDiscount = 30;
constexpr double kNonManifoldCost = 16;

// The number of faces in face f's manifold fan around base vertex v (all of v's faces when v is
// manifold): v's faces joined across its edges of exactly two faces. Memoised per vertex.
struct FanSizes {
  const Far::TopologyLevel& L;
  std::vector<int32_t> sizeOfManifold;                 // per vertex, -1 unknown, 0 non-manifold
  std::vector<std::vector<std::pair<int32_t, int32_t>>> fanOfFace;  // non-manifold: (face, size)
  explicit FanSizes(const Far::TopologyLevel& level)
      : L(level), sizeOfManifold(level.GetNumVertices(), -1), fanOfFace(level.GetNumVertices()) {}
  // The mean over v's faces of their size - 2 (1 for triangles): Bfr's cost per fan face.
  double meanSpan(int32_t v) {
    if (span.empty()) span.assign(L.GetNumVertices(), -1.0);
    if (span[v] < 0) {
      const auto vf = L.GetVertexFaces(v);
      double sum = 0;
      for (const int32_t f : vf) sum += std::max(1, L.GetFaceVertices(f).size() - 2);
      span[v] = vf.size() ? sum / vf.size() : 1.0;
    }
    return span[v];
  }
  std::vector<double> span;  // per vertex, -1 unknown
  int32_t operator()(int32_t v, int32_t f) {
    if (sizeOfManifold[v] < 0) label(v);
    if (sizeOfManifold[v] > 0) return sizeOfManifold[v];
    const auto& fans = fanOfFace[v];
    auto it = std::lower_bound(fans.begin(), fans.end(), std::make_pair(f, int32_t(-1)));
    return it != fans.end() && it->first == f ? it->second : 1;
  }
  void label(int32_t v) {
    const auto vf = L.GetVertexFaces(v);
    const int32_t k = vf.size();
    if (!L.IsVertexNonManifold(v)) {
      sizeOfManifold[v] = std::max<int32_t>(k, 1);
      return;
    }
    sizeOfManifold[v] = 0;
    std::vector<std::pair<int32_t, int32_t>> local;  // (face, place among v's faces)
    for (int32_t i = 0; i < k; ++i) local.emplace_back(vf[i], i);
    std::sort(local.begin(), local.end());
    std::vector<int32_t> parent(k);
    for (int32_t i = 0; i < k; ++i) parent[i] = i;
    auto find = [&](int32_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    auto place = [&](int32_t face) {
      return std::lower_bound(local.begin(), local.end(), std::make_pair(face, int32_t(-1)))->second;
    };
    for (const int32_t e : L.GetVertexEdges(v)) {
      const auto ef = L.GetEdgeFaces(e);
      if (ef.size() == 2) parent[find(place(ef[0]))] = find(place(ef[1]));
    }
    std::vector<int32_t> count(k, 0);
    for (int32_t i = 0; i < k; ++i) ++count[find(i)];
    auto& fans = fanOfFace[v];
    for (const auto& [face, i] : local) fans.emplace_back(face, count[find(i)]);
  }
};

// The requests in face order (stable: input order within a face), so that each face's surface
// is built once however its points are interleaved with others'.
std::vector<int64_t> faceOrder(const int32_t* faces, int64_t n) {
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) order[i] = i;
  if (!std::is_sorted(faces, faces + n))
    std::stable_sort(order.begin(), order.end(),
                     [&](int64_t a, int64_t b) { return faces[a] < faces[b]; });
  return order;
}

void requireBfrSafe(const Far::TopologyRefiner& refiner, const Mesh& cage,
                           const int32_t* faces, int64_t n) {
  const Far::TopologyLevel& L = refiner.GetLevel(0);
  FanSizes fan(L);
  const auto& off = cage.faceOffsets();
  const auto& fv = cage.faceVertices();
  // The work in three parts, each with the element that costs most in it (for the message).
  struct Part {
    double work = 0;
    int32_t element = -1, size = 0;
    void add(double w, int32_t e, int32_t k) {
      work += w;
      if (element < 0 || k > size) element = e, size = k;
    }
  } fans, nonManifold, ngons;
  std::vector<uint8_t> seen(static_cast<size_t>(cage.numFaces()), 0);
  std::vector<int32_t> distinct;
  for (int64_t i = 0; i < n; ++i) {
    const int32_t f = faces[i];
    if (seen[f]) continue;  // one surface per face (faceOrder)
    seen[f] = 1;
    distinct.push_back(f);
    int32_t top = -1, k = 0, manyAt = -1, many = 0;
    for (int32_t c = off[f]; c < off[f + 1]; ++c) {
      const int32_t kc = fan(fv[c], f);
      if (top < 0 || kc > k) top = fv[c], k = kc;
      const int32_t all = L.GetVertexFaces(fv[c]).size();
      if (L.IsVertexNonManifold(fv[c]) && all > many) manyAt = fv[c], many = all;
    }
    bool regularQuad = off[f + 1] - off[f] == 4;
    for (int32_t c = off[f]; regularQuad && c < off[f + 1]; ++c)
      regularQuad = fv[c] == top || (L.GetVertexFaces(fv[c]).size() == 4 &&
                                     L.GetVertexEdges(fv[c]).size() == 4 &&
                                     !L.IsVertexNonManifold(fv[c]));
    fans.add(static_cast<double>(k) * k * fan.meanSpan(top) /
             (regularQuad ? kRegularQuadDiscount : 1.0), top, k);
    // At a non-manifold vertex Bfr sorts all of the vertex's faces into fans for each face:
    // about 16 units a face there (every face of 4,000 triangles at one vertex, each its own
    // fan, took 10.5 s; of a 'book' of 2,000 pages on one edge 2.8 s)
    if (manyAt >= 0) nonManifold.add(kNonManifoldCost * many, manyAt, many);
    // An n-gon's surface is Bfr's patch tree over all n of its sub-faces, each at the centre
    // of valence n: n^3 (one point of a 300-gon 0.7 s; of a 1,000-gon 18 s and 1 GB; at 3,000
    // its stencil matrix's size overflows: std::length_error)
    const int32_t size = off[f + 1] - off[f];
    if (size > 4) ngons.add(static_cast<double>(size) * size * size, f, size);
  }
  // Bfr 3.5 dereferences a missing edge (Vtr::Level::findEdge, a segmentation fault) building
  // the surface of a face at an interior vertex of two faces with a sharp edge (e.g.
  // catmark_val2_interior's faces 48 and 49): refused before it is asked.
  for (const int32_t f : distinct) {
    for (int32_t c = off[f]; c < off[f + 1]; ++c) {
      const int32_t v = fv[c];
      if (L.GetVertexFaces(v).size() != 2 || L.IsVertexBoundary(v)) continue;
      for (const int32_t e : L.GetVertexEdges(v))
        if (L.GetEdgeSharpness(e) > 0)
          throw TopologyError("backend='opensubdiv': face " + std::to_string(f) +
                              " has vertex " + std::to_string(v) +
                              ", interior, of two faces and a sharp edge, where OpenSubdiv 3.5's "
                              "Bfr crashes (a segmentation fault); use backend='lisse'");
    }
  }
  if (fans.size > kMaxBfrValence)
    throw TopologyError("backend='opensubdiv': vertex " + std::to_string(fans.element) +
                        " is in " + std::to_string(fans.size) +
                        " faces; OpenSubdiv's Bfr needs time and memory growing as the square of "
                        "that for each face there (more than 1000 faces: seconds and a quarter "
                        "of a gigabyte per face); use backend='lisse', linear in the valence");
  if (static_cast<double>(ngons.size) * ngons.size * ngons.size > kMaxBfrWork)
    throw TopologyError("backend='opensubdiv': face " + std::to_string(ngons.element) + " has " +
                        std::to_string(ngons.size) + " corners; OpenSubdiv's Bfr builds an "
                        "n-gon's surface in time growing as n^3 (a 1000-gon: 18 s and a "
                        "gigabyte; 3000 corners overflow its arrays); use backend='lisse', "
                        "linear in n");
  const double work = fans.work + nonManifold.work + ngons.work;
  if (work <= kMaxBfrWork) return;
  const std::string tooLong = ", too long for this request (the faces asked sum to " +
                              std::to_string(static_cast<long long>(work)) + " > 5e7, seconds); ";
  if (ngons.work >= std::max(fans.work, nonManifold.work))
    throw TopologyError("backend='opensubdiv': face " + std::to_string(ngons.element) + " has " +
                        std::to_string(ngons.size) + " corners; OpenSubdiv's Bfr builds an "
                        "n-gon's surface in time growing as n^3" + tooLong +
                        "use backend='lisse', linear in n, or fewer faces");
  if (nonManifold.work >= fans.work)
    throw TopologyError("backend='opensubdiv': vertex " + std::to_string(nonManifold.element) +
                        " is non-manifold, in " + std::to_string(nonManifold.size) +
                        " faces; OpenSubdiv's Bfr sorts them all for each face there" + tooLong +
                        "use backend='lisse', linear in the faces, or fewer faces");
  throw TopologyError("backend='opensubdiv': vertex " + std::to_string(fans.element) + " is in " +
                      std::to_string(fans.size) +
                      " faces; OpenSubdiv's Bfr evaluation there costs about the square of "
                      "that per face" + tooLong +
                      "use backend='lisse', linear in the valence, or fewer faces");
}

// OpenSubdiv 3.5.0 (and 3.6.0, unchanged) gives the second derivatives of a rotated triangular
// sub-patch the wrong sign: Far::internal::EvaluatePatchBasis scales them by
// derivSign * d1Scale * d1Scale where d1Scale = derivSign * 2^depth already holds the sign, so
// -4^depth instead of (-2^depth)^2. Bfr evaluates an irregular Loop face through its patch tree,
// whose middle (rotated) child triangles and their corner children are such sub-patches: there
// duu, duv and dvv all come out negated, exactly (measured against central differences of Bfr's
// first derivatives, which are right, on every loop_* shape: the error is -1 times the value iff
// the sub-patch is rotated). Bfr does not expose the sub-patch, so the sign is recovered:
//  - a location whose sub-triangles are unrotated at every depth down to the deepest one the
//    tree can have (the corner chains, where the irregular Gregory leaves are) needs no change;
//  - elsewhere the leaf is a rotated or unrotated box-spline triangle, smooth across its edges,
//    and one-sided differences of Bfr's first derivatives tell the sign; if they cannot, refuse.
// Checked in a throwaway build that read each location's sub-patch from Bfr's private tree: on
// the 31 loop_* shapes at approximation levels 1, 2 and 10 (random locations and a grid of 153
// per face, corners and edges included) both rules agreed with the sub-patch's rotation at
// every one of 834,000 locations decided by the first and 413,000 by the second, whose cosines
// were all above 0.9995; no Gregory (irregular) leaf was rotated.
class LoopSecondDerivativeSign {
 public:
  explicit LoopSecondDerivativeSign(int approxSmooth, int approxSharp)
      : deepest_(std::max({1, approxSmooth, approxSharp})) {}

  // Negates (duu, duv, dvv) at st where Bfr's sign is wrong; throws if it cannot tell.
  void correct(const Bfr::Surface<double>& surface, const double* patch, int32_t face,
               const double st[2], const double du[3], const double dv[3], double* duu,
               double* duv, double* dvv) const {
    if (surface.IsRegular() || neverRotated(st)) return;  // a regular surface is one depth-0 patch
    double second[9], nX = 0, n1 = 0;
    for (int c = 0; c < 3; ++c) {
      second[c] = duu[c], second[3 + c] = duv[c], second[6 + c] = dvv[c];
      n1 += du[c] * du[c] + dv[c] * dv[c];
    }
    for (const double x : second) nX += x * x;
    nX = std::sqrt(nX), n1 = std::sqrt(n1);
    if (nX <= 1e-6 * n1) return;  // (nearly) flat: either sign is within the differences' noise
    // The step: rounding in the first derivatives is ~1e-16 of them, so ~1e-9 of them over h;
    // the truncation h/2 times the third derivatives, small on leaves down to 2^-10 wide.
    constexpr double h = 1e-7;
    double best = 0;
    for (const double side : {h, -h}) {
      double P[3], uDu[3], uDv[3], vDu[3], vDv[3];
      const double su[2] = {st[0] + side, st[1]}, sv[2] = {st[0], st[1] + side};
      surface.Evaluate(su, patch, 3, P, uDu, uDv);
      surface.Evaluate(sv, patch, 3, P, vDu, vDv);
      double dot = 0, nD = 0;
      for (int c = 0; c < 3; ++c) {
        const double d[3] = {(uDu[c] - du[c]) / side, (vDu[c] - du[c]) / side,
                             (vDv[c] - dv[c]) / side};
        for (int k = 0; k < 3; ++k) dot += second[3 * k + c] * d[k], nD += d[k] * d[k];
      }
      const double cosine = nD > 0 ? dot / (nX * std::sqrt(nD)) : 0.0;
      if (std::fabs(cosine) > std::fabs(best)) best = cosine;
    }
    if (std::fabs(best) < 0.5)
      throw std::invalid_argument(
          "backend='opensubdiv': OpenSubdiv 3.5 returns Loop second derivatives with the wrong "
          "sign on rotated sub-triangles, and at face " + std::to_string(face) + " (" +
          std::to_string(st[0]) + ", " + std::to_string(st[1]) +
          ") differences of its first derivatives cannot tell the sign; use backend='lisse'");
    if (best < 0)
      for (int c = 0; c < 3; ++c) duu[c] = -duu[c], duv[c] = -duv[c], dvv[c] = -dvv[c];
  }

 private:
  // Whether st's sub-triangle is unrotated at every depth 1..deepest_, which is at least the
  // tree's depth (its sharp level, or 1). The quadrant descent of Bfr's PatchTree::FindSubPatch
  // and Far::PatchMap while unrotated: quadrants 1, 2 and 0 are unrotated, the middle rotated.
  bool neverRotated(const double st[2]) const {
    double u = st[0], v = st[1], median = 0.5;
    for (int depth = 1; depth <= deepest_; ++depth, median *= 0.5) {
      if (u >= median) u -= median;
      else if (v >= median) v -= median;
      else if (u + v >= median) return false;
    }
    return true;
  }
  int deepest_;
};

Evaluation evaluateOpenSubdivInFrame(const Mesh& cage, const Options& options, const int32_t* faces,
                                     const double* uv, int64_t n, int derivatives, int approxSmooth,
                                     int approxSharp) {
  if (derivatives < 0 || derivatives > 2)
    throw std::invalid_argument("derivatives: expected 0, 1 or 2, got " + std::to_string(derivatives));
  checkLocations(cage, options, faces, uv, n);
  auto refiner = baseRefiner(cage, options);  // (its own limits first: 32767 faces at a vertex)
  requireBfrSafe(*refiner, cage, faces, n);
  Bfr::RefinerSurfaceFactory<>::Options fo;
  fo.SetApproxLevelSmooth(approxSmooth).SetApproxLevelSharp(approxSharp);
  Bfr::RefinerSurfaceFactory<> factory(*refiner, fo);
  Evaluation out;
  const size_t N = static_cast<size_t>(n);
  out.positions.resize(N * 3);
  if (derivatives >= 1) out.du.resize(N * 3), out.dv.resize(N * 3);
  if (derivatives >= 2) out.duu.resize(N * 3), out.duv.resize(N * 3), out.dvv.resize(N * 3);
  Bfr::Surface<double> surface;
  std::vector<double> patch;
  int32_t current = -1;
  const LoopSecondDerivativeSign loopSign(approxSmooth, approxSharp);
  const double* meshPoints = cage.points().data();
  for (const int64_t at : faceOrder(faces, n)) {
    const size_t i = static_cast<size_t>(at);
    if (faces[i] != current) {
      current = faces[i];
      if (!factory.InitVertexSurface(current, &surface))
        throw std::invalid_argument("faces: face " + std::to_string(current) +
                                    " has no limit surface (a hole)");
      patch.resize(static_cast<size_t>(surface.GetNumPatchPoints()) * 3);
      surface.PreparePatchPoints(meshPoints, 3, patch.data(), 3);
    }
    const double* st = uv + 2 * i;
    double* P = &out.positions[3 * i];
    if (derivatives == 0) {
      surface.Evaluate(st, patch.data(), 3, P);
    } else if (derivatives == 1) {
      surface.Evaluate(st, patch.data(), 3, P, &out.du[3 * i], &out.dv[3 * i]);
    } else {
      surface.Evaluate(st, patch.data(), 3, P, &out.du[3 * i], &out.dv[3 * i], &out.duu[3 * i],
                       &out.duv[3 * i], &out.dvv[3 * i]);
      if (options.scheme == Scheme::Loop)
        loopSign.correct(surface, patch.data(), current, st, &out.du[3 * i], &out.dv[3 * i],
                         &out.duu[3 * i], &out.duv[3 * i], &out.dvv[3 * i]);
    }
  }
  return out;
}

}  // namespace

FaceVaryingLevel refineFaceVaryingOpenSubdiv(const Mesh& cage, const Options& options, int level,
                                             const std::vector<double>& values, int width,
                                             const std::vector<int32_t>& indices) {
  if (width <= 0 || values.size() % width)
    throw std::invalid_argument("values: expected #T by width values");
  const int32_t numValues = static_cast<int32_t>(values.size() / width);
  if (static_cast<int64_t>(indices.size()) != cage.numCorners())
    throw std::invalid_argument("indices: expected one per face corner (" +
                                std::to_string(cage.numCorners()) + "), got " +
                                std::to_string(indices.size()));
  for (size_t c = 0; c < indices.size(); ++c)
    if (indices[c] < 0 || indices[c] >= numValues)
      throw std::invalid_argument("indices: corner " + std::to_string(c) + " refers to value " +
                                  std::to_string(indices[c]) + ", outside 0.." +
                                  std::to_string(numValues - 1));
  auto refiner = baseRefiner(cage, options, numValues, indices.data());
  refineUniform(*refiner, level);
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  std::vector<double> data = values;
  for (int l = 1; l <= level; ++l) {
    std::vector<double> next(static_cast<size_t>(refiner->GetLevel(l).GetNumFVarValues(0)) * width);
    Rows src{data.data(), width}, dst{next.data(), width};
    primvar.InterpolateFaceVarying(l, src, dst, 0);
    data.swap(next);
  }
  FaceVaryingLevel out;
  out.values = std::move(data);
  const Far::TopologyLevel& last = refiner->GetLevel(level);
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    auto fv = last.GetFaceFVarValues(f, 0);
    for (int k = 0; k < fv.size(); ++k) out.indices.push_back(fv[k]);
  }
  return out;
}

std::vector<double> evaluateFaceVaryingOpenSubdiv(const Mesh& cage, const Options& options,
                                                  const std::vector<double>& values, int width,
                                                  const std::vector<int32_t>& indices,
                                                  const int32_t* faces, const double* uv,
                                                  int64_t n, int approxSmooth, int approxSharp) {
  if (width <= 0 || values.size() % width)
    throw std::invalid_argument("values: expected #T by width values");
  if (static_cast<int64_t>(indices.size()) != cage.numCorners())
    throw std::invalid_argument("indices: expected one per face corner");
  const int32_t numValues = static_cast<int32_t>(values.size() / width);
  for (size_t c = 0; c < indices.size(); ++c)
    if (indices[c] < 0 || indices[c] >= numValues)
      throw std::invalid_argument("indices: corner " + std::to_string(c) + " is out of range");
  checkLocations(cage, options, faces, uv, n);
  auto refiner = baseRefiner(cage, options, numValues, indices.data());
  requireBfrSafe(*refiner, cage, faces, n);
  Bfr::RefinerSurfaceFactory<>::Options fo;
  fo.SetApproxLevelSmooth(approxSmooth).SetApproxLevelSharp(approxSharp);
  Bfr::RefinerSurfaceFactory<> factory(*refiner, fo);
  std::vector<double> out(static_cast<size_t>(n) * width);
  Bfr::Surface<double> surface;
  std::vector<double> patch;
  int32_t current = -1;
  for (const int64_t i : faceOrder(faces, n)) {
    if (faces[i] != current) {
      current = faces[i];
      if (!factory.InitFaceVaryingSurface(current, &surface, 0))
        throw std::invalid_argument("faces: face " + std::to_string(current) +
                                    " has no face-varying limit surface (a hole)");
      patch.resize(static_cast<size_t>(surface.GetNumPatchPoints()) * width);
      surface.PreparePatchPoints(values.data(), width, patch.data(), width);
    }
    surface.Evaluate(uv + 2 * i, patch.data(), width, &out[static_cast<size_t>(i) * width]);
  }
  return out;
}

LimitPoints limitPointsOpenSubdiv(const Mesh& cage, const Options& options, int level) {
  return detail::inUnitFrame(cage, [&](const Mesh& c) { return limitPointsOpenSubdivInFrame(c, options, level); });
}

Evaluation evaluateOpenSubdiv(const Mesh& cage, const Options& options, const int32_t* faces,
                              const double* uv, int64_t n, int derivatives, int approxSmooth,
                              int approxSharp) {
  return detail::inUnitFrame(cage, [&](const Mesh& c) {
    return evaluateOpenSubdivInFrame(c, options, faces, uv, n, derivatives, approxSmooth, approxSharp);
  });
}

}  // namespace lisse::limit
