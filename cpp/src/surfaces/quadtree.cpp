// The adaptive quadtree tessellator (see tessellate.hpp for the contract).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

// Sorted keys (line * (R + 1) + position) of the leaf corners on each horizontal line (y) and
// each vertical line (x); a closed direction's two end lines share their points.
struct Lines {
  int64_t R;
  std::vector<int64_t> horizontal, vertical;
  Lines(const std::vector<Cell>& L, int64_t R, const Domain& d) : R(R) {
    for (const Cell& c : L)
      for (const auto& [px, py] : {std::pair{c.x, c.y}, {c.x + c.size, c.y},
                                   {c.x + c.size, c.y + c.size}, {c.x, c.y + c.size}}) {
        horizontal.push_back(py * (R + 1) + px);
        vertical.push_back(px * (R + 1) + py);
        if (d.closedV && (py == 0 || py == R)) horizontal.push_back((R - py) * (R + 1) + px);
        if (d.closedU && (px == 0 || px == R)) vertical.push_back((R - px) * (R + 1) + py);
      }
    for (auto* v : {&horizontal, &vertical}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
  }
  // Positions strictly between a and b on `line`, ascending.
  static std::pair<const int64_t*, const int64_t*> between(const std::vector<int64_t>& keys,
                                                           int64_t R, int64_t line, int64_t a,
                                                           int64_t b) {
    const int64_t* lo = std::upper_bound(keys.data(), keys.data() + keys.size(), line * (R + 1) + a);
    const int64_t* hi = std::lower_bound(lo, keys.data() + keys.size(), line * (R + 1) + b);
    return {lo, hi};
  }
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
    for (const Cell& c : L)
      corner(c.x, c.y), corner(c.x + c.size, c.y), corner(c.x + c.size, c.y + c.size),
          corner(c.x, c.y + c.size);
    return detail::assemble(points, poles, sizes, ij);
  }
  const Lines lines(L, R, s.domain());
  std::vector<int64_t> ring;  // 2 per ring vertex, counter-clockwise from the lower-left corner
  for (const Cell& c : L) {
    const int64_t x0 = c.x, y0 = c.y, x1 = c.x + c.size, y1 = c.y + c.size;
    ring.clear();
    auto add = [&](int64_t x, int64_t y) { ring.push_back(x), ring.push_back(y); };
    add(x0, y0);
    auto [b0, b1] = Lines::between(lines.horizontal, R, y0, x0, x1);
    for (auto p = b0; p != b1; ++p) add(*p % (R + 1), y0);
    add(x1, y0);
    auto [r0, r1] = Lines::between(lines.vertical, R, x1, y0, y1);
    for (auto p = r0; p != r1; ++p) add(x1, *p % (R + 1));
    add(x1, y1);
    auto [t0, t1] = Lines::between(lines.horizontal, R, y1, x0, x1);
    for (auto p = t1; p != t0; --p) add(p[-1] % (R + 1), y1);
    add(x0, y1);
    auto [l0, l1] = Lines::between(lines.vertical, R, x0, y0, y1);
    for (auto p = l1; p != l0; --p) add(x0, p[-1] % (R + 1));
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
  return detail::assemble(points, poles, sizes, ij);
}

}  // namespace lisse::surfaces
