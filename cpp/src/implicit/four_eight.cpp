// Implicit curves on an adaptive 4-8 mesh (conforming longest-edge bisection), marching
// triangles on its leaves.
#include <algorithm>
#include <stdexcept>
#include <utility>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"
#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/eval.hpp"
#include "polylines.hpp"

namespace lisse::implicit {
namespace {

// A right triangle of the lattice: apex (the right angle), left and right ends of its
// hypotenuse; neighbours across the left leg, the right leg and the hypotenuse (-1: none).
struct Tri {
  int32_t a[2], l[2], r[2];
  int32_t kids = -1;  // the two children are kids and kids + 1
  int32_t ln = -1, rn = -1, bn = -1;
  int32_t level = 0;
};

class FourEightMesh {
 public:
  explicit FourEightMesh(int32_t n) {
    add({0, 0}, {n, 0}, {0, n}, 0);
    add({n, n}, {0, n}, {n, 0}, 0);
    tris_[0].bn = 1, tris_[1].bn = 0;
    pending_ = {0, 1};
  }
  std::vector<Tri>& tris() { return tris_; }
  std::vector<int32_t> takePending() { return std::exchange(pending_, {}); }

  // Bisects t at the midpoint of its hypotenuse; the hypotenuse neighbour is bisected too (first
  // its own hypotenuse neighbour if that is coarser), so the mesh stays conforming. The forced
  // chain climbs one level per call: recursion depth <= the levels of the mesh.
  void split(int32_t t) {
    if (tris_[t].kids >= 0) return;
    if (tris_[t].bn >= 0 && tris_[tris_[t].bn].bn != t) split(tris_[t].bn);
    const Tri p = tris_[t];
    const int32_t m[2] = {(p.l[0] + p.r[0]) / 2, (p.l[1] + p.r[1]) / 2};
    const int32_t lc = add(m, p.a, p.l, p.level + 1);
    const int32_t rc = add(m, p.r, p.a, p.level + 1);
    tris_[t].kids = lc;
    tris_[lc].bn = p.ln, tris_[lc].ln = rc;
    tris_[rc].bn = p.rn, tris_[rc].rn = lc;
    replace(p.ln, t, lc);
    replace(p.rn, t, rc);
    if (p.bn >= 0) {
      const int32_t B = p.bn;
      if (tris_[B].kids >= 0) {
        const int32_t blc = tris_[B].kids, brc = blc + 1;
        tris_[blc].rn = rc, tris_[brc].ln = lc;
        tris_[lc].rn = brc, tris_[rc].ln = blc;
      } else {
        split(B);
      }
    }
    pending_.push_back(lc);
    pending_.push_back(rc);
  }

 private:
  int32_t add(const int32_t* a, const int32_t* l, const int32_t* r, int32_t level) {
    Tri q;
    std::copy(a, a + 2, q.a), std::copy(l, l + 2, q.l), std::copy(r, r + 2, q.r);
    q.level = level;
    tris_.push_back(q);
    return static_cast<int32_t>(tris_.size() - 1);
  }
  void add(std::initializer_list<int32_t> a, std::initializer_list<int32_t> l,
           std::initializer_list<int32_t> r, int32_t level) {
    add(a.begin(), l.begin(), r.begin(), level);
  }
  void replace(int32_t nb, int32_t from, int32_t to) {
    if (nb < 0) return;
    Tri& q = tris_[nb];
    if (q.bn == from) q.bn = to;
    else if (q.ln == from) q.ln = to;
    else if (q.rn == from) q.rn = to;
  }
  std::vector<Tri> tris_;
  std::vector<int32_t> pending_;
};

}  // namespace

CurveResult fourEightCurve(const Tape& tape, const double box[4], const CurveOptions& o) {
  if (tape.dims() != 2) throw std::invalid_argument("f: a curve needs a function of 2 variables");
  if (o.depth < 0 || o.depth > 16) throw std::invalid_argument("depth: expected 0..16");
  const int32_t N = int32_t(1) << o.depth;
  const int maxLevel = 2 * o.depth;
  const auto X = [&](int64_t i) { return lattice(box[0], box[1], i, N); };
  const auto Y = [&](int64_t j) { return lattice(box[2], box[3], j, N); };
  CurveResult res;
  CurveStats& st = res.stats;
  st.rootTape = static_cast<int64_t>(tape.size());
  // flags (kNowhere) only for an f that may be NaN throughout some box
  const double boxLo[2] = {box[0], box[2]}, boxHi[2] = {box[1], box[3]};
  const bool flagged = mayBeNowhere(tape, boxLo, boxHi);
  FourEightMesh mesh(N);
  std::vector<Tri>& T = mesh.tris();
  const int64_t limit = core::memoryLimit();
  for (std::vector<int32_t> batch = mesh.takePending(); !batch.empty();
       batch = mesh.takePending()) {
    core::pollInterrupt();
    batch.erase(std::remove_if(batch.begin(), batch.end(),
                               [&](int32_t t) {
                                 return T[t].kids >= 0 || T[t].level >= maxLevel;
                               }),
                batch.end());
    const size_t n = batch.size();
    if (!n) continue;
    // every triangle of the batch may split, with as many forced splits: 4 new per triangle
    core::checkMemory(
        core::saturatingMul(core::saturatingAdd(static_cast<int64_t>(T.size()),
                                                4 * static_cast<int64_t>(n)),
                            2 * static_cast<int64_t>(sizeof(Tri))),
        "depth: the 4-8 mesh of " + std::to_string(T.size()) + " triangles",
        "; use a lower depth", limit);
    std::vector<double> lo(2 * n), hi(2 * n), rlo(n), rhi(n);
    for (size_t q = 0; q < n; ++q) {
      const Tri& t = T[batch[q]];
      lo[2 * q] = X(std::min({t.a[0], t.l[0], t.r[0]}));
      hi[2 * q] = X(std::max({t.a[0], t.l[0], t.r[0]}));
      lo[2 * q + 1] = Y(std::min({t.a[1], t.l[1], t.r[1]}));
      hi[2 * q + 1] = Y(std::max({t.a[1], t.l[1], t.r[1]}));
    }
    core::progressAddTotal(static_cast<int64_t>(n));
    std::vector<uint8_t> flags(flagged ? n : 0, 0);
    enclose(tape, lo.data(), hi.data(), n, o.oracle, rlo.data(), rhi.data(), nullptr, true,
            flagged ? flags.data() : nullptr);
    core::progressAdvance(static_cast<int64_t>(n));
    st.oracleEvals += static_cast<int64_t>(n);
    if (o.oracle == Oracle::Interval || (o.oracle == Oracle::Affine && flagged))
      st.intervalEvals += static_cast<int64_t>(n);  // (affine: the flags' interval pass)
    if (o.oracle == Oracle::Affine) st.affineEvals += static_cast<int64_t>(n);
    // (a triangle whose box is nowhere defined holds no curve: not split past level 4)
    for (size_t q = 0; q < n; ++q)
      if (T[batch[q]].level < 4 ||
          (rlo[q] <= 0 && 0 <= rhi[q] && !(flagged && (flags[q] & kNowhere))))
        mesh.split(batch[q]);
  }
  st.nodes = static_cast<int64_t>(T.size());

  // The leaves' corners, each evaluated once (keys in x-major order).
  std::vector<int32_t> leaves;
  for (int32_t t = 0; t < static_cast<int32_t>(T.size()); ++t)
    if (T[t].kids < 0) leaves.push_back(t);
  // Each corner's id is its key's rank. Where the lattice is small beside the leaves (up to 16
  // entries per corner) the ranks come from a scan of a dense table, else from the sorted keys;
  // a binary search per corner was 45 % of the call at depth 8, sorting the corners then 30 %.
  const uint64_t side = static_cast<uint64_t>(N) + 1;
  const auto key = [&](const int32_t* p) { return uint64_t(p[0]) * side + uint64_t(p[1]); };
  const size_t nc = 3 * leaves.size();
  std::vector<uint64_t> keys;
  std::vector<int32_t> cornerId(nc);
  if (side * side <= 16 * static_cast<uint64_t>(nc)) {
    std::vector<int32_t> rank(side * side, -1);
    for (int32_t t : leaves)
      for (const int32_t* p : {T[t].a, T[t].l, T[t].r}) rank[key(p)] = 0;
    for (uint64_t k = 0; k < rank.size(); ++k)
      if (rank[k] == 0) rank[k] = static_cast<int32_t>(keys.size()), keys.push_back(k);
    for (size_t j = 0; j < leaves.size(); ++j) {
      const Tri& t = T[leaves[j]];
      cornerId[3 * j] = rank[key(t.a)], cornerId[3 * j + 1] = rank[key(t.l)],
      cornerId[3 * j + 2] = rank[key(t.r)];
    }
  } else {
    std::vector<std::pair<uint64_t, int32_t>> corners;  // (key, 3 * leaf + corner)
    corners.reserve(nc);
    for (size_t j = 0; j < leaves.size(); ++j) {
      const Tri& t = T[leaves[j]];
      int32_t c = static_cast<int32_t>(3 * j);
      for (const int32_t* p : {t.a, t.l, t.r}) corners.push_back({key(p), c++});
    }
    std::sort(corners.begin(), corners.end());
    for (const auto& [k, c] : corners) {
      if (keys.empty() || keys.back() != k) keys.push_back(k);
      cornerId[c] = static_cast<int32_t>(keys.size() - 1);
    }
  }
  std::vector<double> P(2 * keys.size()), fv(keys.size());
  for (size_t i = 0; i < keys.size(); ++i)
    P[2 * i] = X(int64_t(keys[i] / side)), P[2 * i + 1] = Y(int64_t(keys[i] % side));
  core::pollInterrupt();
  evalPoints(tape, P.data(), keys.size(), fv.data());
  st.pointEvals += static_cast<int64_t>(keys.size());

  // Marching triangles: a leaf with two sign changes holds one segment, from the edge leaving
  // the negative side to the edge entering it (counter-clockwise).
  std::vector<std::pair<uint64_t, uint64_t>> segEdges;
  const uint64_t V0 = keys.size();
  for (size_t j = 0; j < leaves.size(); ++j) {
    const int32_t* ids = &cornerId[3 * j];
    const double v[3] = {fv[ids[0]], fv[ids[1]], fv[ids[2]]};
    if (detail::hasNaN(v)) continue;  // f undefined at a corner: no segment
    uint64_t cross[2];
    bool leaving[2];
    int k = 0;
    for (int c = 0; c < 3; ++c) {
      const int32_t u = ids[c], w = ids[(c + 1) % 3];
      const bool nu = fv[u] < 0, nw = fv[w] < 0;
      if (nu != nw && k < 2)
        cross[k] = uint64_t(std::min(u, w)) * V0 + uint64_t(std::max(u, w)), leaving[k++] = nu;
    }
    if (k == 2) segEdges.push_back(leaving[0] ? std::pair{cross[0], cross[1]}
                                              : std::pair{cross[1], cross[0]});
  }
  std::vector<uint64_t> edges;
  edges.reserve(2 * segEdges.size());
  for (const auto& [a, b] : segEdges) edges.push_back(a), edges.push_back(b);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  const auto vertexOf = [&](uint64_t e) {
    return static_cast<int32_t>(std::lower_bound(edges.begin(), edges.end(), e) - edges.begin());
  };
  const size_t V = edges.size();
  std::vector<double> pa(2 * V), pb(2 * V), fa(V), fb(V);
  for (size_t q = 0; q < V; ++q) {
    const uint64_t u = edges[q] / V0, w = edges[q] % V0;
    pa[2 * q] = P[2 * u], pa[2 * q + 1] = P[2 * u + 1], fa[q] = fv[u];
    pb[2 * q] = P[2 * w], pb[2 * q + 1] = P[2 * w + 1], fb[q] = fv[w];
  }
  res.vertices.resize(2 * V);
  detail::locateCrossings(tape, o.locate, o.tolerance, std::move(pa), std::move(pb),
                          std::move(fa), std::move(fb), res.vertices.data(), &st.pointEvals);
  std::vector<std::pair<int32_t, int32_t>> segs;
  segs.reserve(segEdges.size());
  for (const auto& [a, b] : segEdges) segs.push_back({vertexOf(a), vertexOf(b)});
  detail::chainSegments(segs, V, res);

  // The leaves as triangles and their bounding boxes (class undecided: no oracle proved them).
  res.triangles.reserve(6 * leaves.size());
  res.cells.reserve(4 * leaves.size());
  for (int32_t t : leaves) {
    const Tri& q = T[t];
    for (const int32_t* p : {q.a, q.l, q.r}) res.triangles.push_back(X(p[0])), res.triangles.push_back(Y(p[1]));
    res.cells.insert(res.cells.end(), {X(std::min({q.a[0], q.l[0], q.r[0]})),
                                       X(std::max({q.a[0], q.l[0], q.r[0]})),
                                       Y(std::min({q.a[1], q.l[1], q.r[1]})),
                                       Y(std::max({q.a[1], q.l[1], q.r[1]}))});
    res.cellLevel.push_back(q.level);
  }
  res.cellClass.assign(leaves.size(), kUndecided);
  st.leaves = static_cast<int64_t>(leaves.size());
  st.undecidedCells = st.leaves;
  return res;
}

}  // namespace lisse::implicit
