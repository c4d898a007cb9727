// The adaptive 4-8 tessellator (see tessellate.hpp): a bintree of right triangles on the
// lattice with ROAM-style neighbour links (Duchaineau et al. 1997), so the neighbour across a
// hypotenuse is found in O(1) and a split forces the coarser neighbour's split first.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "lattice_mesh.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces {
namespace {

// Triangle (a, b, c): apex a, hypotenuse b-c. Edge slots: 0 = b-c, 1 = a-b, 2 = c-a. Each slot
// holds the neighbour across it and the neighbour's slot for the same edge (-1: domain boundary).
// On a closed direction the links cross the seam; a triangle's coordinates stay its own.
struct Tri {
  int32_t x[3], y[3];
  int32_t nb[3] = {-1, -1, -1};
  int8_t nbSlot[3] = {-1, -1, -1};
  // Rows of the evaluated points (-1: not known here): the corners a, b, c, then the midpoints
  // of the edges in slot order. A child inherits three from its parent (its corners and its
  // hypotenuse's midpoint, which the parent's test evaluated), so a test looks up only the rest.
  int32_t row[6] = {-1, -1, -1, -1, -1, -1};
  int8_t depth = 0;
  bool alive = true;
};

class Bintree {
 public:
  Bintree(int64_t R, const Domain& d, int64_t maxCells) : maxCells_(maxCells) {
    const int32_t r = static_cast<int32_t>(R);
    // A bintree with maxCells leaves has fewer than 2 maxCells nodes: room for them (capped), so
    // the array is not copied as it grows.
    tris.reserve(static_cast<size_t>(std::min<int64_t>(2 * maxCells + 2, int64_t(1) << 22)));
    // (B, C, A) and (D, A, C) for the corners A = (0,0), B = (R,0), C = (R,R), D = (0,R).
    add({{r, r, 0}, {0, r, 0}});
    add({{0, 0, r}, {r, 0, r}});
    link(0, 0, 1, 0);                  // the diagonal
    if (d.closedU) link(0, 1, 1, 1);   // B-C (u = u1) is D-A (u = u0)
    if (d.closedV) link(0, 2, 1, 2);   // A-B (v = v0) is C-D (v = v1)
  }

  std::vector<Tri> tris;

  /// Splits t, first splitting its hypotenuse neighbour while that one is coarser; appends every
  /// triangle made. Recursion depth <= t's depth (each step goes one level coarser).
  void split(int32_t t, std::vector<int32_t>& made) {
    if (tris[t].nb[0] >= 0 && tris[t].nbSlot[0] != 0) split(tris[t].nb[0], made);
    const int32_t u = tris[t].nb[0];  // now absent or sharing the hypotenuse (a diamond)
    const auto [t0, t1] = bisect(t);
    made.push_back(t0), made.push_back(t1);
    if (u < 0) return;
    const auto [u0, u1] = bisect(u);
    made.push_back(u0), made.push_back(u1);
    link(t0, 2, u1, 1);
    link(t1, 1, u0, 2);
  }

  int64_t alive() const { return alive_; }

 private:
  int32_t add(Tri t) {
    if (alive_ + 1 > maxCells_)
      throw std::length_error("tessellate_48: more than max_cells = " + std::to_string(maxCells_) +
                              " triangles needed (raise tolerance or max_cells)");
    tris.push_back(t);
    ++alive_;
    return static_cast<int32_t>(tris.size() - 1);
  }
  void link(int32_t a, int sa, int32_t b, int sb) {
    tris[a].nb[sa] = b, tris[a].nbSlot[sa] = static_cast<int8_t>(sb);
    tris[b].nb[sb] = a, tris[b].nbSlot[sb] = static_cast<int8_t>(sa);
  }
  // Hands t's outer link in slot s to (child, slot 0).
  void inherit(int32_t t, int s, int32_t child) {
    const int32_t n = tris[t].nb[s];
    if (n >= 0) link(child, 0, n, tris[t].nbSlot[s]);
  }
  // (a, b, c) -> (m, a, b), (m, c, a) with m the hypotenuse midpoint; their links: the first's
  // hypotenuse is a-b, the second's c-a, and they share m-a.
  std::pair<int32_t, int32_t> bisect(int32_t t) {
    const Tri p = tris[t];
    const int32_t mx = (p.x[1] + p.x[2]) / 2, my = (p.y[1] + p.y[2]) / 2;
    Tri c0, c1;
    c0.x[0] = mx, c0.y[0] = my, c0.x[1] = p.x[0], c0.y[1] = p.y[0], c0.x[2] = p.x[1], c0.y[2] = p.y[1];
    c1.x[0] = mx, c1.y[0] = my, c1.x[1] = p.x[2], c1.y[1] = p.y[2], c1.x[2] = p.x[0], c1.y[2] = p.y[0];
    c0.row[0] = c1.row[0] = p.row[3];
    c0.row[1] = p.row[0], c0.row[2] = p.row[1], c0.row[3] = p.row[4];  // hypotenuse a-b
    c1.row[1] = p.row[2], c1.row[2] = p.row[0], c1.row[3] = p.row[5];  // hypotenuse c-a
    c0.depth = c1.depth = static_cast<int8_t>(p.depth + 1);
    const int32_t i0 = add(c0), i1 = add(c1);
    tris[t].alive = false;
    alive_ -= 1;
    inherit(t, 1, i0);
    inherit(t, 2, i1);
    link(i0, 1, i1, 2);
    return {i0, i1};
  }

  int64_t maxCells_;
  int64_t alive_ = 0;
};

void validate(const FourEightOptions& o) {
  if (!(o.tolerance > 0) || !std::isfinite(o.tolerance))
    throw std::invalid_argument("tolerance must be > 0, got " + std::to_string(o.tolerance));
  if (o.maxDepth < 0 || o.maxDepth > kFourEightMaxDepth)
    throw std::invalid_argument("max_depth: expected 0.." + std::to_string(kFourEightMaxDepth) +
                                ", got " + std::to_string(o.maxDepth));
  if (o.minDepth < 0 || o.minDepth > o.maxDepth)
    throw std::invalid_argument("min_depth: expected 0..max_depth = " +
                                std::to_string(o.maxDepth) + ", got " + std::to_string(o.minDepth));
  if (o.maxCells < 2) throw std::invalid_argument("max_cells: expected >= 2");
}

}  // namespace

Tessellation tessellateFourEight(const Surface& s, const FourEightOptions& o) {
  detail::requirePlanarOrSpatial(s, "tessellate_48");
  validate(o);
  const int64_t R = int64_t(1) << (o.maxDepth / 2 + 2);
  detail::LatticePoints points(s, R, R);
  // A tested triangle evaluates at most 3 new points, 2 maxCells at most are tested (capped).
  points.reserve(static_cast<size_t>(std::min<int64_t>(6 * o.maxCells + 9, int64_t(1) << 23)));
  Bintree tree(R, s.domain(), o.maxCells);
  std::vector<int32_t> pending{0, 1}, next, tested, rows, unknown;
  std::vector<int64_t> ij;
  std::vector<uint8_t> want;
  constexpr size_t kChunk = size_t(1) << 15;  // triangles tested per batch of evaluations
  while (!pending.empty()) {
    // The triangles to test: corners and the three edge midpoints (b-c, a-b, c-a) of each.
    tested.clear();
    for (const int32_t t : pending) {
      const Tri& T = tree.tris[t];
      if (T.alive && T.depth >= o.minDepth && T.depth < o.maxDepth) tested.push_back(t);
    }
    // Only the points whose rows the triangle does not hold yet are looked up (in the same
    // order as all six would be, so the rows handed out are the same). In chunks: every
    // triangle that wants a split is bisected (by itself or by a forced split), each bisection
    // adds one, so once alive + wanted exceeds the budget the call fails, before the rest of
    // the level is evaluated.
    rows.resize(6 * tested.size());
    want.assign(tested.size(), 0);
    int64_t wanted = 0;
    for (size_t k0 = 0; k0 < tested.size(); k0 += kChunk) {
      const size_t k1 = std::min(tested.size(), k0 + kChunk);
      ij.clear();
      unknown.clear();
      for (size_t k = k0; k < k1; ++k) {
        const Tri& T = tree.tris[tested[k]];
        const int edges[3][2] = {{1, 2}, {0, 1}, {2, 0}};
        for (int q = 0; q < 6; ++q) {
          rows[6 * k + q] = T.row[q];
          if (T.row[q] >= 0) continue;
          unknown.push_back(static_cast<int32_t>(6 * k + q));
          if (q < 3) {
            ij.push_back(T.x[q]), ij.push_back(T.y[q]);
          } else {
            const int a = edges[q - 3][0], b = edges[q - 3][1];
            ij.push_back((T.x[a] + T.x[b]) / 2), ij.push_back((T.y[a] + T.y[b]) / 2);
          }
        }
      }
      std::vector<int32_t> found(unknown.size());
      points.ensure(ij.data(), unknown.size(), found.data());
      for (size_t m = 0; m < unknown.size(); ++m) {
        const int32_t at = unknown[m];
        rows[at] = found[m];
        tree.tris[tested[at / 6]].row[at % 6] = found[m];
      }
      const double limit = 0.5 * o.tolerance;
      tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, 1024),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t k = r.begin(); k < r.end(); ++k) {
                            auto P = [&](int q) -> const glm::dvec3& { return points.point(rows[6 * k + q]); };
                            double e = glm::distance(P(3), 0.5 * (P(1) + P(2)));
                            e = std::max(e, glm::distance(P(4), 0.5 * (P(0) + P(1))));
                            e = std::max(e, glm::distance(P(5), 0.5 * (P(2) + P(0))));
                            want[k] = e > limit;
                          }
                        });
      for (size_t k = k0; k < k1; ++k) wanted += want[k];
      if (tree.alive() + wanted > o.maxCells)
        throw std::length_error("tessellate_48: more than max_cells = " +
                                std::to_string(o.maxCells) +
                                " triangles needed (raise tolerance or max_cells)");
    }
    // Split in order: the untested shallow ones always, the tested ones that are not flat.
    next.clear();
    size_t k = 0;
    for (const int32_t t : pending) {
      const Tri& T = tree.tris[t];
      const bool isTested = k < tested.size() && tested[k] == t;
      const bool split = isTested ? want[k] != 0 : (T.alive && T.depth < o.minDepth);
      if (isTested) ++k;
      if (split && tree.tris[t].alive) tree.split(t, next);
    }
    pending.swap(next);
  }
  std::vector<int32_t> sizes;
  detail::CornerRows corners;
  sizes.reserve(tree.alive());
  corners.reserve(3 * tree.alive());
  const Domain& dom = s.domain();
  for (const Tri& T : tree.tris) {
    if (!T.alive) continue;
    sizes.push_back(3);
    for (int v = 0; v < 3; ++v) {
      // A row was looked up at the triangle's own coordinates; a closed direction's far side is
      // the near side's point, which may be another row.
      const bool seam = (dom.closedU && T.x[v] == R) || (dom.closedV && T.y[v] == R);
      if (seam || T.row[v] < 0)
        corners.lookUp(T.x[v], T.y[v]);
      else
        corners.known(T.row[v]);
    }
  }
  std::vector<int32_t> cornerRows = std::move(corners).resolve(points);
  return detail::assemble(points, poleSides(s), sizes, std::move(cornerRows));
}

}  // namespace lisse::surfaces
