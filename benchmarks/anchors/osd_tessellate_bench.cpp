// osd_tessellate_bench: the OpenSubdiv anchor for tessellating the limit surface (single
// thread, double precision), OpenSubdiv's own path (bfr_tutorial_2_1): per face, a Bfr::Surface
// from a caching RefinerSurfaceFactory, a uniform Bfr::Tessellation of its parameterisation at
// RATE, and the position and both tangents (for normals) of every tessellation coordinate.
//   osd_tessellate_bench catmull-clark RATE [--runs N] [--boundary B] [< mesh]
// (RATE is read where the other anchors read LEVELS.) Prints JSON with the median seconds of
// the whole job (factory creation included; the Far refiner of the base mesh built once outside)
// and the number of points evaluated.
#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/bfr/tessellation.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <memory>
#include <vector>

#include "osd_input.hpp"

namespace Bfr = OpenSubdiv::Bfr;
namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

int main(int argc, char** argv) {
  bench::Args a = bench::parse(argc, argv, {"catmull-clark"});
  const int rate = a.levels;
  const simple_mesh::Mesh& m = a.mesh;
  const bench::OsdInput in = bench::osdInput(a);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(
      Factory::Create(in.desc, Factory::Options(in.scheme, in.sdc)));
  if (!refiner) bench::fail("OpenSubdiv rejected the mesh");

  std::vector<double> coords, patch, pos, du, dv;
  std::vector<int> facets;
  long long points = 0;
  auto job = [&] {
    Bfr::RefinerSurfaceFactory<> factory(*refiner);
    Bfr::Surface<double> surface;
    Bfr::Tessellation::Options topts;
    topts.SetFacetSize(4).PreserveQuads(true);
    points = 0;
    for (int f = 0; f < m.numFaces(); ++f) {
      if (!factory.InitVertexSurface(f, &surface)) continue;
      Bfr::Tessellation tess(surface.GetParameterization(), rate, topts);
      const int n = tess.GetNumCoords();
      coords.resize(2 * static_cast<size_t>(n));
      tess.GetCoords(coords.data());
      facets.resize(4 * static_cast<size_t>(tess.GetNumFacets()));
      tess.GetFacets(facets.data());
      patch.resize(3 * static_cast<size_t>(surface.GetNumPatchPoints()));
      surface.PreparePatchPoints(m.points.data(), 3, patch.data(), 3);
      pos.resize(3 * static_cast<size_t>(n)), du.resize(pos.size()), dv.resize(pos.size());
      for (int i = 0; i < n; ++i)
        surface.Evaluate(&coords[2 * i], patch.data(), 3, &pos[3 * i], &du[3 * i], &dv[3 * i]);
      points += n;
    }
  };
  const double t = bench::median(a.runs, [] {}, job);
  std::printf("{\"anchor\": \"opensubdiv-bfr-tessellation\", \"rate\": %d, \"runs\": %d, "
              "\"points\": %lld, \"tessellate\": %.6g}\n", rate, a.runs, points, t);
  return 0;
}
