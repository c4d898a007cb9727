#pragma once
/// Sdc's vertex limit masks (position and two tangents) on a level of our kernel, in the ring
/// order of subdiv::vertexEdges: used by limitPoints and by evaluate at extraordinary points.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "lisse/subdiv/options.hpp"
#include "subdiv/topology.hpp"

namespace lisse::limit {

struct VertexLimitMask {
  std::vector<int32_t> edgeVerts, faceVerts;  ///< far ends of edges; vertex opposite in each face
  double pv = 1, t1v = 0, t2v = 0;
  std::vector<double> pe, pf, t1e, t1f, t2e, t2f;
};

/// The mask of vertex v of level L (rules tagged). Scratch vectors edges/corners are reused.
void limitMasks(const subdiv::Level& L, subdiv::Scheme scheme, int32_t v,
                std::vector<int32_t>& edges, std::vector<int32_t>& corners, VertexLimitMask& m);
/// P, T1, T2 (3 each; T1/T2 may be null) of vertex v from points (#V by 3).
void applyMask(const VertexLimitMask& m, int32_t v, const double* points, double* P, double* T1,
               double* T2);
/// Vertex v's limit point alone (applyMask's P).
inline glm::dvec3 limitPoint(const VertexLimitMask& m, int32_t v, const double* points) {
  double p[3];
  applyMask(m, v, points, p, nullptr, nullptr);
  return {p[0], p[1], p[2]};
}
/// Bfr's QUAD_SUBFACES grid width for an n-gon: ceil(sqrt(n)).
int subfaceGrid(int n);
/// Faces that have no limit surface: user holes, and under boundary "none" Far's implicit holes.
std::vector<uint8_t> unevaluableFaces(const Mesh& cage, const subdiv::Options& options);

}  // namespace lisse::limit
