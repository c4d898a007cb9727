// The OpenSubdiv anchors' common set-up: the base mesh of the arguments as a Far topology
// descriptor (pointing into a.mesh, which must outlive it) with the scheme and boundary asked for.
#pragma once
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/sdc/options.h>
#include <opensubdiv/sdc/types.h>

#include "bench_common.hpp"

namespace bench {

struct OsdInput {
  OpenSubdiv::Far::TopologyDescriptor desc;
  OpenSubdiv::Sdc::Options sdc;
  OpenSubdiv::Sdc::SchemeType scheme;
};

inline OsdInput osdInput(const Args& a) {
  namespace Sdc = OpenSubdiv::Sdc;
  const simple_mesh::Mesh& m = a.mesh;
  OsdInput in;
  in.desc.numVertices = m.numVertices();
  in.desc.numFaces = m.numFaces();
  in.desc.numVertsPerFace = m.faceSizes.data();
  in.desc.vertIndicesPerFace = m.faceVertices.data();
  in.desc.numCreases = static_cast<int>(m.creaseSharpness.size());
  in.desc.creaseVertexIndexPairs = m.creaseVertices.data();
  in.desc.creaseWeights = m.creaseSharpness.data();
  in.sdc.SetVtxBoundaryInterpolation(a.boundary == "none" ? Sdc::Options::VTX_BOUNDARY_NONE
                                     : a.boundary == "edge-and-corner"
                                         ? Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER
                                         : Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  in.scheme = a.scheme == "loop"       ? Sdc::SCHEME_LOOP
              : a.scheme == "bilinear" ? Sdc::SCHEME_BILINEAR
                                       : Sdc::SCHEME_CATMARK;
  return in;
}

}  // namespace bench
