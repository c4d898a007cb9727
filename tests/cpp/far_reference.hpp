#pragma once
// What the C++ tests that compare with OpenSubdiv share: the bounding-box diagonal, the corpus
// folder, and a Far refiner built here from a Mesh with OpenSubdiv's API alone (faces, creases
// by vertex pair, corners, holes, options), so a test's reference does not go through lisse's
// own backend code.
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::test {

inline double diagonal(const std::vector<double>& p) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t i = 0; i < p.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], p[i]);
    hi[i % 3] = std::max(hi[i % 3], p[i]);
  }
  double d = 0;
  for (int k = 0; k < 3; ++k) d += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return std::sqrt(d);
}

/// Subdivision options in one call (the tests sweep every combination).
inline subdiv::Options options(subdiv::Scheme s = subdiv::Scheme::CatmullClark,
                               Boundary b = Boundary::EdgeAndCorner,
                               CreaseMethod c = CreaseMethod::Uniform,
                               TriangleRule t = TriangleRule::CatmullClark) {
  subdiv::Options o;
  o.scheme = s;
  o.boundary = b;
  o.creaseMethod = c;
  o.triangleRule = t;
  return o;
}

#ifdef LISSE_CORPUS_DIR
inline std::string corpusDir() {
  const char* env = std::getenv("LISSE_CORPUS");
  return env && *env ? env : LISSE_CORPUS_DIR;
}
#endif

inline std::unique_ptr<OpenSubdiv::Far::TopologyRefiner> farRefiner(const Mesh& m,
                                                                      const subdiv::Options& o) {
  namespace Far = OpenSubdiv::Far;
  namespace Sdc = OpenSubdiv::Sdc;
  std::vector<int32_t> creases, corners, holes;
  std::vector<float> cw, vw;
  for (int32_t e = 0; e < m.numEdges(); ++e)
    if (m.edgeSharpness()[e] > 0) {
      creases.insert(creases.end(), {m.edgeVertices()[2 * e], m.edgeVertices()[2 * e + 1]});
      cw.push_back(static_cast<float>(m.edgeSharpness()[e]));
    }
  for (int32_t v = 0; v < m.numVertices(); ++v)
    if (m.vertexSharpness()[v] > 0) {
      corners.push_back(v);
      vw.push_back(static_cast<float>(m.vertexSharpness()[v]));
    }
  for (int32_t f = 0; f < m.numFaces(); ++f)
    if (m.holes()[f]) holes.push_back(f);
  Far::TopologyDescriptor d;
  d.numVertices = m.numVertices();
  d.numFaces = m.numFaces();
  d.numVertsPerFace = m.faceSizes().data();
  d.vertIndicesPerFace = m.faceVertices().data();
  d.numCreases = static_cast<int>(cw.size());
  d.creaseVertexIndexPairs = creases.data();
  d.creaseWeights = cw.data();
  d.numCorners = static_cast<int>(vw.size());
  d.cornerVertexIndices = corners.data();
  d.cornerWeights = vw.data();
  d.numHoles = static_cast<int>(holes.size());
  d.holeIndices = holes.data();
  Sdc::Options so;
  so.SetVtxBoundaryInterpolation(o.boundary == Boundary::None ? Sdc::Options::VTX_BOUNDARY_NONE
                                 : o.boundary == Boundary::EdgeOnly
                                     ? Sdc::Options::VTX_BOUNDARY_EDGE_ONLY
                                     : Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  so.SetCreasingMethod(o.creaseMethod == CreaseMethod::Chaikin ? Sdc::Options::CREASE_CHAIKIN
                                                               : Sdc::Options::CREASE_UNIFORM);
  so.SetTriangleSubdivision(o.triangleRule == TriangleRule::Smooth ? Sdc::Options::TRI_SUB_SMOOTH
                                                                   : Sdc::Options::TRI_SUB_CATMARK);
  const Sdc::SchemeType scheme = o.scheme == subdiv::Scheme::Loop       ? Sdc::SCHEME_LOOP
                                 : o.scheme == subdiv::Scheme::Bilinear ? Sdc::SCHEME_BILINEAR
                                                                        : Sdc::SCHEME_CATMARK;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  return std::unique_ptr<Far::TopologyRefiner>(
      Factory::Create(d, Factory::Options(scheme, so)));
}

}  // namespace lisse::test
