// Limit points: Sdc's limit masks (catmarkScheme.h / loopScheme.h limit and tangent masks, as
// PrimvarRefiner::limit applies them) on our own refined level. Also the (face, u, v) checks.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/limit/limit.hpp"
#include "limit/unit_frame.hpp"
#include "limit/masks.hpp"
#include <tbb/parallel_for.h>

#include "subdiv/interpolate.hpp"
#include "lisse/subdiv/plan.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/rules.hpp"
#include "subdiv/topology.hpp"

namespace lisse::limit {

using subdiv::Level;
using subdiv::Options;
using subdiv::Scheme;
namespace rules = subdiv::rules;

void limitMasks(const Level& L, Scheme scheme, int32_t v, std::vector<int32_t>& edges,
                std::vector<int32_t>& corners, VertexLimitMask& m) {
  edges.clear();
  corners.clear();
  subdiv::vertexEdges(L, v, edges, &corners);
  const int ne = static_cast<int>(edges.size());
  const int nf = static_cast<int>(corners.size());  // non-manifold: Vtr's vertex-face order
  m.edgeVerts.resize(ne);
  for (int i = 0; i < ne; ++i) {
    const int32_t e = edges[i];
    m.edgeVerts[i] = L.edgeVerts[2 * e] == v ? L.edgeVerts[2 * e + 1] : L.edgeVerts[2 * e];
  }
  m.faceVerts.resize(nf);
  for (int i = 0; i < nf; ++i) m.faceVerts[i] = L.cornerVert[L.next(L.next(corners[i]))];
  auto zero = [&](std::vector<double>& w, int k) { w.assign(k, 0.0); };
  zero(m.pe, ne), zero(m.pf, nf), zero(m.t1e, ne), zero(m.t1f, nf), zero(m.t2e, ne),
      zero(m.t2f, nf);
  m.pv = 1, m.t1v = 0, m.t2v = 0;
  if (ne == 0) return;  // isolated: the point itself, no tangents (as Far)
  const bool loop = scheme == Scheme::Loop;
  const uint8_t rule = L.vertRule[v];
  auto corner = [&]() {
    const double s = loop ? 3.0 : 1.0;
    m.pv = 1;
    m.t1v = -s, m.t2v = -s;
    m.t1e[0] = s;
    if (ne > 1) m.t2e[1] = s;
  };
  if (rule == rules::kRuleSmooth || rule == rules::kRuleDart) {
    const int n = nf;
    if (!loop) {
      if (n == 2) return corner();
      if (n == 4) {
        m.pv = 4.0 / 9.0;
        for (int i = 0; i < 4; ++i) m.pe[i] = 1.0 / 9.0, m.pf[i] = 1.0 / 36.0;
        const double e1[4] = {4, 0, -4, 0}, f1[4] = {1, -1, -1, 1};
        const double e2[4] = {0, 4, 0, -4}, f2[4] = {1, 1, -1, -1};
        for (int i = 0; i < 4; ++i)
          m.t1e[i] = e1[i], m.t1f[i] = f1[i], m.t2e[i] = e2[i], m.t2f[i] = f2[i];
      } else {
        const double N = n;
        const double fw = 1.0 / (N * (N + 5.0)), ew = 4.0 * fw;
        m.pv = 1.0 - N * (ew + fw);
        for (int i = 0; i < n; ++i) m.pe[i] = ew, m.pf[i] = fw;
        const double theta = 2.0 * M_PI / N;
        const double c = std::cos(theta), ch = std::cos(theta * 0.5);
        const double lambda = 5.0 / 16.0 + 1.0 / 16.0 * (c + ch * std::sqrt(2.0 * (9.0 + c)));
        const double fs = 1.0 / (4.0 * lambda - 1.0);
        for (int i = 0; i < n; ++i) {
          const double ci = std::cos(i * theta), ci1 = std::cos((i + 1) * theta);
          m.t1e[i] = 4.0 * ci;
          m.t1f[i] = fs * (ci + ci1);
        }
        m.t2e[0] = m.t1e[n - 1], m.t2f[0] = m.t1f[n - 1];
        for (int i = 1; i < n; ++i) m.t2e[i] = m.t1e[i - 1], m.t2f[i] = m.t1f[i - 1];
      }
    } else {
      if (n == 6) {
        m.pv = 0.5;
        const double r = 0.5 * 1.73205080756887729352;
        const double e1[6] = {1, 0.5, -0.5, -1, -0.5, 0.5}, e2[6] = {0, r, r, 0, -r, -r};
        for (int i = 0; i < 6; ++i) m.pe[i] = 1.0 / 12.0, m.t1e[i] = e1[i], m.t2e[i] = e2[i];
      } else {
        const double N = n, inv = 1.0 / N, c = std::cos(M_PI * 2.0 * inv);
        const double beta = 0.25 * c + 0.375, gamma = (0.625 - beta * beta) * inv;
        const double ew = 1.0 / (N + 3.0 / (8.0 * gamma));
        m.pv = 1.0 - ew * N;
        const double alpha = 2.0 * M_PI / N;
        for (int i = 0; i < n; ++i)
          m.pe[i] = ew, m.t1e[i] = std::cos(alpha * i), m.t2e[i] = std::sin(alpha * i);
      }
      m.pf.assign(nf, 0.0), m.t1f.assign(nf, 0.0), m.t2f.assign(nf, 0.0);
    }
    return;
  }
  if (rule == rules::kRuleCrease) {
    int a = 0, b = ne - 1;
    while (!rules::isSharp(L.edgeSharpness[edges[a]])) ++a;
    while (!rules::isSharp(L.edgeSharpness[edges[b]])) --b;
    m.pv = 2.0 / 3.0;
    m.pe[a] = 1.0 / 6.0, m.pe[b] = 1.0 / 6.0;
    const int interior = b - a - 1;
    if (!loop) {
      m.t1e[a] = 0.5, m.t1e[b] = -0.5;
      if (interior == 1) {
        m.t2v = -4.0 / 6.0;
        m.t2e[a] = -1.0 / 6.0, m.t2e[a + 1] = 4.0 / 6.0, m.t2e[b] = -1.0 / 6.0;
        m.t2f[a] = 1.0 / 6.0, m.t2f[a + 1] = 1.0 / 6.0;
      } else if (interior > 1) {
        const double k = interior + 1, theta = M_PI / k;
        const double c = std::cos(theta), s = std::sin(theta);
        const double denom = 1.0 / (k * (3.0 + c)), R = (c + 1.0) / s;
        m.t2v = 4.0 * R * (c - 1.0) * denom;
        m.t2e[a] = m.t2e[b] = -R * (1.0 + 2.0 * c) * denom;
        m.t2f[a] = s * denom;
        double si, si1 = s;
        for (int i = 1; i < k; ++i) {
          si = si1;
          si1 = std::sin((i + 1) * theta);
          m.t2e[a + i] = 4.0 * si * denom;
          m.t2f[a + i] = (si + si1) * denom;
        }
      } else {
        m.t2v = -6.0;
        m.t2e[a] = 3.0, m.t2e[b] = 3.0;
      }
      for (int i = b; i < nf; ++i) m.t2f[i] = 0.0;
    } else {
      m.t1e[a] = 1.5, m.t1e[b] = -1.5;
      if (interior == 2) {
        const double r3 = 1.73205080756887729352;
        m.t2v = -r3;
        m.t2e[a] = m.t2e[b] = -r3 * 0.5;
        m.t2e[a + 1] = m.t2e[a + 2] = r3;
      } else if (interior > 2) {
        const double theta = M_PI / (interior + 1);
        m.t2e[a] = m.t2e[b] = -3.0 * std::sin(theta);
        const double ec = -3.0 * 2.0 * (std::cos(theta) - 1.0);
        for (int i = 1; i <= interior; ++i) m.t2e[a + i] = ec * std::sin(i * theta);
      } else if (interior == 1) {
        m.t2v = -3.0;
        m.t2e[a + 1] = 3.0;
      } else {
        m.t2v = -6.0;
        m.t2e[a] = 3.0, m.t2e[b] = 3.0;
      }
    }
    return;
  }
  corner();
}

void applyMask(const VertexLimitMask& m, int32_t v, const double* pts, double* P, double* T1,
               double* T2) {
  for (int k = 0; k < 3; ++k) {
    double p = 0, t1 = 0, t2 = 0;
    for (size_t i = 0; i < m.faceVerts.size(); ++i) {
      const double x = pts[3 * m.faceVerts[i] + k];
      p += m.pf[i] * x, t1 += m.t1f[i] * x, t2 += m.t2f[i] * x;
    }
    for (size_t i = 0; i < m.edgeVerts.size(); ++i) {
      const double x = pts[3 * m.edgeVerts[i] + k];
      p += m.pe[i] * x, t1 += m.t1e[i] * x, t2 += m.t2e[i] * x;
    }
    const double x = pts[3 * v + k];
    p += m.pv * x, t1 += m.t1v * x, t2 += m.t2v * x;
    P[k] = p;
    if (T1) T1[k] = t1;
    if (T2) T2[k] = t2;
  }
}

namespace {

// Catmull-Clark's smooth interior vertex of valence 4 (all four faces present): Sdc's closed-form
// masks, position 4/9 v + 1/9 sum(e) + 1/36 sum(f), tangents 4 (e0 - e2) + (f0 - f1 - f2 + f3)
// and 4 (e1 - e3) + (f0 + f1 - f2 - f3), in the ring order of vertexEdges. False elsewhere.
inline bool smoothQuadRegular(const Level& L, int32_t v, const double* pts, double* P, double* T1,
                              double* T2) {
  const uint8_t rule = L.vertRule[v];
  if (rule != rules::kRuleSmooth && rule != rules::kRuleDart) return false;
  const int32_t start = L.vertCorner[v];
  if (start < 0) return false;
  int32_t c[4];
  int32_t cc = start;
  for (int k = 0; k < 4; ++k) {
    c[k] = cc;
    const int32_t t = L.cornerTwin[L.prev(cc)];
    if (t < 0) return false;
    cc = t;
    if (cc == start && k < 3) return false;
  }
  if (cc != start) return false;
  const double* e[4];
  const double* f[4];
  for (int k = 0; k < 4; ++k) {
    const int32_t n1 = L.next(c[k]);
    e[k] = pts + 3 * static_cast<size_t>(L.cornerVert[n1]);
    f[k] = pts + 3 * static_cast<size_t>(L.cornerVert[L.next(n1)]);
  }
  const double* x = pts + 3 * static_cast<size_t>(v);
  for (int d = 0; d < 3; ++d) {
    const double fs = f[0][d] + f[1][d] + f[2][d] + f[3][d];
    const double es = e[0][d] + e[1][d] + e[2][d] + e[3][d];
    P[d] = (4.0 / 9.0) * x[d] + (1.0 / 9.0) * es + (1.0 / 36.0) * fs;
    T1[d] = 4.0 * (e[0][d] - e[2][d]) + (f[0][d] - f[1][d] - f[2][d] + f[3][d]);
    T2[d] = 4.0 * (e[1][d] - e[3][d]) + (f[0][d] + f[1][d] - f[2][d] - f[3][d]);
  }
  return true;
}

// Far's Level::_maxValence of a base level: the largest face, vertex-face and vertex-edge count
// (degenerate edges twice), and its largest edge-face count (kept by every child level).
void farMaxValence(const Level& L, int& maxValence, int& maxEdgeFaces) {
  std::vector<int32_t> vertEdges(L.numVertices, 0), vertFaces(L.numVertices, 0),
      edgeFaces(L.numEdges, 0);
  for (int32_t e = 0; e < L.numEdges; ++e) ++vertEdges[L.edgeVerts[2 * e]], ++vertEdges[L.edgeVerts[2 * e + 1]];
  for (int64_t c = 0; c < L.numCorners(); ++c)
    ++vertFaces[L.cornerVert[c]], ++edgeFaces[L.edgeOf(static_cast<int32_t>(c))];
  maxValence = 0;
  for (int32_t f = 0; f < L.numFaces; ++f) maxValence = std::max(maxValence, L.faceLength(f));
  for (int32_t v = 0; v < L.numVertices; ++v)
    maxValence = std::max({maxValence, vertEdges[v], vertFaces[v]});
  maxEdgeFaces = 0;
  for (int32_t n : edgeFaces) maxEdgeFaces = std::max(maxEdgeFaces, n);
}

// OpenSubdiv 3.5's PrimvarRefiner::limit keeps the three masks (position, tan1, tan2) in one
// buffer of 1 + 2 * maxValence weights each, where a refined level's maxValence (Refinement:
// max(parent, 4, 2 + maxEdgeFaces)) does not count vertex faces. The child of a non-manifold
// edge with k faces has 2k faces, so its Catmull-Clark crease tangent mask can have more face
// weights than fit: tan1's face weights from index maxValence on share memory with tan2's
// vertex, edge and face weights, which are written after them and so are what Far applies.
// Reproduced here so that our limit equals the installed Far bit for bit in the mask.
void applyFarMaskOverlap(VertexLimitMask& m, int maxValence) {
  const int nf = static_cast<int>(m.t1f.size()), ne = static_cast<int>(m.t2e.size());
  for (int i = maxValence; i < nf; ++i) {
    const int off = i - maxValence;
    m.t1f[i] = off == 0                   ? m.t2v
               : off - 1 < ne             ? m.t2e[off - 1]
               : off - 1 < maxValence     ? 0.0
                                          : m.t2f[off - 1 - maxValence];
  }
}

LimitPoints limitPointsInFrame(const Mesh& cage, const Options& options, int level) {
  if (level < 0) throw std::invalid_argument("level: expected >= 0, got " + std::to_string(level));
  subdiv::checkRequest(cage, options, level, 0);
  // Refine full levels with our kernel (not a base level rebuilt from the output mesh): a refined
  // level keeps Vtr's vertex-face order (where each ring starts), so the tangent pair is Far's.
  Level L = subdiv::buildBaseLevel(cage, options);
  int maxValence = 0, maxEdgeFaces = 0;
  const bool overlap = options.scheme == Scheme::CatmullClark && !L.nonManifoldVerts.empty();
  if (overlap) farMaxValence(L, maxValence, maxEdgeFaces);
  std::vector<double> pts = cage.points();
  for (int l = 0; l < level; ++l) {
    if (overlap) maxValence = std::max({maxValence, 4, 2 + maxEdgeFaces});
    std::vector<double> next;
    Level C = subdiv::refineLevel(L, options, false, &next, 3);
    subdiv::interpolate(L, C, options, pts.data(), next.data(), 3);
    L = std::move(C);
    pts.swap(next);
  }
  const int32_t nv = L.numVertices;
  LimitPoints out;
  out.positions.assign(static_cast<size_t>(nv) * 3, 0.0);
  out.du.assign(out.positions.size(), 0.0);
  out.dv.assign(out.positions.size(), 0.0);
  if (options.scheme == Scheme::Bilinear) {
    out.positions = pts;
    return out;
  }
  const bool catmark = options.scheme == Scheme::CatmullClark;
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, nv, 4096),
                    [&](const tbb::blocked_range<int32_t>& r) {
                      std::vector<int32_t> edges, corners;
                      VertexLimitMask m;
                      for (int32_t v = r.begin(); v < r.end(); ++v) {
                        if (catmark && smoothQuadRegular(L, v, pts.data(), &out.positions[3 * v],
                                                         &out.du[3 * v], &out.dv[3 * v]))
                          continue;
                        limitMasks(L, options.scheme, v, edges, corners, m);
                        if (overlap && static_cast<int>(m.t1f.size()) > maxValence &&
                            L.vertRule[v] == rules::kRuleCrease)
                          applyFarMaskOverlap(m, maxValence);
                        applyMask(m, v, pts.data(), &out.positions[3 * v], &out.du[3 * v],
                                  &out.dv[3 * v]);
                      }
                    });
  return out;
}

}  // namespace

int subfaceGrid(int n) {
  int d = static_cast<int>(std::sqrt(static_cast<double>(n)));
  while (d * d < n) ++d;
  return d;
}

std::vector<uint8_t> unevaluableFaces(const Mesh& cage, const Options& options) {
  const int32_t nf = cage.numFaces();
  std::vector<uint8_t> bad(nf, 0);
  const auto& holes = cage.holes();
  for (int32_t f = 0; f < nf && !holes.empty(); ++f) bad[f] = holes[f] != 0;
  if (options.boundary != Boundary::None || options.scheme == Scheme::Bilinear) return bad;
  // Far's boundary "none": faces at a boundary vertex with a boundary edge that the user did
  // not sharpen to infinity become holes.
  const auto& fe = cage.faceEdges();
  const auto& ev = cage.edgeVertices();
  const auto& es = cage.edgeSharpness();
  std::vector<int32_t> count(cage.numEdges(), 0);
  for (int32_t e : fe) ++count[e];
  std::vector<uint8_t> vbad(cage.numVertices(), 0);
  for (int32_t e = 0; e < cage.numEdges(); ++e)
    if (count[e] == 1 && !(es.size() && es[e] >= 10.0)) vbad[ev[2 * e]] = vbad[ev[2 * e + 1]] = 1;
  const auto& off = cage.faceOffsets();
  const auto& fv = cage.faceVertices();
  for (int32_t f = 0; f < nf; ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c)
      if (vbad[fv[c]]) bad[f] = 1;
  return bad;
}

void checkLocations(const Mesh& cage, const Options& options, const int32_t* faces,
                    const double* uv, int64_t n) {
  const int32_t nf = cage.numFaces();
  const auto bad = unevaluableFaces(cage, options);
  const auto& sizes = cage.faceSizes();
  for (int64_t i = 0; i < n; ++i) {
    const int32_t f = faces[i];
    if (f < 0 || f >= nf)
      throw std::invalid_argument("faces: index " + std::to_string(f) + " at position " +
                                  std::to_string(i) + " is out of range 0.." +
                                  std::to_string(nf - 1));
    if (bad[f])
      throw std::invalid_argument("faces: face " + std::to_string(f) + " (position " +
                                  std::to_string(i) + ") is a hole: it has no limit surface");
    const double u = uv[2 * i], v = uv[2 * i + 1];
    bool ok = std::isfinite(u) && std::isfinite(v) && u >= 0 && v >= 0;
    const int size = sizes[f];
    if (ok) {
      if (options.scheme == Scheme::Loop || (options.scheme != Scheme::CatmullClark && size == 3 && false)) {
        ok = u + v <= 1.0;
      } else if (size == 4) {
        ok = u <= 1.0 && v <= 1.0;
      } else {
        const int d = subfaceGrid(size);
        const int c = std::min(static_cast<int>(std::floor(u)), d), r = static_cast<int>(std::floor(v));
        const int sub = r * d + c;
        const double fu = u - c, fv = v - r;
        // the last tile edge (u = c + 1/2) belongs to sub-face c
        ok = sub < size && c < d && fu <= 0.5 && fv <= 0.5;
      }
    }
    if (!ok)
      throw std::invalid_argument("uv: (" + std::to_string(u) + ", " + std::to_string(v) +
                                  ") at position " + std::to_string(i) +
                                  " is outside the domain of face " + std::to_string(f) + " (" +
                                  std::to_string(size) + " vertices)");
  }
}

LimitPoints limitPoints(const Mesh& cage, const Options& options, int level) {
  return detail::inUnitFrame(cage, [&](const Mesh& c) { return limitPointsInFrame(c, options, level); });
}

}  // namespace lisse::limit
