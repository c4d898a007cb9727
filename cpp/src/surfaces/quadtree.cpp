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

// A cell of one level of the tree. Its 3 x 3 grid of points, row-major in y (grid[3 j + i] at
// (x + i h, y + j h), h half its side): the corners come from its parent's grid (or, for the
// root, are evaluated first), the four edge midpoints and the centre from its test. A midpoint
// is shared with the same-level neighbour across that edge (the one that tests first evaluates
// it), so every lattice point is evaluated once and the tree needs no index of the lattice (a
// closed direction's two sides are different lattice points: each side its own). Rows: -1 not
// known, <= -2 point -2 - r of the batch being gathered.
struct Cell {
  int32_t x, y;
  int32_t grid[9] = {-1, -1, -1, -1, -1, -1, -1, -1, -1};
  // Same-level neighbours left, right, below, above (-1: none at this level, i.e. a coarser
  // leaf or the domain's boundary); bit d of acrossSeam: link d crosses a closed seam.
  int32_t nb[4] = {-1, -1, -1, -1};
  int32_t child = -1;  // its first child in the next level (the four are consecutive), -1: leaf
  uint8_t acrossSeam = 0;
};
enum Side { kLeft = 0, kRight = 1, kBelow = 2, kAbove = 3 };
constexpr int kMidpointOf[4] = {3, 5, 1, 7};  // the grid slot of the midpoint of each side
constexpr int kOpposite[4] = {kRight, kLeft, kAbove, kBelow};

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

// The tree, level by level, breadth first: one batch of evaluations per tested level (per chunk
// of a large one). Every level above maxDepth is tested, the shallow ones too (they split
// anyway; their points are then known for their children).
class Tree {
 public:
  Tree(detail::LatticePoints& points, const QuadtreeOptions& o, const Domain& d)
      : points_(points), o_(o) {
    const int32_t R = static_cast<int32_t>(points.Ru());
    const int64_t corners[8] = {0, 0, R, 0, R, R, 0, R};
    points.evaluateNew(corners, 4);
    Cell root;
    root.x = root.y = 0;
    root.grid[0] = 0, root.grid[2] = 1, root.grid[8] = 2, root.grid[6] = 3;
    if (d.closedU) root.nb[kLeft] = root.nb[kRight] = 0, root.acrossSeam |= 1 << kLeft | 1 << kRight;
    if (d.closedV) root.nb[kBelow] = root.nb[kAbove] = 0, root.acrossSeam |= 1 << kBelow | 1 << kAbove;
    levels.push_back({root});
    build();
  }

  std::vector<std::vector<Cell>> levels;
  int64_t leaves = 0;

 private:
  void overBudget(int64_t count, int depth) const {
    if (count > o_.maxCells)
      throw std::length_error("tessellate_quadtree: more than max_cells = " +
                              std::to_string(o_.maxCells) + " leaves needed by depth " +
                              std::to_string(depth) + " (raise tolerance or max_cells)");
  }

  void build() {
    std::vector<uint8_t> split;
    constexpr size_t kChunk = size_t(1) << 15;  // cells tested per batch of evaluations
    for (int depth = 0;; ++depth) {
      std::vector<Cell>& cells = levels[depth];
      const int32_t h = static_cast<int32_t>(points_.Ru() >> (depth + 1));
      split.assign(cells.size(), 0);
      if (depth < o_.maxDepth) {
        // Tested in chunks, in cell order: a cell that splits adds 3 leaves at least, so once
        // leaves + cells + 3 splits exceeds the budget the call must fail, and fails before
        // the rest of the level is evaluated (a hostile tolerance then costs about a quarter
        // of the budget's evaluations, not all of them).
        int64_t splits = 0;
        for (size_t k0 = 0; k0 < cells.size(); k0 += kChunk) {
          const size_t k1 = std::min(cells.size(), k0 + kChunk);
          for (size_t k = k0; k < k1; ++k) gather(cells, k, h);
          const int32_t first = static_cast<int32_t>(points_.evaluations());
          points_.evaluateNew(pending_.data(), pending_.size() / 2);
          pending_.clear();
          for (size_t k = k0; k < k1; ++k)
            for (int32_t& r : cells[k].grid)
              if (r <= -2) r = first + (-2 - r);
          const double limit = 0.5 * o_.tolerance;
          const bool shallow = depth < o_.minDepth;
          tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, 1024),
                            [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t k = r.begin(); k < r.end(); ++k) {
                                const glm::dvec3* p[9];
                                for (int q = 0; q < 9; ++q) p[q] = &points_.point(cells[k].grid[q]);
                                split[k] = shallow || cellError(p) > limit;
                              }
                            });
          for (size_t k = k0; k < k1; ++k) splits += split[k];
          overBudget(leaves + static_cast<int64_t>(cells.size()) + 3 * splits, depth + 1);
        }
      }
      // The children, four per split cell in cell order, and their same-level neighbours:
      // siblings inside, the children of the parent's neighbour outside (when it split).
      int32_t n = 0;
      for (size_t k = 0; k < cells.size(); ++k)
        if (split[k]) cells[k].child = n, n += 4;
        else ++leaves;
      overBudget(leaves + n, depth + 1);
      if (n == 0) return;
      std::vector<Cell> next(static_cast<size_t>(n));
      const std::vector<Cell>& cur = levels[depth];
      for (size_t k = 0; k < cur.size(); ++k) {
        const Cell& c = cur[k];
        if (c.child < 0) continue;
        // The child of neighbour `side` at position q (0 lower-left, 1 lower-right, 2 upper-left,
        // 3 upper-right), -1 when that neighbour is a leaf or absent.
        auto across = [&](int side, int q) {
          const int32_t m = c.nb[side];
          return m >= 0 && cur[m].child >= 0 ? cur[m].child + q : -1;
        };
        const int32_t b = c.child;
        const int32_t outer[4][4] = {  // per child: left, right, below, above
            {across(kLeft, 1), b + 1, across(kBelow, 2), b + 2},
            {b, across(kRight, 0), across(kBelow, 3), b + 3},
            {across(kLeft, 3), b + 3, b, across(kAbove, 0)},
            {b + 2, across(kRight, 2), b + 1, across(kAbove, 1)}};
        const bool outside[4][4] = {{true, false, true, false},
                                    {false, true, true, false},
                                    {true, false, false, true},
                                    {false, true, false, true}};
        for (int q = 0; q < 4; ++q) {
          Cell& ch = next[static_cast<size_t>(b + q)];
          const int i = q & 1, j = q >> 1;  // its lower-left in the parent's grid
          ch.x = c.x + i * h, ch.y = c.y + j * h;
          ch.grid[0] = c.grid[3 * j + i], ch.grid[2] = c.grid[3 * j + i + 1];
          ch.grid[6] = c.grid[3 * (j + 1) + i], ch.grid[8] = c.grid[3 * (j + 1) + i + 1];
          for (int side = 0; side < 4; ++side) {
            ch.nb[side] = outer[q][side];
            if (outside[q][side] && (c.acrossSeam >> side & 1)) ch.acrossSeam |= uint8_t(1 << side);
          }
        }
      }
      levels.push_back(std::move(next));
    }
  }

  // Cell k's midpoints (shared with the same-level neighbours that know them) and centre.
  void gather(std::vector<Cell>& cells, size_t k, int32_t h) {
    Cell& c = cells[k];
    const int32_t mx[4] = {c.x, c.x + 2 * h, c.x + h, c.x + h};
    const int32_t my[4] = {c.y + h, c.y + h, c.y, c.y + 2 * h};
    for (int side = 0; side < 4; ++side) {
      int32_t& r = c.grid[kMidpointOf[side]];
      const int32_t m = c.nb[side];
      if (m >= 0 && !(c.acrossSeam >> side & 1))
        r = cells[m].grid[kMidpointOf[kOpposite[side]]];
      if (r == -1) r = pend(mx[side], my[side]);
    }
    c.grid[4] = pend(c.x + h, c.y + h);
  }
  int32_t pend(int64_t x, int64_t y) {
    pending_.push_back(x), pending_.push_back(y);
    return static_cast<int32_t>(-1 - static_cast<int64_t>(pending_.size() / 2));
  }

  detail::LatticePoints& points_;
  const QuadtreeOptions& o_;
  std::vector<int64_t> pending_;
};

// Appends the rows of the leaf corners strictly inside the side of a leaf that faces cell m of
// `level` (its same-level neighbour there), in the order the leaf's counter-clockwise boundary
// meets them. facing: the neighbour's side that touches the leaf. In a quadtree a corner lies
// inside a leaf's side only where the cell across split, so the walk follows the splits down;
// depth <= maxDepth - level.
void hanging(const std::vector<std::vector<Cell>>& levels, size_t level, int32_t m, int facing,
             std::vector<int32_t>& out) {
  const Cell& c = levels[level][m];
  if (c.child < 0) return;
  // The two children along the facing side, in the leaf's direction (its boundary runs
  // counter-clockwise, so opposite to the neighbour's).
  static constexpr int kChildren[4][2] = {{0, 2}, {3, 1}, {1, 0}, {2, 3}};
  hanging(levels, level + 1, c.child + kChildren[facing][0], facing, out);
  out.push_back(c.grid[kMidpointOf[facing]]);
  hanging(levels, level + 1, c.child + kChildren[facing][1], facing, out);
}

}  // namespace

Tessellation tessellateQuadtree(const Surface& s, const QuadtreeOptions& o) {
  detail::requirePlanarOrSpatial(s, "tessellate_quadtree");
  validate(o);
  const int64_t R = int64_t(1) << (o.maxDepth + 1);
  detail::LatticePoints points(s, R, R);
  // A tested cell evaluates at most 5 new points: room for them up to the budget (capped).
  points.reserve(static_cast<size_t>(std::min<int64_t>(5 * o.maxCells + 9, int64_t(1) << 23)));
  const std::vector<bool> poles = poleSides(s);
  const Tree tree(points, o, s.domain());
  detail::SeamRows seams(points, s.domain());
  std::vector<int32_t> sizes, corners;
  // Leaves in level order, cells in order within a level.
  if (!o.conforming) {
    sizes.assign(static_cast<size_t>(tree.leaves), 4);
    corners.reserve(4 * sizes.size());
    for (const std::vector<Cell>& level : tree.levels)
      for (const Cell& c : level)
        if (c.child < 0)
          for (int g : {0, 2, 8, 6}) corners.push_back(seams.canonical(c.grid[g]));
  } else {
    // A leaf with no neighbour vertex on its sides is two triangles (00, 10, 11), (00, 11, 01);
    // otherwise a fan from its centre through its corners and those vertices.
    sizes.reserve(2 * tree.leaves + tree.leaves / 4);  // two triangles per plain leaf, room for fans
    corners.reserve(3 * sizes.capacity());
    std::vector<int32_t> ring;  // counter-clockwise from the lower-left corner
    // Per side (bottom, right, top, left): its first corner and the neighbour across.
    constexpr int kCorner[4] = {0, 2, 8, 6};
    constexpr int kSideOf[4] = {kBelow, kRight, kAbove, kLeft};
    for (size_t level = 0; level < tree.levels.size(); ++level)
      for (const Cell& c : tree.levels[level]) {
        if (c.child >= 0) continue;
        ring.clear();
        for (int k = 0; k < 4; ++k) {
          ring.push_back(c.grid[kCorner[k]]);
          const int side = kSideOf[k];
          if (c.nb[side] >= 0) hanging(tree.levels, level, c.nb[side], kOpposite[side], ring);
        }
        for (int32_t& r : ring) r = seams.canonical(r);
        const size_t n = ring.size();
        if (n == 4) {
          for (int k : {0, 1, 2, 0, 2, 3}) corners.push_back(ring[k]);
          sizes.insert(sizes.end(), {3, 3});
          continue;
        }
        const int32_t centre = c.grid[4];  // tested: a neighbour at its level split
        for (size_t k = 0; k < n; ++k) {
          corners.insert(corners.end(), {centre, ring[k], ring[(k + 1) % n]});
          sizes.push_back(3);
        }
      }
  }
  seams.resolve(corners);
  return detail::assemble(points, poles, sizes, std::move(corners));
}

}  // namespace lisse::surfaces
