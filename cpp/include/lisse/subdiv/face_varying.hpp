#pragma once
/// Face-varying data (UVs and the like) with OpenSubdiv's six linear-interpolation modes, by our
/// own kernels: the channel is refined (and evaluated, see limit::evaluateFaceVarying) as a cage
/// of its own.
#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::subdiv {

/// The face-varying channel as a cage: its vertices are the (vertex, value) pairs of the face
/// corners (so a seam is a boundary of this cage), its faces are the mesh's, its edge and vertex
/// sharpness the vertex topology's, and the values that `mode` makes linear (Vtr's FVarLevel
/// rules) are infinitely sharp corners; the holes are the mesh's. Refined with the mesh's scheme
/// and boundary "edge-only", it refines the data as Far's InterpolateFaceVarying does.
struct FaceVaryingCage {
  Mesh cage;                   ///< points all zero: the data are `values`
  std::vector<double> values;  ///< #pairs by width: the value of each cage vertex
};

/// values: #T by width; indices: one per corner of the mesh (0 <= index < T).
/// Throws std::invalid_argument for a wrong count or an index out of range.
FaceVaryingCage faceVaryingCage(const Mesh& mesh, const std::vector<double>& values, int width,
                                const std::vector<int32_t>& indices, FVarLinear mode,
                                Boundary boundary);

/// Face-varying data refined `level` times: values (#T' by width) and one index per corner of
/// the refined faces (face order of subdivide()).
struct FaceVaryingLevel {
  std::vector<double> values;
  std::vector<int32_t> indices;
};
/// Our kernel: faceVaryingCage refined by a Plan (bilinear: every value linear). Throws as
/// faceVaryingCage and as Plan (memory estimate included).
FaceVaryingLevel refineFaceVarying(const Mesh& mesh, const Options& options, int level,
                                   const std::vector<double>& values, int width,
                                   const std::vector<int32_t>& indices);

}  // namespace lisse::subdiv
