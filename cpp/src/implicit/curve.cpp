// Curve and region enumeration on a quadtree over the finest lattice.
#include <algorithm>
#include <climits>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <unordered_map>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"
#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/eval.hpp"
#include "polylines.hpp"

namespace lisse::implicit {
namespace {

// Memory estimates: the uniform method holds per finest cell a grid value (8 bytes), 4/3 nodes
// (24 bytes each), its place in two frontiers (8) and its leaf output (box, class, level, df
// symbol: 38); the adaptive ones per node the node, its frontier entry, a leaf's output and a
// corner value in the hash map (about 40 bytes with the map's overhead).
constexpr int64_t kUniformBytesPerCell = 8 + 32 + 8 + 38;
constexpr int64_t kAdaptiveBytesPerNode = 24 + 8 + 38 + 40;

struct Node {
  int32_t level, i, j;
  int32_t child = -1;  // first of 4 (x bit, then y bit)
  int32_t tape = 0;
  uint8_t cls = kUndecided;
  bool sign = false;  // corner sign change seen
  bool nan = false;   // a NaN corner seen
};

class Corners {
 public:
  Corners(const Tape& t, const double box[4], int64_t n) : tape_(t), n_(n) {
    std::copy(box, box + 4, box_);
  }
  uint64_t key(int64_t I, int64_t J) const { return static_cast<uint64_t>(J * (n_ + 1) + I); }
  double x(int64_t I) const { return lattice(box_[0], box_[1], I, n_); }
  double y(int64_t J) const { return lattice(box_[2], box_[3], J, n_); }
  void request(int64_t I, int64_t J) {
    if (dense_) return;  // every lattice value is known
    uint64_t k = key(I, J);
    if (map_.count(k)) return;
    map_.emplace(k, 0.0);
    pendingKeys_.push_back(k);
    pending_.push_back(x(I));
    pending_.push_back(y(J));
  }
  int64_t flush() {  // evaluates pending points in one batch; returns their count
    const size_t n = pendingKeys_.size();
    if (!n) return 0;
    std::vector<double> v(n);
    evalPoints(tape_, pending_.data(), n, v.data());
    for (size_t i = 0; i < n; ++i) map_[pendingKeys_[i]] = v[i];
    pendingKeys_.clear();
    pending_.clear();
    return static_cast<int64_t>(n);
  }
  double at(int64_t I, int64_t J) const {
    return dense_ ? dense_[key(I, J)] : map_.at(key(I, J));
  }
  // all values of the lattice, row by row (the uniform method): looked up without the map
  // (not zero-filled: its pages are touched by the evaluation, band by band, between polls)
  void setDense(std::unique_ptr<double[]> v) { dense_ = std::move(v); }

 private:
  const Tape& tape_;
  int64_t n_;
  double box_[4];
  std::unordered_map<uint64_t, double> map_;
  std::unique_ptr<double[]> dense_;
  std::vector<uint64_t> pendingKeys_;
  std::vector<double> pending_;
};

}  // namespace

CurveResult enumerateCurve(const Tape& root, const double box[4], const CurveOptions& o) {
  if (root.dims() != 2) throw std::invalid_argument("f: a curve needs a function of 2 variables");
  if (o.depth < 0 || o.depth > 16) throw std::invalid_argument("depth: expected 0..16");
  if (!o.region && o.method == CurveMethod::FourEight) return fourEightCurve(root, box, o);
  for (int a = 0; a < 2; ++a)
    if (!std::isfinite(box[2 * a + 1] - box[2 * a]))
      throw std::invalid_argument("box: the width of axis " + std::to_string(a) +
                                  " overflows a double");
  const int D = o.depth;
  const int64_t N = int64_t(1) << D;
  const CurveMethod M = o.region ? CurveMethod::Interval : o.method;
  const int64_t limit = core::memoryLimit();
  if (M == CurveMethod::Uniform)  // every node of the full tree, the grid of values, the leaves
    core::checkMemory(core::saturatingMul(N * N, kUniformBytesPerCell),
                      "depth: the uniform " + std::to_string(N) + "^2 grid and its quadtree",
                      "; use a lower depth or an adaptive method", limit);
  const int start = (M == CurveMethod::SemiAdaptive || M == CurveMethod::Pruned)
                        ? std::min(o.coarse, D)
                        : (M == CurveMethod::Uniform ? D : 0);
  CurveResult res;
  CurveStats& st = res.stats;
  Corners corners(root, box, N);
  std::vector<TapePtr> tapes{TapePtr(TapePtr(), &root)};  // non-owning alias of the root
  st.rootTape = static_cast<int64_t>(root.size());
  // The oracle's boxes are flagged (kUndefined, kNowhere) for a region, and for a curve of an f
  // that may be NaN throughout some box.
  const double boxLo[2] = {box[0], box[2]}, boxHi[2] = {box[1], box[3]};
  const bool flagged = o.region || mayBeNowhere(root, boxLo, boxHi);

  if (M == CurveMethod::Uniform) {  // the whole lattice in one grid evaluation
    std::vector<double> xs(N + 1), ys(N + 1);
    std::unique_ptr<double[]> v(new double[static_cast<size_t>((N + 1) * (N + 1))]);
    for (int64_t i = 0; i <= N; ++i) xs[i] = corners.x(i), ys[i] = corners.y(i);
    double z = 0;
    // in bands of rows, so that a Ctrl-C request is seen within one band
    const int64_t band = std::max<int64_t>(1, (int64_t(1) << 18) / (N + 1));
    core::progressAddTotal(N + 1);
    for (int64_t j = 0; j <= N; j += band) {
      core::pollInterrupt();
      core::progressAdvance(std::min(band, N + 1 - j));
      const int64_t rows = std::min(band, N + 1 - j);
      evalGrid(root, xs.data(), N + 1, ys.data() + j, rows, &z, 1, v.get() + j * (N + 1));
    }
    corners.setDense(std::move(v));
    st.pointEvals += (N + 1) * (N + 1);
  }

  // Ctrl-C within loops over millions of cells: one poll every 2^16 steps
  int64_t steps = 0;
  const auto tick = [&steps] {
    if ((++steps & 0xffff) == 0) core::pollInterrupt();
  };
  std::vector<Node> nodes;
  if (M == CurveMethod::Uniform) nodes.reserve(static_cast<size_t>((4 * N * N - 1) / 3));
  nodes.push_back({0, 0, 0});
  std::vector<int32_t> frontier{0};
  auto cellLattice = [&](const Node& n, int64_t* I0, int64_t* J0, int64_t* s) {
    *s = int64_t(1) << (D - n.level);
    *I0 = n.i * *s;
    *J0 = n.j * *s;
  };
  auto sampleCorners = [&](const std::vector<int32_t>& ids) {
    for (int32_t id : ids) {
      tick();
      int64_t I0, J0, s;
      cellLattice(nodes[id], &I0, &J0, &s);
      corners.request(I0, J0), corners.request(I0 + s, J0);
      corners.request(I0, J0 + s), corners.request(I0 + s, J0 + s);
    }
    st.pointEvals += corners.flush();
    for (int32_t id : ids) {
      tick();
      int64_t I0, J0, s;
      cellLattice(nodes[id], &I0, &J0, &s);
      double v[4] = {corners.at(I0, J0), corners.at(I0 + s, J0), corners.at(I0, J0 + s),
                     corners.at(I0 + s, J0 + s)};
      int neg = 0, undefined = 0;
      for (double q : v) neg += q < 0, undefined += std::isnan(q);
      // a NaN corner: the samples exclude nothing (the cell is refined like a sign change;
      // at the finest level it emits nothing, "undefined = no surface")
      nodes[id].nan = undefined;
      nodes[id].sign = undefined || (neg != 0 && neg != 4);
      if (!nodes[id].sign) nodes[id].cls = neg == 4 ? kFull : kEmpty;  // by samples only
    }
  };
  // Oracle test of the nodes `ids`; returns the ones not excluded. Shortens tapes.
  auto oracle = [&](const std::vector<int32_t>& ids, bool affine) {
    const Oracle which = affine ? Oracle::Affine : o.oracle;
    std::vector<int32_t> keep;
    size_t g = 0;
    while (g < ids.size()) {
      size_t h = g;
      while (h < ids.size() && nodes[ids[h]].tape == nodes[ids[g]].tape) ++h;
      const Tape& t = *tapes[nodes[ids[g]].tape];
      const size_t n = h - g;
      std::vector<double> lo(2 * n), hi(2 * n), rlo(n), rhi(n);
      for (size_t q = 0; q < n; ++q) {
        int64_t I0, J0, s;
        cellLattice(nodes[ids[g + q]], &I0, &J0, &s);
        lo[2 * q] = corners.x(I0), hi[2 * q] = corners.x(I0 + s);
        lo[2 * q + 1] = corners.y(J0), hi[2 * q + 1] = corners.y(J0 + s);
      }
      std::vector<uint8_t> choices;
      // (affine forms decide no min/max: the tape stays whole, as it always has for them)
      if (t.numChoices() && which != Oracle::Affine) choices.assign(n * t.size(), 0);
      // Flags: a box where f is NaN throughout holds no curve and no point of {f < 0} (NaN is
      // not < 0): empty, and not refined. Region: a box proved negative may still hold NaN
      // points, which are not inside (the area bounds are of {f < 0}): flagged undefined, it
      // stays undecided. (A curve needs no kUndefined: such a box holds no defined corner of
      // the other sign.)
      std::vector<uint8_t> flags(flagged ? n : 0, 0);
      enclose(t, lo.data(), hi.data(), n, which, rlo.data(), rhi.data(),
              choices.empty() ? nullptr : choices.data(), true,
              flags.empty() ? nullptr : flags.data());
      st.oracleEvals += static_cast<int64_t>(n);
      // (the flags of the affine oracle come from an interval pass)
      if (which == Oracle::Interval || (which == Oracle::Affine && flagged))
        st.intervalEvals += static_cast<int64_t>(n);
      if (which == Oracle::Affine) st.affineEvals += static_cast<int64_t>(n);
      for (size_t q = 0; q < n; ++q) {
        Node& nd = nodes[ids[g + q]];
        const uint8_t fq = flagged ? flags[q] : 0;
        if (rlo[q] > 0 || (fq & kNowhere)) nd.cls = kEmpty;
        else if (rhi[q] < 0 && !(o.region && (fq & kUndefined))) nd.cls = kFull;
        else {
          nd.cls = kUndecided;
          keep.push_back(ids[g + q]);
          if (!choices.empty()) {
            TapePtr s = t.shorten(&choices[q * t.size()]);
            if (s) {
              tapes.push_back(s);
              nd.tape = static_cast<int32_t>(tapes.size() - 1);
            }
          }
        }
      }
      g = h;
    }
    return keep;
  };

  std::vector<int32_t> finestBoundary;
  for (int level = 0; level <= D; ++level) {
    core::progressAddTotal(static_cast<int64_t>(frontier.size()));
    std::vector<int32_t> split;
    const bool finest = level == D;
    if (level < start) {
      split = frontier;
    } else {
      std::vector<int32_t> rest = frontier;
      switch (M) {
        case CurveMethod::Uniform:
          sampleCorners(rest);
          break;
        case CurveMethod::SemiAdaptive: {
          sampleCorners(rest);
          std::vector<int32_t> r;
          for (int32_t id : rest)
            if (nodes[id].sign) r.push_back(id);
          rest = r;
          break;
        }
        case CurveMethod::Pruned:
        case CurveMethod::Optimistic: {
          sampleCorners(rest);
          // (a cell with a NaN corner goes to the oracle too: f may be NaN throughout it)
          std::vector<int32_t> same, r;
          for (int32_t id : rest) (nodes[id].sign && !nodes[id].nan ? r : same).push_back(id);
          for (int32_t id : oracle(same, false)) r.push_back(id);
          std::sort(r.begin(), r.end());
          rest = r;
          break;
        }
        case CurveMethod::Interval:
        case CurveMethod::Affine:
          rest = oracle(rest, M == CurveMethod::Affine);
          if (finest && !o.region) sampleCorners(rest);
          break;
        case CurveMethod::Hybrid:
          rest = oracle(rest, false);
          sampleCorners(rest);
          break;
      }
      for (int32_t id : rest) {
        Node& nd = nodes[id];
        if (finest) {
          if (o.region) nd.cls = kBoundary;
          else {
            if (nd.sign) finestBoundary.push_back(id);
            nd.cls = nd.sign ? kBoundary : kUndecided;
          }
        } else {
          split.push_back(id);
        }
      }
      if (M == CurveMethod::Uniform && finest) {
        for (int32_t id : frontier)
          if (nodes[id].sign) nodes[id].cls = kBoundary;
      }
    }
    core::progressAdvance(static_cast<int64_t>(frontier.size()));
    if (finest) break;
    core::pollInterrupt();
    // the next level's nodes (and the corner values they may ask for) within the limit
    const int64_t grown = core::saturatingAdd(static_cast<int64_t>(nodes.size()),
                                              4 * static_cast<int64_t>(split.size()));
    if (grown > INT32_MAX)
      throw std::invalid_argument("depth: more than 2^31 quadtree nodes; use a lower depth");
    core::checkMemory(core::saturatingMul(grown, kAdaptiveBytesPerNode),
                      "depth: a quadtree of " + std::to_string(grown) + " nodes at level " +
                          std::to_string(level + 1),
                      "; use a lower depth", limit);
    std::vector<int32_t> next;
    for (int32_t id : split) {
      tick();
      Node p = nodes[id];
      nodes[id].child = static_cast<int32_t>(nodes.size());
      for (int c = 0; c < 4; ++c) {
        Node ch{p.level + 1, 2 * p.i + (c & 1), 2 * p.j + (c >> 1)};
        ch.tape = p.tape;
        next.push_back(static_cast<int32_t>(nodes.size()));
        nodes.push_back(ch);
      }
    }
    frontier = std::move(next);
  }

  // Leaves and the DF-expression (condensed: four equal W/B children become one symbol).
  st.nodes = static_cast<int64_t>(nodes.size());
  // written in place: a grey node whose four children came out as one equal W or B each is
  // rewound to that symbol
  std::function<void(int32_t)> emit = [&](int32_t id) {
    const Node& n = nodes[id];
    if (n.child < 0) {
      tick();
      int64_t I0, J0, s;
      cellLattice(n, &I0, &J0, &s);
      res.cells.insert(res.cells.end(), {corners.x(I0), corners.x(I0 + s), corners.y(J0),
                                         corners.y(J0 + s)});
      res.cellClass.push_back(n.cls);
      res.cellLevel.push_back(n.level);
      st.leaves++;
      st.leafTapeSum += static_cast<int64_t>(tapes[n.tape]->size());
      if (n.cls == kBoundary) st.boundaryCells++;
      if (n.cls == kUndecided) st.undecidedCells++;
      res.df += "WBXU"[n.cls];
      return;
    }
    const size_t at = res.df.size();
    res.df += 'G';
    for (int c = 0; c < 4; ++c) emit(n.child + c);
    const char first = res.df[at + 1];
    if (res.df.size() == at + 5 && (first == 'W' || first == 'B') && res.df[at + 2] == first &&
        res.df[at + 3] == first && res.df[at + 4] == first) {
      res.df.resize(at);
      res.df += first;
    }
  };
  emit(0);
  if (o.region) {
    for (size_t k = 0; k < res.cellClass.size(); ++k) {
      if (res.cellClass[k] == kFull) res.insideArea.addBox(&res.cells[4 * k]);
      if (res.cellClass[k] == kBoundary) res.boundaryArea.addBox(&res.cells[4 * k]);
    }
    return res;
  }

  // Marching squares on the finest boundary cells; saddles decided by the centre value.
  std::sort(finestBoundary.begin(), finestBoundary.end());
  const auto hkey = [&](int64_t I, int64_t J) { return corners.key(I, J) << 1; };
  const auto vkey = [&](int64_t I, int64_t J) { return (corners.key(I, J) << 1) | 1; };
  struct Seg { uint64_t a, b; };
  std::vector<Seg> segs;
  std::vector<int32_t> saddles;
  std::vector<double> centrePts;
  for (int32_t id : finestBoundary) {
    tick();
    const Node& n = nodes[id];
    double v[4] = {corners.at(n.i, n.j), corners.at(n.i + 1, n.j), corners.at(n.i + 1, n.j + 1),
                   corners.at(n.i, n.j + 1)};
    int neg = 0;
    for (int c = 0; c < 4; ++c) neg |= (v[c] < 0) << c;
    if (detail::hasNaN(v)) continue;  // f undefined at a corner: no segment (and no centre sample)
    if (neg == 5 || neg == 10) {
      saddles.push_back(id);
      centrePts.push_back(0.5 * (corners.x(n.i) + corners.x(n.i + 1)));
      centrePts.push_back(0.5 * (corners.y(n.j) + corners.y(n.j + 1)));
    }
  }
  std::vector<double> centre(saddles.size());
  evalPoints(root, centrePts.data(), saddles.size(), centre.data());
  st.pointEvals += static_cast<int64_t>(saddles.size());
  size_t si = 0;
  for (int32_t id : finestBoundary) {
    tick();
    const Node& n = nodes[id];
    const int64_t I = n.i, J = n.j;
    double v[4] = {corners.at(I, J), corners.at(I + 1, J), corners.at(I + 1, J + 1),
                   corners.at(I, J + 1)};
    if (detail::hasNaN(v)) continue;
    uint64_t e[4] = {hkey(I, J), vkey(I + 1, J), hkey(I, J + 1), vkey(I, J)};
    // crossings in counter-clockwise order: leaving (neg -> pos) or entering
    uint64_t key[4];
    bool leaving[4];
    int k = 0;
    for (int c = 0; c < 4; ++c) {
      bool a = v[c] < 0, b = v[(c + 1) & 3] < 0;
      if (a != b) key[k] = e[c], leaving[k] = a, ++k;
    }
    if (k == 2) {
      segs.push_back(leaving[0] ? Seg{key[0], key[1]} : Seg{key[1], key[0]});
    } else if (k == 4) {
      int f = leaving[0] ? 0 : 1;  // first leaving crossing: L1 E1 L2 E2 from f
      uint64_t L1 = key[f], E1 = key[(f + 1) & 3], L2 = key[(f + 2) & 3], E2 = key[(f + 3) & 3];
      double c = centre[si++];
      res.ambiguous.insert(res.ambiguous.end(), {corners.x(I), corners.x(I + 1), corners.y(J),
                                                 corners.y(J + 1)});
      if (c < 0) segs.push_back({L1, E1}), segs.push_back({L2, E2});
      else segs.push_back({L1, E2}), segs.push_back({L2, E1});
    }
  }
  // Vertices, one per crossing edge, numbered in order of first use.
  std::unordered_map<uint64_t, int32_t> vid;
  std::vector<uint64_t> vkeys;
  for (const Seg& s : segs)
    for (uint64_t q : {s.a, s.b})
      if (vid.emplace(q, static_cast<int32_t>(vkeys.size())).second) vkeys.push_back(q);
  const size_t V = vkeys.size();
  std::vector<double> pa(2 * V), pb(2 * V), fa(V), fb(V);
  for (size_t q = 0; q < V; ++q) {
    uint64_t lin = vkeys[q] >> 1;
    int64_t I = static_cast<int64_t>(lin % (N + 1)), J = static_cast<int64_t>(lin / (N + 1));
    int64_t I2 = I + ((vkeys[q] & 1) ? 0 : 1), J2 = J + ((vkeys[q] & 1) ? 1 : 0);
    pa[2 * q] = corners.x(I), pa[2 * q + 1] = corners.y(J);
    pb[2 * q] = corners.x(I2), pb[2 * q + 1] = corners.y(J2);
    fa[q] = corners.at(I, J), fb[q] = corners.at(I2, J2);
  }
  res.vertices.resize(2 * V);
  detail::locateCrossings(root, o.locate, o.tolerance, std::move(pa), std::move(pb),
                          std::move(fa), std::move(fb), res.vertices.data(), &st.pointEvals);
  std::vector<std::pair<int32_t, int32_t>> chained;
  chained.reserve(segs.size());
  for (const Seg& s : segs) chained.push_back({vid[s.a], vid[s.b]});
  detail::chainSegments(chained, V, res);
  return res;
}

}  // namespace lisse::implicit
