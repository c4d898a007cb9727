#include "backend/opensubdiv_refiner.hpp"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/core/errors.hpp"

namespace lisse::subdiv::osd {
namespace {

namespace Sdc = OpenSubdiv::Sdc;

// OpenSubdiv signals failure only by a null result; the reason arrives through its callbacks
// (topology problems as warnings, runtime errors as errors).
thread_local std::string osdMessages;

void recordError(Far::ErrorType, const char* message) {
  osdMessages += osdMessages.empty() ? "" : "; ";
  osdMessages += message;
}
void recordWarning(const char* message) { recordError(Far::FAR_NO_ERROR, message); }

Sdc::SchemeType toOsd(Scheme s) {
  switch (s) {
    case Scheme::CatmullClark: return Sdc::SCHEME_CATMARK;
    case Scheme::Loop: return Sdc::SCHEME_LOOP;
    case Scheme::Bilinear: return Sdc::SCHEME_BILINEAR;
  }
  throw std::invalid_argument("scheme: unknown value");
}

Sdc::Options toOsd(const Options& o) {
  Sdc::Options s;
  switch (o.boundary) {
    case Boundary::None: s.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE); break;
    case Boundary::EdgeOnly:
      s.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
      break;
    case Boundary::EdgeAndCorner:
      s.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
      break;
  }
  s.SetCreasingMethod(o.creaseMethod == CreaseMethod::Chaikin ? Sdc::Options::CREASE_CHAIKIN
                                                              : Sdc::Options::CREASE_UNIFORM);
  s.SetTriangleSubdivision(o.triangleRule == TriangleRule::Smooth ? Sdc::Options::TRI_SUB_SMOOTH
                                                                  : Sdc::Options::TRI_SUB_CATMARK);
  // lisse's FVarLinear lists the values in Sdc's enum order.
  static_assert(static_cast<int>(FVarLinear::All) == Sdc::Options::FVAR_LINEAR_ALL);
  s.SetFVarLinearInterpolation(
      static_cast<Sdc::Options::FVarLinearInterpolation>(static_cast<int>(o.fvarLinear)));
  return s;
}

}  // namespace

void startMessages() {
  Far::SetErrorCallback(recordError);
  Far::SetWarningCallback(recordWarning);
  osdMessages.clear();
}

const std::string& messages() { return osdMessages; }

void requireTriangles(const Mesh& cage, const Options& options) {
  // OpenSubdiv would reject this too, but without naming the face.
  if (options.scheme != Scheme::Loop) return;
  const auto& sizes = cage.faceSizes();
  for (int32_t f = 0; f < cage.numFaces(); ++f)
    if (sizes[f] != 3)
      throw TopologyError("the loop scheme needs triangles: face " + std::to_string(f) + " has " +
                          std::to_string(sizes[f]) + " vertices");
}

// Bfr counts the faces around a vertex in a short (a fan of 50,000 triangles crashed its
// VertexDescriptor); Far reports its own limits (a face of more than 65535 vertices) itself.
void requireWithinLimits(const Mesh& cage) {
  constexpr int32_t kMaxFacesAtVertex = 32767;
  std::vector<int32_t> facesAt(static_cast<size_t>(cage.numVertices()), 0);
  for (int32_t v : cage.faceVertices())
    if (++facesAt[v] > kMaxFacesAtVertex)
      throw TopologyError("backend='opensubdiv': vertex " + std::to_string(v) + " is in more than " +
                          std::to_string(kMaxFacesAtVertex) + " faces, more than OpenSubdiv holds");
}

std::unique_ptr<Far::TopologyRefiner> baseRefiner(const Mesh& cage, const Options& options,
                                                  int numFVarValues, const int32_t* fvarIndices) {
  requireTriangles(cage, options);
  requireWithinLimits(cage);
  std::vector<int32_t> creaseVerts, cornerVerts, holeFaces;
  std::vector<float> creaseWeights, cornerWeights;
  const auto& edgeVerts = cage.edgeVertices();
  const auto& edgeSharp = cage.edgeSharpness();
  for (size_t e = 0; e < edgeSharp.size(); ++e)
    if (edgeSharp[e] > 0) {
      creaseVerts.insert(creaseVerts.end(), {edgeVerts[2 * e], edgeVerts[2 * e + 1]});
      creaseWeights.push_back(static_cast<float>(edgeSharp[e]));
    }
  const auto& vertexSharp = cage.vertexSharpness();
  for (size_t v = 0; v < vertexSharp.size(); ++v)
    if (vertexSharp[v] > 0) {
      cornerVerts.push_back(static_cast<int32_t>(v));
      cornerWeights.push_back(static_cast<float>(vertexSharp[v]));
    }
  const auto& holes = cage.holes();
  for (size_t f = 0; f < holes.size(); ++f)
    if (holes[f]) holeFaces.push_back(static_cast<int32_t>(f));

  Far::TopologyDescriptor desc;
  desc.numVertices = cage.numVertices();
  desc.numFaces = cage.numFaces();
  desc.numVertsPerFace = cage.faceSizes().data();
  desc.vertIndicesPerFace = cage.faceVertices().data();
  desc.numCreases = static_cast<int>(creaseWeights.size());
  desc.creaseVertexIndexPairs = creaseVerts.data();
  desc.creaseWeights = creaseWeights.data();
  desc.numCorners = static_cast<int>(cornerWeights.size());
  desc.cornerVertexIndices = cornerVerts.data();
  desc.cornerWeights = cornerWeights.data();
  desc.numHoles = static_cast<int>(holeFaces.size());
  desc.holeIndices = holeFaces.data();
  Far::TopologyDescriptor::FVarChannel channel;
  if (fvarIndices) {
    channel.numValues = numFVarValues;
    channel.valueIndices = fvarIndices;
    desc.numFVarChannels = 1;
    desc.fvarChannels = &channel;
  }
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  startMessages();
  std::unique_ptr<Far::TopologyRefiner> refiner(
      Factory::Create(desc, Factory::Options(toOsd(options.scheme), toOsd(options))));
  if (!refiner)
    throw TopologyError("OpenSubdiv rejected the mesh: " +
                        (osdMessages.empty() ? std::string("no reason given") : osdMessages));
  return refiner;
}

void refineUniform(Far::TopologyRefiner& refiner, int levels) {
  // OpenSubdiv stores the refinement level in 4 bits (UniformOptions::refinementLevel).
  if (levels < 0 || levels > 15)
    throw std::invalid_argument("levels: " + std::to_string(levels) +
                                " is out of range; OpenSubdiv accepts 0 to 15");
  if (levels == 0) return;
  Far::TopologyRefiner::UniformOptions uniform(levels);
  uniform.fullTopologyInLastLevel = true;
  refiner.RefineUniform(uniform);
  if (refiner.GetMaxLevel() != levels)
    throw std::runtime_error("OpenSubdiv could not refine the mesh: " + osdMessages);
}

}  // namespace lisse::subdiv::osd
