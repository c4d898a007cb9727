#pragma once
// Where the limit patch of each cage face can lie, for closest points that tessellate only the
// faces near their queries. Internal to the limit layer.
//
// Every rule of the subdivision (Catmull-Clark and Loop face, edge and vertex masks; the crease,
// corner and boundary rules; the smooth-triangle edge rule; the semi-sharp blends under uniform
// decay; Sdc's non-manifold tagging, which only makes edges and vertices infinitely sharp) is a
// convex combination, so every refined point, and the limit, lies in the convex hull of the
// cage points it depends on. Those of face f (its influence): for each corner vertex v of f,
//  - the vertices of the faces in f's sector at v (the faces reached from f around v across
//    edges that are not infinitely sharp), and
//  - unless v's rule is the same at every level (a corner: vertex sharpness infinite or three
//    or more infinitely sharp edges; a crease: exactly two sharp edges, both infinite, vertex
//    sharpness 0), every vertex of every face at v; for a crease, the far ends of its two edges.
// (Infinitely sharp edges stay so at every level, so does each of these rules, and the points a
// refined face of f depends on are of the same form one level down: by induction every refined
// point in the closure of f lies in the hull.) Chaikin's crease method blends semi-sharp edges
// with an unclamped weight (negative beyond sharpness 1): bounds are then not built.
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::limit::detail {

class PatchBounds {
 public:
  /// skip: #F, 1 for faces that have no limit to bound (holes); they are never reported.
  PatchBounds(const Mesh& cage, const subdiv::Options& options, const std::vector<uint8_t>& skip);
  /// False when the hull property cannot be relied on (see above): use no bound.
  static bool applies(const Mesh& cage, const subdiv::Options& options);

  /// A lower bound of the distance from p to face f's limit patch.
  double lowerBound(int32_t f, const glm::dvec3& p) const;
  /// The k faces of smallest lower bound (fewer when there are fewer faces), appended to out.
  void nearest(const glm::dvec3& p, int k, std::vector<int32_t>& out) const;
  /// Every face whose lower bound is at most r, appended to out.
  void within(const glm::dvec3& p, double r, std::vector<int32_t>& out) const;
  int32_t numBounded() const { return static_cast<int32_t>(order_.size()); }
  /// The faces bounded by their box alone (an influence of more than kHullPoints points: at a
  /// vertex of high valence, whose sector's hull is all of it).
  int32_t numBoxOnly() const { return boxOnly_; }

 private:
  // A face's bound: the box of its influence, and, when the influence has at most
  // kHullPoints points, those points (the distance to their hull: Gilbert-Johnson-Keerthi).
  static constexpr int kHullPoints = 48;
  struct Face {
    glm::dvec3 lo, hi;
    int64_t first;  // its points: hullPoints_[first, first + count)
    int32_t count;  // 0: the box only
  };
  double hullDistance(const int32_t* ids, int count, const glm::dvec3& p) const;
  struct Node {
    glm::dvec3 lo, hi;
    int32_t first, count, right;  // leaf: order_[first, first + count); inner: count -1
  };
  int32_t build(int32_t first, int32_t count, std::vector<glm::dvec3>& centres, int depth);
  glm::dvec3 point(int32_t v) const { return {pts_[3 * v], pts_[3 * v + 1], pts_[3 * v + 2]}; }

  const double* pts_;
  double slack_;  // rounding allowance (relative to the cage's size)
  std::vector<Face> faces_;
  std::vector<int32_t> hullPoints_;
  int32_t boxOnly_ = 0;
  std::vector<int32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace lisse::limit::detail
