#pragma once
/// Vertex data of one level from the level above, with OpenSubdiv's masks (PrimvarRefiner's
/// interpFromFaces / interpFromEdges / interpFromVerts order: face points first, since edge and
/// vertex masks weight them). Smooth components take closed-form fast paths; only vertices and
/// edges with sharpness go through the general masks of rules.hpp.
#include <cstdint>
#include <vector>

#include "lisse/subdiv/options.hpp"
#include "subdiv/rules.hpp"
#include "subdiv/topology.hpp"

namespace lisse::subdiv {

/// src: parent.numVertices by width, dst: child.numVertices by width (row-major). `child` must
/// be the level refineLevel made from `parent` (its parentCrease flags decide creases).
void interpolate(const Level& parent, const Level& child, const Options& options,
                 const double* src, double* dst, int width);

/// The general vertex mask of a vertex with sharpness around it (a Rule other than smooth), for
/// the point kernel and for the plan's matrix: the incident edges and corners in ring order and
/// their weights. Buffers are reused between calls.
struct VertexStencil {
  std::vector<int32_t> edges, corners;  ///< ring order; corners[i] is in face i
  std::vector<float> sharp, childSharp;
  std::vector<double> edgeWeights, faceWeights;
  rules::VertexMaskOut mask;  ///< its e / f point into edgeWeights / faceWeights
};
void vertexStencil(const Level& parent, const Options& options, int32_t v, VertexStencil& out);

}  // namespace lisse::subdiv
