// osd_bench: the OpenSubdiv anchor (Far, double precision, single thread).
//   osd_bench catmull-clark|loop|bilinear LEVELS [--runs N] [--torus] [--boundary B] [< mesh]
// Prints JSON with median seconds of
//   create_refine_interpolate: TopologyRefinerFactory::Create + RefineUniform (full topology in
//                              the last level, as a mesh result needs) + Interpolate, all levels
//   interpolate:               PrimvarRefinerReal<double>::Interpolate alone, all levels
// The primvar buffer (all levels, OpenSubdiv's tutorial layout) is allocated and touched once,
// outside the timings: the anchor's best case.
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <memory>

#include "osd_input.hpp"

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

namespace {

struct Point3 {
  double x, y, z;
  void Clear() { x = y = z = 0; }
  void AddWithWeight(const Point3& p, double w) {
    x += w * p.x;
    y += w * p.y;
    z += w * p.z;
  }
};

using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;

}  // namespace

int main(int argc, char** argv) {
  bench::Args a = bench::parse(argc, argv, {"catmull-clark", "loop", "bilinear"});
  const simple_mesh::Mesh& m = a.mesh;

  const bench::OsdInput in = bench::osdInput(a);
  Far::TopologyRefiner::UniformOptions uniform(a.levels);
  uniform.fullTopologyInLastLevel = true;

  auto createAndRefine = [&] {
    std::unique_ptr<Far::TopologyRefiner> r(
        Factory::Create(in.desc, Factory::Options(in.scheme, in.sdc)));
    if (!r) bench::fail("OpenSubdiv rejected the mesh");
    r->RefineUniform(uniform);
    return r;
  };
  std::unique_ptr<Far::TopologyRefiner> refiner = createAndRefine();

  std::vector<Point3> buffer(refiner->GetNumVerticesTotal(), Point3{0, 0, 0});
  for (int v = 0; v < m.numVertices(); ++v)
    buffer[v] = Point3{m.points[3 * v], m.points[3 * v + 1], m.points[3 * v + 2]};
  auto interpolate = [&](const Far::TopologyRefiner& r) {
    Far::PrimvarRefinerReal<double> primvar(r);
    Point3* src = buffer.data();
    for (int level = 1; level <= a.levels; ++level) {
      Point3* dst = src + r.GetLevel(level - 1).GetNumVertices();
      primvar.Interpolate(level, src, dst);
      src = dst;
    }
  };

  std::unique_ptr<Far::TopologyRefiner> timed;
  const double all = bench::median(
      a.runs, [&] { timed.reset(); },
      [&] {
        timed = createAndRefine();
        interpolate(*timed);
      });
  const double interp = bench::median(a.runs, [&] { interpolate(*refiner); });

  const Far::TopologyLevel& last = refiner->GetLevel(a.levels);
  std::printf(
      "{\"anchor\": \"opensubdiv\", \"scheme\": \"%s\", \"levels\": %d, \"runs\": %d, "
      "\"vertices\": %d, \"faces\": %d, \"create_refine_interpolate\": %.6g, "
      "\"interpolate\": %.6g}\n",
      a.scheme.c_str(), a.levels, a.runs, last.GetNumVertices(), last.GetNumFaces(), all, interp);
  return 0;
}
