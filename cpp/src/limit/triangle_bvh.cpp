// Bounding-volume hierarchy over triangles: median splits along the widest axis of the centres,
// leaves of up to 4 triangles; queries descend the nearer child first.
#include "triangle_bvh.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace lisse::limit::detail {

glm::dvec3 closestOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                             const glm::dvec3& c, double& wb, double& wc) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return wb = 0, wc = 0, a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return wb = 1, wc = 0, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return wb = v, wc = 0, a + v * ab;
  }
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return wb = 0, wc = 1, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return wb = 0, wc = w, a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return wb = 1 - w, wc = w, b + w * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return wb = v, wc = w, a + ab * v + ac * w;
}

namespace {
double boxSquared(const glm::dvec3& lo, const glm::dvec3& hi, const glm::dvec3& p) {
  const glm::dvec3 d = glm::max(glm::max(lo - p, p - hi), glm::dvec3(0.0));
  return glm::dot(d, d);
}
}  // namespace

TriangleBvh::TriangleBvh(const double* points, const int32_t* corners, int32_t numTriangles)
    : points_(points), corners_(corners), order_(numTriangles) {
  std::vector<Item> items(numTriangles);
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, numTriangles, 8192), [&](const auto& r) {
    for (int32_t t = r.begin(); t < r.end(); ++t) {
      const glm::dvec3 a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
      items[t] = {glm::min(glm::min(a, b), c), glm::max(glm::max(a, b), c), (a + b + c) / 3.0, t};
    }
  });
  nodes_.reserve(2 * static_cast<size_t>(numTriangles / 4 + 1));
  if (numTriangles) build(0, numTriangles, items, 0);
  leafCorners_.resize(3 * static_cast<size_t>(numTriangles));
  for (int32_t i = 0; i < numTriangles; ++i) {
    order_[i] = items[i].t;
    for (int k = 0; k < 3; ++k) leafCorners_[3 * i + k] = corner(order_[i], k);
  }
}

int32_t TriangleBvh::build(int32_t first, int32_t count, std::vector<Item>& items, int depth) {
  const int32_t index = static_cast<int32_t>(nodes_.size());
  nodes_.push_back({});
  const auto begin = items.begin() + first, end = begin + count;
  if (count <= 4 || depth > 60) {  // depth bound: a split always halves the count anyway
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (auto it = begin; it != end; ++it) lo = glm::min(lo, it->lo), hi = glm::max(hi, it->hi);
    nodes_[index] = {lo, hi, first, count, -1};
    return index;
  }
  glm::dvec3 clo(std::numeric_limits<double>::infinity()), chi(-clo);
  for (auto it = begin; it != end; ++it) clo = glm::min(clo, it->centre), chi = glm::max(chi, it->centre);
  const glm::dvec3 ext = chi - clo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
  const int32_t half = count / 2;
  // ties broken by triangle index: the tree (and so every result) is deterministic
  std::nth_element(begin, begin + half, end, [axis](const Item& a, const Item& b) {
    return a.centre[axis] < b.centre[axis] || (a.centre[axis] == b.centre[axis] && a.t < b.t);
  });
  const int32_t left = build(first, half, items, depth + 1);
  const int32_t right = build(first + half, count - half, items, depth + 1);
  // (nodes_ may have grown: index it again)
  nodes_[index] = {glm::min(nodes_[left].lo, nodes_[right].lo),
                   glm::max(nodes_[left].hi, nodes_[right].hi), left, -1, right};
  return index;
}

// Squared distance from p to the triangle at tree position i.
double TriangleBvh::triangleSquared(int32_t i, const glm::dvec3& p) const {
  double wb, wc;
  const glm::dvec3* c = &leafCorners_[3 * static_cast<size_t>(i)];
  const glm::dvec3 q = closestOnTriangle(p, c[0], c[1], c[2], wb, wc);
  return glm::dot(q - p, q - p);
}

double TriangleBvh::squaredTo(int32_t t, const glm::dvec3& p) const {
  double wb, wc;
  const glm::dvec3 q = closestOnTriangle(p, corner(t, 0), corner(t, 1), corner(t, 2), wb, wc);
  return glm::dot(q - p, q - p);
}

double TriangleBvh::nearestAndWithin(const glm::dvec3& p, double slack, double bound,
                                     std::vector<std::pair<int32_t, double>>& out) const {
  out.clear();
  double best = std::nextafter(bound, INFINITY);
  if (nodes_.empty()) return best;
  // reach: the squared radius (sqrt(best) + slack)^2 within which triangles are kept; it only
  // shrinks, so a node or triangle beyond it when met is never needed again
  // (never below b itself: far away, sqrt(b) + slack rounds to sqrt(b), whose square may round
  // below b, and the nearest triangle was dropped too: no candidate at all, then a crash)
  auto reachOf = [slack](double b) {
    return std::max(b, (std::sqrt(b) + slack) * (std::sqrt(b) + slack));
  };
  double reach = reachOf(best);
  struct Entry {
    int32_t node;
    double box;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, boxSquared(nodes_[0].lo, nodes_[0].hi, p)};
  while (top) {
    const Entry e = stack[--top];
    if (!(e.box <= reach)) continue;
    const Node& node = nodes_[e.node];
    if (node.count >= 0) {
      for (int32_t i = node.first; i < node.first + node.count; ++i) {
        const double d = triangleSquared(i, p);
        if (d < best) best = d, reach = reachOf(best);
        if (d <= reach) out.emplace_back(order_[i], d);
      }
      continue;
    }
    const double dl = boxSquared(nodes_[node.first].lo, nodes_[node.first].hi, p);
    const double dr = boxSquared(nodes_[node.right].lo, nodes_[node.right].hi, p);
    const Entry l{node.first, dl}, r{node.right, dr};
    const Entry& nearer = dl < dr ? l : r;
    const Entry& farther = dl < dr ? r : l;
    if (farther.box <= reach) stack[top++] = farther;
    if (nearer.box <= reach) stack[top++] = nearer;
  }
  // (the reach shrank while triangles were kept: drop those now beyond it)
  out.erase(std::remove_if(out.begin(), out.end(), [&](const auto& t) { return t.second > reach; }),
            out.end());
  return best;
}

}  // namespace lisse::limit::detail
