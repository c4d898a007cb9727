#pragma once
// A bounding-volume hierarchy over triangles (axis-aligned boxes, median splits), for nearest
// and within-radius queries. Internal to the limit layer (closest points).
#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace lisse::limit::detail {

/// The point of triangle (a, b, c) nearest p, with its barycentric weights of b and c
/// (Ericson, Real-Time Collision Detection, 5.1.5).
glm::dvec3 closestOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                             const glm::dvec3& c, double& wb, double& wc);

class TriangleBvh {
 public:
  /// corners: #T by 3 point indices into points (#P by 3 doubles).
  TriangleBvh(const double* points, const int32_t* corners, int32_t numTriangles);

  /// Squared distance from p to triangle t.
  double squaredTo(int32_t t, const glm::dvec3& p) const;
  /// The squared distance d2 from p to the nearest triangle (`bound`, an upper bound of it such
  /// as the squared distance to any one triangle, only prunes the search), and in out (cleared
  /// first) every triangle whose distance is at most sqrt(d2) + slack, as (triangle, squared
  /// distance), in no set order (the nearest always among them). One descent, nearer child first.
  double nearestAndWithin(const glm::dvec3& p, double slack, double bound,
                          std::vector<std::pair<int32_t, double>>& out) const;

  glm::dvec3 corner(int32_t t, int k) const { return vertex(corners_[3 * t + k]); }

 private:
  struct Node {
    glm::dvec3 lo, hi;
    int32_t first, count;  // leaf: triangles order_[first, first + count); inner: count = -1,
    int32_t right;         // and its children are nodes first (left) and right
  };
  glm::dvec3 vertex(int32_t i) const { return {points_[3 * i], points_[3 * i + 1], points_[3 * i + 2]}; }
  double triangleSquared(int32_t t, const glm::dvec3& p) const;
  // A triangle's box and centre, kept in tree order while the tree is built (contiguous: the
  // corners read through the order missed the cache at every level, 67 % of closest_point on
  // a 50,000-triangle soup).
  struct Item {
    glm::dvec3 lo, hi, centre;
    int32_t t;
  };
  int32_t build(int32_t first, int32_t count, std::vector<Item>& items, int depth);

  const double* points_;
  const int32_t* corners_;
  std::vector<int32_t> order_;
  std::vector<Node> nodes_;
  std::vector<glm::dvec3> leafCorners_;  // the triangles' corners in tree order (3 each)
};

}  // namespace lisse::limit::detail
