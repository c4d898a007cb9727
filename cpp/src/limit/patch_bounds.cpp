// Bounds of each face's limit patch by the hull of the cage points it depends on (see the
// header), in a bounding-volume hierarchy of their boxes.
#include "patch_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "subdiv/rules.hpp"
#include "subdiv/topology.hpp"
#include "triangle_bvh.hpp"

namespace lisse::limit::detail {
namespace {

using glm::dvec3;

double boxDistance(const dvec3& lo, const dvec3& hi, const dvec3& p) {
  const dvec3 d = glm::max(glm::max(lo - p, p - hi), dvec3(0.0));
  return glm::length(d);
}

int32_t findRoot(std::vector<int32_t>& parent, int32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// A set of at most PatchBounds' hull size of vertex ids, or "more" (count -1).
template <int N>
struct SmallSet {
  int32_t ids[N];
  int count = 0;
  void add(int32_t v) {
    if (count < 0 || std::find(ids, ids + count, v) != ids + count) return;
    if (count == N) count = -1;
    else ids[count++] = v;
  }
  template <int M>
  void add(const SmallSet<M>& s) {
    if (s.count < 0) count = -1;
    for (int i = 0; i < s.count && count >= 0; ++i) add(s.ids[i]);
  }
};

struct Box {
  dvec3 lo{INFINITY}, hi{-INFINITY};
  void add(const dvec3& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
  void add(const Box& b) { lo = glm::min(lo, b.lo), hi = glm::max(hi, b.hi); }
};

}  // namespace

bool PatchBounds::applies(const Mesh& cage, const subdiv::Options& options) {
  if (options.creaseMethod != CreaseMethod::Chaikin) return true;
  for (double s : cage.edgeSharpness())
    if (s > 0 && s < subdiv::rules::kInfinite) return false;
  return true;
}

PatchBounds::PatchBounds(const Mesh& cage, const subdiv::Options& options,
                         const std::vector<uint8_t>& skip)
    : pts_(cage.points().data()) {
  using subdiv::rules::isInfinite;
  const subdiv::Level L = subdiv::buildBaseLevel(cage, options);
  const int32_t nV = L.numVertices, nF = L.numFaces;
  const int32_t nC = static_cast<int32_t>(L.numCorners());
  const bool bilinear = options.scheme == subdiv::Scheme::Bilinear;
  double extent = 0;
  for (double x : cage.points()) extent = std::max(extent, std::abs(x));
  slack_ = 1e-10 * std::max(extent, 1e-300);

  std::vector<Box> faceBox(nF);
  using Set = SmallSet<kHullPoints>;
  std::vector<Set> faceSet(nF);
  for (int32_t f = 0; f < nF; ++f)
    for (int32_t c = L.faceBegin(f); c < L.faceBegin(f) + L.faceLength(f); ++c)
      faceBox[f].add(point(L.cornerVert[c])), faceSet[f].add(L.cornerVert[c]);

  // Each vertex's rule class: 0 changes with the level (all its faces count), 1 corner,
  // 2 crease (the far ends of its two edges count).
  std::vector<uint8_t> kind(nV, bilinear ? 1 : 0);
  std::vector<int32_t> creaseEnds(2 * static_cast<size_t>(nV), -1);
  if (!bilinear) {
    std::vector<int32_t> edges;
    for (int32_t v = 0; v < nV; ++v) {
      edges.clear();
      subdiv::vertexEdges(L, v, edges);
      int infinite = 0, semi = 0;
      int32_t ends[2] = {-1, -1};
      for (int32_t e : edges) {
        const float s = L.edgeSharpness[e];
        if (isInfinite(s)) {
          if (infinite < 2) ends[infinite] = L.edgeVerts[2 * e] == v ? L.edgeVerts[2 * e + 1] : L.edgeVerts[2 * e];
          ++infinite;
        } else if (s > 0) {
          ++semi;
        }
      }
      const float vs = L.vertSharpness[v];
      if (isInfinite(vs) || infinite >= 3) kind[v] = 1;
      else if (vs <= 0 && infinite == 2 && semi == 0)
        kind[v] = 2, creaseEnds[2 * v] = ends[0], creaseEnds[2 * v + 1] = ends[1];
    }
  }
  // Sectors: corners at the same vertex joined across each edge that is not infinitely sharp.
  // (Such an edge without a twin would be a neighbour this cannot see: both its vertices then
  // count all their faces.)
  std::vector<int32_t> parent(nC);
  std::iota(parent.begin(), parent.end(), 0);
  if (!bilinear)
    for (int32_t c = 0; c < nC; ++c) {
      const int32_t e = L.edgeOf(c);
      if (isInfinite(L.edgeSharpness[e])) continue;
      const int32_t t = L.cornerTwin[c];
      if (t < 0) {
        kind[L.edgeVerts[2 * e]] = kind[L.edgeVerts[2 * e + 1]] = 0;
        continue;
      }
      // c leaves its vertex along e; the twin face's corners at e's two ends are t and next(t)
      // (t leaves the other end when the faces agree in orientation)
      auto join = [&](int32_t x, int32_t y) {
        x = findRoot(parent, x), y = findRoot(parent, y);
        if (x != y) parent[std::max(x, y)] = std::min(x, y);
      };
      const bool opposite = L.cornerVert[t] != L.cornerVert[c];
      join(c, opposite ? L.next(t) : t);
      join(L.next(c), opposite ? t : L.next(t));
    }
  std::vector<Box> sectorBox(nC), vertexBox(nV);
  std::vector<Set> sectorSet(nC), vertexSet(nV);
  for (int32_t c = 0; c < nC; ++c) {
    const int32_t f = L.faceOf(c), r = findRoot(parent, c), v = L.cornerVert[c];
    sectorBox[r].add(faceBox[f]), sectorSet[r].add(faceSet[f]);
    vertexBox[v].add(faceBox[f]), vertexSet[v].add(faceSet[f]);
  }

  faces_.resize(nF);
  std::vector<dvec3> centres;
  for (int32_t f = 0; f < nF; ++f) {
    if (skip[f]) continue;
    Box box;
    Set set;
    for (int32_t c = L.faceBegin(f); c < L.faceBegin(f) + L.faceLength(f); ++c) {
      const int32_t v = L.cornerVert[c];
      if (kind[v] == 0) {
        box.add(vertexBox[v]), set.add(vertexSet[v]);
        continue;
      }
      const int32_t r = findRoot(parent, c);
      box.add(sectorBox[r]), set.add(sectorSet[r]);
      if (kind[v] == 2)
        for (int k = 0; k < 2; ++k) box.add(point(creaseEnds[2 * v + k])), set.add(creaseEnds[2 * v + k]);
    }
    Face& out = faces_[f];
    out.lo = box.lo, out.hi = box.hi;
    out.count = std::max(set.count, 0);
    if (out.count == 0) ++boxOnly_;
    out.first = static_cast<int64_t>(hullPoints_.size());
    hullPoints_.insert(hullPoints_.end(), set.ids, set.ids + out.count);
    order_.push_back(f);
    centres.push_back((box.lo + box.hi) / 2.0);
  }
  std::vector<dvec3> centreOf(nF);
  for (size_t i = 0; i < order_.size(); ++i) centreOf[order_[i]] = centres[i];
  nodes_.reserve(2 * order_.size() / 4 + 2);
  if (!order_.empty()) build(0, static_cast<int32_t>(order_.size()), centreOf, 0);
}

int32_t PatchBounds::build(int32_t first, int32_t count, std::vector<dvec3>& centre, int depth) {
  const int32_t id = static_cast<int32_t>(nodes_.size());
  nodes_.push_back({});
  Box box, cbox;
  for (int32_t i = first; i < first + count; ++i) {
    const Face& f = faces_[order_[i]];
    box.lo = glm::min(box.lo, f.lo), box.hi = glm::max(box.hi, f.hi);
    cbox.add(centre[order_[i]]);
  }
  nodes_[id].lo = box.lo, nodes_[id].hi = box.hi;
  if (count <= 4 || depth > 60) {
    nodes_[id].first = first, nodes_[id].count = count, nodes_[id].right = -1;
    return id;
  }
  const dvec3 ext = cbox.hi - cbox.lo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
  const int32_t half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                   [&](int32_t a, int32_t b) { return centre[a][axis] < centre[b][axis]; });
  const int32_t left = build(first, half, centre, depth + 1);
  const int32_t right = build(first + half, count - half, centre, depth + 1);
  nodes_[id].first = left, nodes_[id].count = -1, nodes_[id].right = right;
  return id;
}

// The distance from p to the hull of the points ids[0, count), from below: Gilbert, Johnson
// and Keerthi's iteration (the nearest point of a simplex of hull points, grown by the point
// farthest along the direction to p) gives, at every step, the plane through that point
// normal to the direction, which separates p from the hull: p's distance to the plane is a
// lower bound whether or not the iteration has converged.
double PatchBounds::hullDistance(const int32_t* ids, int count, const dvec3& p) const {
  dvec3 simplex[4];
  int size = 1;
  simplex[0] = point(ids[0]);
  dvec3 x = simplex[0];
  double lower = 0;
  for (int it = 0; it < 24; ++it) {
    const dvec3 d = p - x;
    const double dist = glm::length(d);
    if (!(dist > 0)) return 0;
    double top = -INFINITY;
    dvec3 s{0.0};
    for (int i = 0; i < count; ++i) {
      const dvec3 y = point(ids[i]);
      const double h = glm::dot(d, y);
      if (h > top) top = h, s = y;
    }
    lower = std::max(lower, (glm::dot(d, p) - top) / dist);
    if (dist - lower <= 1e-12 * dist) break;  // converged
    if (std::find(simplex, simplex + size, s) != simplex + size) break;
    simplex[size++] = s;
    // the nearest point of the simplex, which keeps only the points it needs
    double wb = 0, wc = 0;
    if (size == 2) {
      const dvec3 a = simplex[0], b = simplex[1];
      const double t = glm::clamp(glm::dot(p - a, b - a) / std::max(glm::dot(b - a, b - a), 1e-300), 0.0, 1.0);
      x = a + t * (b - a);
      if (t == 0) size = 1;
      else if (t == 1) simplex[0] = b, size = 1;
    } else if (size == 3) {
      x = closestOnTriangle(p, simplex[0], simplex[1], simplex[2], wb, wc);
    } else {
      // a tetrahedron: p inside it is inside the hull; else its nearest face
      static const int faces[4][4] = {{1, 2, 3, 0}, {0, 2, 3, 1}, {0, 1, 3, 2}, {0, 1, 2, 3}};
      bool inside = true;
      double best = INFINITY;
      int which = 0;
      for (int k = 0; k < 4; ++k) {
        const auto& t = faces[k];
        const dvec3 n = glm::cross(simplex[t[1]] - simplex[t[0]], simplex[t[2]] - simplex[t[0]]);
        const double sp = glm::dot(n, p - simplex[t[0]]), so = glm::dot(n, simplex[t[3]] - simplex[t[0]]);
        if (!(sp * so >= 0) || so == 0) inside = false;
        double b2, c2;
        const dvec3 y = closestOnTriangle(p, simplex[t[0]], simplex[t[1]], simplex[t[2]], b2, c2);
        const double e = glm::length(p - y);
        if (e < best) best = e, which = k, x = y, wb = b2, wc = c2;
      }
      if (inside) return 0;
      const auto& t = faces[which];
      const dvec3 tri[3] = {simplex[t[0]], simplex[t[1]], simplex[t[2]]};
      std::copy(tri, tri + 3, simplex);
      size = 3;
    }
    if (size == 3) {  // drop the corners the nearest point does not use
      const double w[3] = {1 - wb - wc, wb, wc};
      int kept = 0;
      for (int k = 0; k < 3; ++k)
        if (w[k] > 0) simplex[kept++] = simplex[k];
      size = std::max(kept, 1);
    }
  }
  return lower;
}

double PatchBounds::lowerBound(int32_t f, const dvec3& p) const {
  const Face& face = faces_[f];
  double d = boxDistance(face.lo, face.hi, p);
  if (face.count > 0) d = std::max(d, hullDistance(&hullPoints_[face.first], face.count, p));
  return std::max(0.0, d - slack_);
}

void PatchBounds::nearest(const dvec3& p, int k, std::vector<int32_t>& out) const {
  if (nodes_.empty() || k <= 0) return;
  // best first: nodes by box distance, faces by their bound; the k smallest kept (a max-heap)
  using Entry = std::pair<double, int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  std::priority_queue<Entry> best;
  open.push({boxDistance(nodes_[0].lo, nodes_[0].hi, p), 0});
  while (!open.empty()) {
    const auto [d, id] = open.top();
    open.pop();
    if (static_cast<int>(best.size()) == k && d > best.top().first) break;
    const Node& node = nodes_[id];
    if (node.count < 0) {
      for (int32_t child : {node.first, node.right})
        open.push({boxDistance(nodes_[child].lo, nodes_[child].hi, p), child});
      continue;
    }
    for (int32_t i = node.first; i < node.first + node.count; ++i) {
      const int32_t f = order_[i];
      const double b = lowerBound(f, p);
      // (the k smallest in the order of (bound, face): the same first faces whatever k)
      if (static_cast<int>(best.size()) < k) best.push({b, f});
      else if (Entry(b, f) < best.top()) best.pop(), best.push({b, f});
    }
  }
  while (!best.empty()) out.push_back(best.top().second), best.pop();
}

void PatchBounds::within(const dvec3& p, double r, std::vector<int32_t>& out) const {
  if (nodes_.empty()) return;
  std::vector<int32_t> stack{0};
  while (!stack.empty()) {
    const Node& node = nodes_[stack.back()];
    stack.pop_back();
    if (boxDistance(node.lo, node.hi, p) - slack_ > r) continue;
    if (node.count < 0) {
      stack.push_back(node.first), stack.push_back(node.right);
      continue;
    }
    for (int32_t i = node.first; i < node.first + node.count; ++i)
      if (lowerBound(order_[i], p) <= r) out.push_back(order_[i]);
  }
}

}  // namespace lisse::limit::detail
