#pragma once
// Closest points beside vertices of more than kMaxSearchedValence edges (closest_point.cpp):
// which of the faces there a query's search tessellates. Internal to the limit layer.
//
// The hull of the cage points a face at such a vertex depends on is the vertex's whole fan
// (patch_bounds.hpp), so no face there can be excluded by its bound: the search tessellated
// every face (one query beside an open fan of 10,000 Loop triangles: 4.9 s CPU and 479 MB;
// 30,000: 47 s and 945 MB). Here the faces' sectors about the vertex (a face's domain in polar
// coordinates about its corner there, as the pole scan's) are grouped in a tree by place
// (median splits of their cage corners), one tree per vertex, and each query descends it on
// measured bounds: a cell (a node's sectors, a range of the polar radius) is sampled at limit
// points (our evaluate), and its bound is the distance to the polygon of its samples less
// twice their largest second difference (how far the limit bends between samples: across its
// angle, its radius and its sectors). The cells whose bound is below the nearest sample found
// (a limit point: an upper bound of the answer's distance) split, nearest bound first, in
// rounds (each one evaluate() call for all the queries); a sector's own cells are noted with
// the distance to their samples' polygon, and the query takes the faces of the kCrowdedSectors
// nearest so. Neither the bound nor the cap is a certificate (the answers there are already
// the nearest found, not certified: see closestPoints), but the cost follows the queries, not
// the valence (on the open fan of 6,000 triangles of test_hostile_limit.py, 60 queries got
// the same answers as on every face).
#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/mesh/mesh.hpp"
#include "domain_crossing.hpp"
#include "triangle_bvh.hpp"

namespace lisse::limit::detail {

/// A sector: face f's (sub-)face domain about its corner c (Loop triangles and quads: the whole
/// domain about that corner; an n-gon's sub-face c about its corner lo), in polar coordinates
/// about the pole (uv = pole + axes * rho (cos theta, sin theta), theta in [th0, th1]).
struct SectorFrame {
  glm::dvec2 lo{0.0}, hi{1.0}, pole{0.0}, axes{1.0};
  double th0 = 0, th1 = M_PI / 2;

  SectorFrame(const Mesh& cage, bool loop, int32_t f, int32_t c) {
    static const glm::dvec2 quad[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    static const glm::dvec2 quadAxes[4] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
    const int32_t size = cage.faceSizes()[f];
    if (loop || size == 4) {
      pole = quad[c], axes = quadAxes[c];
      if (loop && c == 1) th1 = M_PI / 4;  // (u + v <= 1 about (1, 0) and (0, 1))
      if (loop && c == 2) pole = quad[3], axes = quadAxes[3], th0 = M_PI / 4;
    } else {
      lo = tileOf(size, c), hi = lo + 0.5, pole = lo;
    }
  }
  /// The point at fraction s of the way from the pole to the domain's far side, angle th.
  glm::dvec2 at(double s, double th, bool loop) const {
    const glm::dvec2 dir = axes * glm::dvec2(std::cos(th), std::sin(th));
    double t = INFINITY;
    for (int k = 0; k < 2; ++k) {
      if (dir[k] > 1e-300) t = std::min(t, (hi[k] - pole[k]) / dir[k]);
      if (dir[k] < -1e-300) t = std::min(t, (lo[k] - pole[k]) / dir[k]);
    }
    if (loop && dir.x + dir.y > 1e-300) t = std::min(t, (1 - pole.x - pole.y) / (dir.x + dir.y));
    return glm::clamp(pole + s * t * dir, lo, hi);
  }
  /// The angle at fraction a of the sector's range.
  double angle(double a) const { return th0 + (th1 - th0) * a; }
};

// At most this many sectors a query (the pole scan's kScanSectors plays the same part among
// them), those whose samples are nearest; at most kCrowdedCells cells a query splits, in at most
// kCrowdedRounds rounds; a node splits into its descendants kCrowdedLevels down.
constexpr int kCrowdedSectors = 256, kCrowdedRounds = 24, kCrowdedLevels = 3;
constexpr int64_t kCrowdedCells = 32768;
// Polar radii: caps [0, 2^-k] split into [0, 2^-(k+1)] and the ring [2^-(k+1), 2^-k] down to
// k = kCrowdedDepth (the pole scan reaches 2^-10 too: deeper points cost the evaluator a level
// of the vertex's whole region each), then by sectors only.
constexpr int kCrowdedDepth = 10;

/// For each query, the faces of its nearest sectors at crowded vertices (see the file's top).
/// crowded: #F, 1 for the faces to search so; valence: per vertex; positions(faces, uv, count):
/// the limit points at (faces, uv), #count by 3.
class CrowdedSearch {
 public:
  using Positions = std::function<std::vector<double>(const int32_t*, const double*, int64_t)>;

  CrowdedSearch(const Mesh& cage, bool loop, const std::vector<uint8_t>& crowded,
                const std::vector<int32_t>& valence)
      : loop_(loop) {
    const auto& sizes = cage.faceSizes();
    const auto& offsets = cage.faceOffsets();
    const auto& fv = cage.faceVertices();
    const auto& p = cage.points();
    std::vector<std::pair<int32_t, int32_t>> byVertex;  // (pole vertex, sector)
    for (int32_t f = 0; f < static_cast<int32_t>(sizes.size()); ++f) {
      if (!crowded[f]) continue;
      const int32_t size = sizes[f], *v = &fv[offsets[f]];
      auto add = [&](int32_t c) {
        glm::dvec3 m(0.0);  // the corner's vertex and its two neighbours in the face
        for (int32_t k : {c, (c + 1) % size, (c + size - 1) % size})
          m += glm::dvec3(p[3 * v[k]], p[3 * v[k] + 1], p[3 * v[k] + 2]);
        byVertex.push_back({v[c], static_cast<int32_t>(sectors_.size())});
        sectors_.push_back({f, c});
        frames_.emplace_back(cage, loop, f, c);
        place_.push_back(m / 3.0);
      };
      if (loop || size == 4) {  // (the domain about its corner of highest valence)
        int32_t best = 0;
        for (int32_t c = 1; c < size; ++c)
          if (valence[v[c]] > valence[v[best]]) best = c;
        add(best);
      } else {
        for (int32_t c = 0; c < size; ++c) add(c);
      }
    }
    // a tree per pole vertex (a cap of the radius is then one pole's neighbourhood)
    std::sort(byVertex.begin(), byVertex.end());
    order_.resize(byVertex.size());
    for (size_t k = 0; k < byVertex.size(); ++k) order_[k] = byVertex[k].second;
    for (size_t a = 0, b; a < byVertex.size(); a = b) {
      for (b = a; b < byVertex.size() && byVertex[b].first == byVertex[a].first;) ++b;
      roots_.push_back(build(static_cast<int32_t>(a), static_cast<int32_t>(b - a), 0));
    }
  }

  bool empty() const { return sectors_.empty(); }

  /// queries: #Q by 3; out[q]: the faces chosen for query q (sorted, unique).
  std::vector<std::vector<int32_t>> faces(const double* queries, int64_t nq,
                                          const Positions& positions) {
    struct Cell {
      int32_t node, radial;
    };
    struct Query {
      std::vector<Cell> pending;                        // cells to bound this round
      double best = INFINITY;                           // the nearest sample found
      std::vector<std::pair<double, int32_t>> leaves;   // (distance to its samples, sector)
      int64_t cells = 0;
    };
    std::vector<Query> qs(nq);
    for (auto& q : qs)
      for (int32_t r : roots_) q.pending.push_back({r, cap(0)});
    std::vector<int32_t> needF;
    std::vector<double> needUv;
    std::vector<int64_t> needKey;
    // (every round is one evaluate() call, and beside a vertex of thousands of faces a call
    // costs the vertex's region at each level whatever its number of points: 0.2 s at 30,000)
    for (int round = 0; round < kCrowdedRounds; ++round) {
      core::pollInterrupt();
      needF.clear(), needUv.clear(), needKey.clear();
      for (const auto& q : qs)
        for (const Cell& c : q.pending)
          for (int32_t s : reps(c.node)) request(s, c.radial, needF, needUv, needKey);
      if (std::all_of(qs.begin(), qs.end(), [](const Query& q) { return q.pending.empty(); })) break;
      int64_t held = 0;  // (the queries' cells and sectors noted: at most 8 and 3 a cell split)
      for (const auto& q : qs) held += static_cast<int64_t>(q.pending.size() + 2 * q.leaves.size());
      core::checkMemory(core::saturatingMul(held, 16), "closest points: the cells of sectors at crowded vertices");
      if (!needKey.empty()) {
        core::checkMemory(core::saturatingMul(static_cast<int64_t>(samples_.size() + 3 * needF.size()), 8),
                          "closest points: the samples of sectors at crowded vertices");
        const std::vector<double> pts = positions(needF.data(), needUv.data(), static_cast<int64_t>(needF.size()));
        samples_.insert(samples_.end(), pts.begin(), pts.end());
      }
      tbb::parallel_for(tbb::blocked_range<int64_t>(0, nq, 1), [&](const auto& r) {
        for (int64_t i = r.begin(); i < r.end(); ++i) advance(qs[i], queries + 3 * i);
      });
    }
    std::vector<std::vector<int32_t>> out(nq);
    for (int64_t i = 0; i < nq; ++i) {
      auto& leaves = qs[i].leaves;
      std::sort(leaves.begin(), leaves.end());
      for (const auto& [d, s] : leaves) {
        if (static_cast<int>(out[i].size()) == kCrowdedSectors) break;
        const int32_t f = sectors_[s].first;
        if (std::find(out[i].begin(), out[i].end(), f) == out[i].end()) out[i].push_back(f);
      }
      std::sort(out[i].begin(), out[i].end());  // (unique already)
    }
    return out;
  }

 private:

  // One round of a query: its pending cells bounded; those below the nearest sample found
  // split (a cap into every ring at once, a node into its descendants kCrowdedLevels down),
  // a sector's own cell noted with its samples' distance.
  template <class Query>
  void advance(Query& q, const double* x3) const {
    const glm::dvec3 x(x3[0], x3[1], x3[2]);
    std::vector<std::pair<double, double>> bounds(q.pending.size());  // (bound, distance)
    for (size_t k = 0; k < q.pending.size(); ++k)
      bounds[k] = bound(q.pending[k].node, q.pending[k].radial, x, q.best);
    auto cells = std::move(q.pending);
    q.pending.clear();
    // (nearest bound first: the cap on cells drops the farthest)
    std::vector<size_t> byBound(cells.size());
    for (size_t k = 0; k < cells.size(); ++k) byBound[k] = k;
    std::sort(byBound.begin(), byBound.end(), [&](size_t a, size_t b) {
      return bounds[a].first < bounds[b].first || (bounds[a].first == bounds[b].first && a < b);
    });
    for (size_t k : byBound) {
      if (bounds[k].first > q.best) break;
      const auto [node, radial] = cells[k];
      const Node& n = nodes_[node];
      if (q.cells >= kCrowdedCells) {  // (out of cells: the sectors sampled stand for the cell)
        for (int32_t s : reps(node)) q.leaves.push_back({bounds[k].second, s});
        continue;
      }
      ++q.cells;
      if (radial % 2 == 1 && radial / 2 < kCrowdedDepth) {
        for (int j = radial / 2; j < kCrowdedDepth; ++j) q.pending.push_back({node, ring(j)});
        q.pending.push_back({node, cap(kCrowdedDepth)});
      } else if (n.count == 1) {
        q.leaves.push_back({bounds[k].second, order_[n.first]});
      } else {
        std::vector<int32_t> level{node}, below;
        for (int l = 0; l < kCrowdedLevels; ++l) {
          below.clear();
          for (int32_t m : level)
            if (nodes_[m].count == 1) below.push_back(m);
            else below.push_back(nodes_[m].left), below.push_back(nodes_[m].right);
          level.swap(below);
        }
        for (int32_t m : level) q.pending.push_back({m, radial});
      }
    }
  }
  struct Node {
    int32_t first, count, left, right;  // sectors order_[first, first + count); children
  };
  static int32_t cap(int k) { return 2 * k + 1; }
  static int32_t ring(int k) { return 2 * k; }
  // the radii of a radial code: [s0, s1] and its middle
  static void radii(int32_t radial, double s[3]) {
    const int k = radial / 2;
    s[2] = std::exp2(-k);
    s[0] = radial % 2 == 1 ? 0.0 : s[2] / 2;
    s[1] = (s[0] + s[2]) / 2;
  }

  int32_t build(int32_t first, int32_t count, int depth) {
    const int32_t id = static_cast<int32_t>(nodes_.size());
    nodes_.push_back({first, count, -1, -1});
    if (count == 1) return id;
    const int32_t half = count / 2;
    if (depth < 60) {
      glm::dvec3 lo(INFINITY), hi(-INFINITY);
      for (int32_t k = first; k < first + count; ++k)
        lo = glm::min(lo, place_[order_[k]]), hi = glm::max(hi, place_[order_[k]]);
      const glm::dvec3 e = hi - lo;
      const int axis = e.x >= e.y && e.x >= e.z ? 0 : e.y >= e.z ? 1 : 2;
      std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                       [&](int32_t a, int32_t b) {
                         return place_[a][axis] < place_[b][axis] || (place_[a][axis] == place_[b][axis] && a < b);
                       });
    }
    const int32_t left = build(first, half, depth + 1);
    const int32_t right = build(first + half, count - half, depth + 1);
    nodes_[id].left = left, nodes_[id].right = right;
    return id;
  }

  // A node's sampled sectors: its first, middle and last (each child shares two of them).
  std::vector<int32_t> reps(int32_t node) const {
    const Node& n = nodes_[node];
    if (n.count == 1) return {order_[n.first]};
    return {order_[n.first], order_[n.first + n.count / 2], order_[n.first + n.count - 1]};
  }
  static int64_t key(int32_t sector, int32_t radial) { return int64_t(sector) * 64 + radial; }
  // sector s's samples of a radial range: radii s0, middle, s1 by angle fractions 0, 1/2, 1
  void request(int32_t s, int32_t radial, std::vector<int32_t>& f, std::vector<double>& uv,
               std::vector<int64_t>& keys) {
    const int64_t k = key(s, radial);
    // (its samples will follow those held and those requested before it)
    const int32_t first = static_cast<int32_t>(samples_.size() / 3 + 9 * keys.size());
    if (!at_.emplace(k, first).second) return;
    keys.push_back(k);
    double r[3];
    radii(radial, r);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const glm::dvec2 p = frames_[s].at(r[i], frames_[s].angle(0.5 * j), loop_);
        f.push_back(sectors_[s].first), uv.push_back(p.x), uv.push_back(p.y);
      }
  }
  glm::dvec3 sample(int32_t s, int32_t radial, int i, int j) const {
    const int32_t a = at_.at(key(s, radial)) + 3 * i + j;
    return {samples_[3 * a], samples_[3 * a + 1], samples_[3 * a + 2]};
  }

  // The cell's bound (see the file's top) and the distance to its samples' polygon; best:
  // lowered to its nearest sample.
  std::pair<double, double> bound(int32_t node, int32_t radial, const glm::dvec3& x, double& best) const {
    const std::vector<int32_t> rs = reps(node);
    // the samples as lines of 3 radii, in order of sector then angle
    glm::dvec3 line[9][3];
    int lines = 0;
    double bend = 0;
    for (int32_t s : rs)
      for (int j = 0; j < 3; ++j, ++lines)
        for (int i = 0; i < 3; ++i) line[lines][i] = sample(s, radial, i, j);
    auto second = [](const glm::dvec3& a, const glm::dvec3& m, const glm::dvec3& b) {
      return glm::length(m - (a + b) / 2.0);
    };
    for (int l = 0; l < lines; ++l) {
      bend = std::max(bend, second(line[l][0], line[l][1], line[l][2]));  // along the radius
      if (l % 3 == 0)
        for (int i = 0; i < 3; ++i)  // across the sector's angle
          bend = std::max(bend, second(line[l][i], line[l + 1][i], line[l + 2][i]));
    }
    if (lines == 9)
      for (int i = 0; i < 3; ++i)  // across the node's sectors
        bend = std::max(bend, second(line[1][i], line[4][i], line[7][i]));
    double d2 = INFINITY;
    for (int l = 0; l < lines; ++l)
      for (int i = 0; i < 3; ++i) best = std::min(best, glm::length(line[l][i] - x));
    for (int l = 0; l + 1 < lines; ++l)
      for (int i = 0; i < 2; ++i) {
        double wb, wc;
        const glm::dvec3 a = line[l][i], b = line[l + 1][i], c = line[l + 1][i + 1], d = line[l][i + 1];
        for (const glm::dvec3& y : {closestOnTriangle(x, a, b, c, wb, wc), closestOnTriangle(x, a, c, d, wb, wc)})
          d2 = std::min(d2, glm::dot(y - x, y - x));
      }
    return {std::sqrt(d2) - 2 * bend, std::sqrt(d2)};
  }

  bool loop_;
  std::vector<std::pair<int32_t, int32_t>> sectors_;  // (face, corner)
  std::vector<SectorFrame> frames_;
  std::vector<glm::dvec3> place_;
  std::vector<int32_t> order_, roots_;
  std::vector<Node> nodes_;
  std::unordered_map<int64_t, int32_t> at_;  // (sector, radial) -> its first sample
  std::vector<double> samples_;
};

}  // namespace lisse::limit::detail
