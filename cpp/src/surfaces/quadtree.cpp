// The adaptive quadtree tessellator (see tessellate.hpp for the contract).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "lattice_mesh.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces {
namespace {

struct Cell {
  int64_t x, y, size;  // lower-left corner and side on the lattice
};

void validate(const QuadtreeOptions& o) {
  if (!(o.tolerance > 0) || !std::isfinite(o.tolerance))
    throw std::invalid_argument("tolerance must be > 0, got " + std::to_string(o.tolerance));
  if (o.maxDepth < 0 || o.maxDepth > kQuadtreeMaxDepth)
    throw std::invalid_argument("max_depth: expected 0.." + std::to_string(kQuadtreeMaxDepth) +
                                ", got " + std::to_string(o.maxDepth));
  if (o.minDepth < 0 || o.minDepth > o.maxDepth)
    throw std::invalid_argument("min_depth: expected 0..max_depth = " +
                                std::to_string(o.maxDepth) + ", got " + std::to_string(o.minDepth));
  if (o.maxCells < 1) throw std::invalid_argument("max_cells: expected >= 1");
}

// Largest distance between the surface at a cell's edge midpoints and centre and the cell's flat
// pieces there. p: the 3 x 3 grid of the cell, row-major in y (p[3 j + i] at (x + i h, y + j h)).
double cellError(const glm::dvec3* p[9]) {
  const glm::dvec3 &c00 = *p[0], &c10 = *p[2], &c01 = *p[6], &c11 = *p[8];
  double e = glm::distance(*p[1], 0.5 * (c00 + c10));          // bottom
  e = std::max(e, glm::distance(*p[7], 0.5 * (c01 + c11)));     // top
  e = std::max(e, glm::distance(*p[3], 0.5 * (c00 + c01)));     // left
  e = std::max(e, glm::distance(*p[5], 0.5 * (c10 + c11)));     // right
  e = std::max(e, glm::distance(*p[4], 0.25 * (c00 + c10 + c01 + c11)));  // bilinear centre
  return std::max(e, glm::distance(*p[4], 0.5 * (c00 + c11)));  // the diagonal's midpoint
}

// The leaves, level by level: one batch of evaluations per tested level.
std::vector<Cell> leaves(detail::LatticePoints& points, const QuadtreeOptions& o) {
  std::vector<Cell> out, cells{{0, 0, points.Ru()}}, next;
  std::vector<int64_t> ij;
  std::vector<int32_t> rows;
  for (int depth = 0; depth <= o.maxDepth && !cells.empty(); ++depth) {
    std::vector<uint8_t> flat(cells.size(), depth == o.maxDepth ? 1 : 0);
    if (depth >= o.minDepth && depth < o.maxDepth) {
      ij.resize(18 * cells.size());
      for (size_t k = 0; k < cells.size(); ++k) {
        const Cell& c = cells[k];
        const int64_t h = c.size / 2;
        for (int j = 0; j < 3; ++j)
          for (int i = 0; i < 3; ++i) {
            ij[18 * k + 2 * (3 * j + i)] = c.x + i * h;
            ij[18 * k + 2 * (3 * j + i) + 1] = c.y + j * h;
          }
      }
      rows.resize(9 * cells.size());
      points.ensure(ij.data(), 9 * cells.size(), rows.data());
      const double limit = 0.5 * o.tolerance;
      tbb::parallel_for(tbb::blocked_range<size_t>(0, cells.size(), 1024),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t k = r.begin(); k < r.end(); ++k) {
                            const glm::dvec3* p[9];
                            for (int q = 0; q < 9; ++q) p[q] = &points.point(rows[9 * k + q]);
                            flat[k] = cellError(p) <= limit;
                          }
                        });
    }
    next.clear();
    for (size_t k = 0; k < cells.size(); ++k) {
      const Cell& c = cells[k];
      if (flat[k]) {
        out.push_back(c);
        continue;
      }
      const int64_t h = c.size / 2;
      next.insert(next.end(), {{c.x, c.y, h}, {c.x + h, c.y, h}, {c.x, c.y + h, h}, {c.x + h, c.y + h, h}});
    }
    if (static_cast<int64_t>(out.size() + next.size()) > o.maxCells)
      throw std::length_error("tessellate_quadtree: more than max_cells = " +
                              std::to_string(o.maxCells) + " leaves needed by depth " +
                              std::to_string(depth + 1) + " (raise tolerance or max_cells)");
    cells.swap(next);
  }
  return out;
}

// The leaf corners, a closed direction's far side stored as its near side.
class Corners {
 public:
  Corners(const std::vector<Cell>& L, int64_t R, const Domain& d) : R_(R), d_(d), at_(R, R) {
    for (const Cell& c : L)
      for (const auto& [x, y] : {std::pair{c.x, c.y}, {c.x + c.size, c.y},
                                 {c.x + c.size, c.y + c.size}, {c.x, c.y + c.size}})
        mark(x, y);
  }
  /// Appends the leaf corners strictly inside the axis-parallel segment a-b, in order from a.
  /// In a quadtree a corner lies inside a leaf's edge only if the edge's midpoint is one (the
  /// cell across was split there), so halving finds them all; depth <= log2 |b - a|.
  void between(int64_t ax, int64_t ay, int64_t bx, int64_t by, std::vector<int64_t>& out) const {
    const int64_t len = std::abs(bx - ax) + std::abs(by - ay);
    if (len < 2) return;
    const int64_t mx = (ax + bx) / 2, my = (ay + by) / 2;
    if (!has(mx, my)) return;
    between(ax, ay, mx, my, out);
    out.push_back(mx), out.push_back(my);
    between(mx, my, bx, by, out);
  }

 private:
  void mark(int64_t x, int64_t y) {
    wrap(x, y);
    at_.insert(x, y, 1);
  }
  bool has(int64_t x, int64_t y) const {
    wrap(x, y);
    return at_.get(x, y) >= 0;
  }
  void wrap(int64_t& x, int64_t& y) const {
    if (d_.closedU && x == R_) x = 0;
    if (d_.closedV && y == R_) y = 0;
  }
  int64_t R_;
  Domain d_;
  detail::LatticeMap at_;
};

}  // namespace

Tessellation tessellateQuadtree(const Surface& s, const QuadtreeOptions& o) {
  detail::requirePlanarOrSpatial(s, "tessellate_quadtree");
  validate(o);
  const int64_t R = int64_t(1) << (o.maxDepth + 1);
  detail::LatticePoints points(s, R, R);
  const std::vector<bool> poles = poleSides(s);
  const std::vector<Cell> L = leaves(points, o);
  std::vector<int32_t> sizes;
  std::vector<int64_t> ij;
  auto corner = [&](int64_t x, int64_t y) { ij.push_back(x), ij.push_back(y); };
  if (!o.conforming) {
    sizes.assign(L.size(), 4);
    ij.reserve(8 * L.size());
    for (const Cell& c : L)
      corner(c.x, c.y), corner(c.x + c.size, c.y), corner(c.x + c.size, c.y + c.size),
          corner(c.x, c.y + c.size);
    return detail::assemble(points, poles, sizes, std::move(ij));
  }
  const Corners leafCorners(L, R, s.domain());
  sizes.reserve(2 * L.size() + L.size() / 4);  // two triangles per plain leaf, room for fans
  ij.reserve(3 * 2 * sizes.capacity());
  std::vector<int64_t> ring;  // 2 per ring vertex, counter-clockwise from the lower-left corner
  for (const Cell& c : L) {
    const int64_t x0 = c.x, y0 = c.y, x1 = c.x + c.size, y1 = c.y + c.size;
    ring.assign({x0, y0});
    leafCorners.between(x0, y0, x1, y0, ring);
    ring.insert(ring.end(), {x1, y0});
    leafCorners.between(x1, y0, x1, y1, ring);
    ring.insert(ring.end(), {x1, y1});
    leafCorners.between(x1, y1, x0, y1, ring);
    ring.insert(ring.end(), {x0, y1});
    leafCorners.between(x0, y1, x0, y0, ring);
    const size_t n = ring.size() / 2;
    if (n == 4) {
      for (int k : {0, 1, 2, 0, 2, 3}) corner(ring[2 * k], ring[2 * k + 1]);
      sizes.insert(sizes.end(), {3, 3});
      continue;
    }
    const int64_t cx = c.x + c.size / 2, cy = c.y + c.size / 2;
    for (size_t k = 0; k < n; ++k) {
      const size_t l = (k + 1) % n;
      corner(cx, cy), corner(ring[2 * k], ring[2 * k + 1]), corner(ring[2 * l], ring[2 * l + 1]);
      sizes.push_back(3);
    }
  }
  return detail::assemble(points, poles, sizes, std::move(ij));
}

}  // namespace lisse::surfaces
