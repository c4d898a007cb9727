#pragma once
// Crossing a side of a face's parameter domain into the domain on the other side: the next
// (sub-)face of the same n-gon, or the face across a cage edge. Internal to the limit layer
// (closest points continue a Newton run that presses against a side into its neighbour).
//
// Domains (as limit.hpp): a quad's [0,1]^2 with corners (0,0), (1,0), (1,1), (0,1) at its
// vertices 0..3; a Loop triangle's u, v >= 0, u + v <= 1 with corners (0,0), (1,0), (0,1); an
// n-gon's sub-face i, the tile [lo, lo + 1/2]^2, lo = (i % d, i / d), d = ceil(sqrt(n)), whose
// local (s, t) = 2 (uv - lo) has (0,0) at vertex i, s along the edge to vertex i + 1 and t along
// the edge to vertex i - 1 (Bfr's QUAD_SUBFACES). Both faces at a cage edge parametrize its
// limit curve alike (the dyadic points of the same refined edge), so the crossing maps the
// fraction along the edge linearly.
#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"

namespace lisse::limit::detail {

/// An n-gon's tiles per row: d = ceil(sqrt(n)).
inline int32_t tileColumns(int32_t n) {
  return static_cast<int32_t>(std::ceil(std::sqrt(static_cast<double>(n))));
}
/// The low corner lo of sub-face i's tile.
inline glm::dvec2 tileOf(int32_t n, int32_t i) {
  const int32_t d = tileColumns(n);
  return {static_cast<double>(i % d), static_cast<double>(i / d)};
}
/// The sub-face whose tile has its low corner at lo (a corner of the tile lattice; it may be
/// past n - 1 where the last row is short: callers check).
inline int32_t subFaceAt(int32_t n, glm::dvec2 lo) {
  return static_cast<int32_t>(lo.x) + tileColumns(n) * static_cast<int32_t>(lo.y);
}

/// A point of a (sub-)face domain: face, the domain's box [lo, hi] and uv in it.
struct DomainPoint {
  int32_t face = -1;
  glm::dvec2 lo{0.0}, hi{1.0}, uv{0.0};
};

/// The sides of a domain, as held by closest-point runs.
enum class Side { UMin, UMax, VMin, VMax, Hypotenuse /* Loop's u + v = 1 */ };

class DomainCrossing {
 public:
  /// skip #F: faces not to cross into (holes, faces that cannot be evaluated).
  DomainCrossing(const Mesh& cage, bool loop, const std::vector<uint8_t>& skip);

  /// The same limit point, across `side` of p's domain (p on that side): false at a boundary
  /// or non-manifold edge, an edge of faces with opposite orientations, or a skipped face.
  bool cross(const DomainPoint& p, Side side, DomainPoint& out) const;

 private:
  // The point at fraction t from vertex k to vertex k + 1 on face f's edge k, in f's domain.
  DomainPoint onEdge(int32_t f, int32_t k, double t) const;
  // The other use (g, j) of face f's edge k, running the other way; false if none or several.
  bool opposite(int32_t f, int32_t k, int32_t& g, int32_t& j) const;
  glm::dvec2 tile(int32_t f, int32_t i) const;

  const Mesh& cage_;
  bool loop_;
  const std::vector<uint8_t>& skip_;
  std::vector<int32_t> cornerStart_, corners_;  // per vertex: (face, corner) uses, packed
};

}  // namespace lisse::limit::detail
