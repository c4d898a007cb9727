// Face-varying limit by our kernel: the channel's own cage (subdiv::faceVaryingCage) evaluated
// as a surface, three columns of the data at a time.
#include <algorithm>

#include "limit/masks.hpp"

#include "lisse/limit/limit.hpp"
#include "lisse/subdiv/face_varying.hpp"

namespace lisse::limit {
namespace {

// All linear under Catmull-Clark: Far refines the values linearly at every level, so their
// surface is bilinear on a quad and, on an n-gon's sub-face i (the level-1 child at corner i:
// corner value, the two edge midpoints, the centroid), bilinear in the sub-face's (s, t). The
// sharpened cage would not give it: from the second level on its smooth edges inside a refined
// non-quad are not linear.
std::vector<double> linearFaceVarying(const Mesh& cage, const std::vector<double>& values,
                                      int width, const std::vector<int32_t>& indices,
                                      const int32_t* faces, const double* uv, int64_t n) {
  const auto& off = cage.faceOffsets();
  std::vector<double> out(static_cast<size_t>(n) * width, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const int32_t f = faces[i], b = off[f], size = off[f + 1] - off[f];
    const double* x = values.data();
    auto value = [&](int k) { return x + static_cast<int64_t>(indices[b + (k + size) % size]) * width; };
    double* o = out.data() + i * width;
    if (size == 4) {
      const double u = uv[2 * i], v = uv[2 * i + 1];
      const double w[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
      for (int k = 0; k < 4; ++k)
        for (int j = 0; j < width; ++j) o[j] += w[k] * value(k)[j];
      continue;
    }
    const int d = subfaceGrid(size);
    const int c = std::min(static_cast<int>(uv[2 * i]), d - 1), r = static_cast<int>(uv[2 * i + 1]);
    const int k = std::min(r * d + c, size - 1);
    const double s = 2 * (uv[2 * i] - c), t = 2 * (uv[2 * i + 1] - r);
    const double w[4] = {(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t};
    for (int j = 0; j < width; ++j) {
      double centroid = 0;
      for (int m = 0; m < size; ++m) centroid += value(m)[j];
      centroid /= size;
      const double corner = value(k)[j];
      const double next = 0.5 * (corner + value(k + 1)[j]), prev = 0.5 * (corner + value(k - 1)[j]);
      o[j] = w[0] * corner + w[1] * next + w[2] * centroid + w[3] * prev;
    }
  }
  return out;
}

}  // namespace

std::vector<double> evaluateFaceVarying(const Mesh& cage, const subdiv::Options& options,
                                        const std::vector<double>& values, int width,
                                        const std::vector<int32_t>& indices, const int32_t* faces,
                                        const double* uv, int64_t n) {
  subdiv::FaceVaryingCage fc =
      subdiv::faceVaryingCage(cage, values, width, indices, options.fvarLinear, options.boundary);
  // the channel's cage has the mesh's faces and holes, but its boundary rule is edge-only:
  // boundary "none"'s implicit holes are those of the mesh
  checkLocations(cage, options, faces, uv, n);
  if (options.fvarLinear == FVarLinear::All && options.scheme == subdiv::Scheme::CatmullClark)
    return linearFaceVarying(cage, values, width, indices, faces, uv, n);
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
