#pragma once
/// Region trees (quadtrees, octrees and bintrees) over a box, held as their DF-expression: the
/// preorder string of 'G' (grey, internal), 'B' (black: inside / full), 'W' (white: outside /
/// empty) and, for enumeration trees, 'X' (boundary) and 'U' (undecided). A quadtree (octree in
/// 3-D) splits every axis at each level, child index c = sum over axes a of bit a for the upper
/// half along a; a bintree splits one axis per level, cycling x, y, z (Tamminen), child 0 the
/// lower half.
///
/// Cells are dyadic: a node of level l has integer lattice coordinates, and its float corners
/// are lattice(box lo, box hi, i, 2^R) (eval.hpp) with R the finest per-axis resolution of the
/// tree, so they are the very numbers the enumeration (enumerate.hpp) proved its cells on.
///
/// Guarantees: locate costs O(depth); neighbours O(depth) plus O(depth) per leaf returned; no
/// recursion deeper than the tree's depth, which is bounded by kMaxAxisSplits splits per axis.
/// Errors: std::invalid_argument naming the argument (df, image, level, point, leaf, axis,
/// side, other); core::MemoryLimitError before any allocation above the memory limit.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lisse::implicit {

enum class TreeKind : uint8_t { Quadtree, Bintree };

class RegionTree {
 public:
  /// At most this many splits of any axis (so exact cell counts fit in 128 bits for 3 axes).
  static constexpr int kMaxAxisSplits = 40;

  /// Parses a DF-expression over box {x0, x1, y0, y1, ...} (2 * dims finite numbers, lo < hi);
  /// dims 1..3. Throws "df: unknown symbol 'q' at position 7", "df: truncated DF-expression",
  /// "df: trailing symbols after position k", "df: deeper than ... splits per axis".
  RegionTree(std::string_view df, TreeKind kind, int dims, const double* box);

  /// From an image of n^dims cells, n = 2^k, row-major (C order), array axis a = coordinate a;
  /// nonzero = B. Four (2^dims, or two) equal B or W children condense into one leaf.
  static RegionTree fromImage(const uint8_t* image, int dims, int64_t n, TreeKind kind,
                              const double* box);

  const std::string& df() const { return df_; }
  int dims() const { return dims_; }
  TreeKind kind() const { return kind_; }
  int arity() const { return kind_ == TreeKind::Quadtree ? 1 << dims_ : 2; }
  const double* box() const { return box_; }
  int64_t leafCount() const { return static_cast<int64_t>(leafNode_.size()); }
  int depth() const { return depth_; }

  /// The leaves in preorder: symbols #L, lo and hi #L by dims, level #L (any may be null).
  void leaves(char* symbols, double* lo, double* hi, int32_t* level) const;
  /// One leaf (index 0..leafCount-1): its symbol, lo and hi (dims each), level. O(1).
  void leaf(int64_t index, char* symbol, double* lo, double* hi, int32_t* level) const;
  /// Index (into leaves) of the leaf holding point p (dims numbers), -1 outside the box or NaN.
  /// Points on a split plane belong to the upper child, points on the box's upper face to the
  /// last cell. O(depth).
  int64_t locate(const double* p) const;
  /// For n points (n by dims): -1 in a B leaf, +1 in a W leaf, 0 elsewhere (X, U, outside).
  void classify(const double* points, size_t n, int8_t* out) const;
  /// Leaves sharing a (d-1)-dimensional face with leaf `leaf` across its face on `axis` at
  /// side -1 (lower) or +1 (upper), in preorder.
  std::vector<int64_t> neighbours(int64_t leaf, int axis, int side) const;

  /// Rasterised to 2^s cells per axis, s = level (quadtree) or level / dims (bintree), values
  /// 0 W, 1 B, 2 X, 3 U, row-major. Throws "level: the tree is finer than <level>".
  std::vector<uint8_t> toImage(int level) const;

  /// The B leaves' measure as an exact count of cells of the finest level: measure(B) =
  /// count / 2^exponent * measure(box); count <= 2^exponent <= 2^120.
  unsigned __int128 blackCount() const;
  int countExponent() const;
  /// measure(B) and its centroid (dims numbers; NaN without B leaves).
  double measure() const;
  void centroid(double* out) const;

  /// B where either / both are B (X and U count as not B), condensed. The trees must share
  /// kind, dims and box ("other: ...").
  RegionTree unite(const RegionTree& other) const;
  RegionTree intersect(const RegionTree& other) const;

 private:
  RegionTree() = default;
  int splits(int level, int axis) const;  // splits of `axis` after `level` levels
  int64_t child(int64_t node, int c) const;
  double coord(int axis, int64_t index, int level) const;  // lattice corner of a level's index
  RegionTree combine(const RegionTree& other, bool unite) const;

  std::string df_;
  TreeKind kind_ = TreeKind::Quadtree;
  int dims_ = 2, depth_ = 0;
  double box_[6] = {0, 1, 0, 1, 0, 1};
  std::vector<int64_t> next_;      // per node: the node after its subtree (preorder skip)
  std::vector<int64_t> leafNode_;  // per leaf: its node
  std::vector<int64_t> leafRank_;  // per node: its leaf index, or -1 for grey nodes
  std::vector<uint8_t> leafLevel_;
  std::vector<int64_t> leafIndex_;  // per leaf: lattice index per axis at its own level
};

}  // namespace lisse::implicit
