// Face-varying limit by our kernel: the channel's own cage (subdiv::faceVaryingCage) evaluated
// as a surface, three columns of the data at a time.
#include <algorithm>

#include "lisse/limit/limit.hpp"
#include "lisse/subdiv/face_varying.hpp"

namespace lisse::limit {

std::vector<double> evaluateFaceVarying(const Mesh& cage, const subdiv::Options& options,
                                        const std::vector<double>& values, int width,
                                        const std::vector<int32_t>& indices, const int32_t* faces,
                                        const double* uv, int64_t n) {
  subdiv::FaceVaryingCage fc =
      subdiv::faceVaryingCage(cage, values, width, indices, options.fvarLinear, options.boundary);
  // the channel's cage has the mesh's faces and holes, but its boundary rule is edge-only:
  // boundary "none"'s implicit holes are those of the mesh
  checkLocations(cage, options, faces, uv, n);
  subdiv::Options o = options;
  o.boundary = Boundary::EdgeOnly;
  const int64_t P = fc.cage.numVertices();
  std::vector<double> out(static_cast<size_t>(n) * width);
  for (int k = 0; k < width; k += 3) {
    const int w = std::min(3, width - k);
    std::vector<double> chunk(3 * static_cast<size_t>(P), 0.0);
    for (int64_t p = 0; p < P; ++p)
      for (int j = 0; j < w; ++j) chunk[3 * p + j] = fc.values[p * width + k + j];
    fc.cage.setPoints(std::move(chunk));
    const Evaluation r = evaluate(fc.cage, o, faces, uv, n, 0);
    for (int64_t i = 0; i < n; ++i)
      for (int j = 0; j < w; ++j) out[i * width + k + j] = r.positions[3 * i + j];
  }
  return out;
}

}  // namespace lisse::limit
