// The limit surface from a C++ program through find_package(lisse): reads a cage, tessellates its
// Catmull-Clark limit (watertight, unit normals), then projects points lifted off the surface
// back onto it with the closest-point query and prints how far they land from where they began.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "lisse/limit/closest_point.hpp"
#include "lisse/limit/tessellate.hpp"
#include "lisse/mesh/io.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MESH.obj\n", argv[0]);
    return 2;
  }
  try {
    const lisse::Mesh cage = lisse::Mesh::fromData(lisse::io::readMesh(argv[1]));
    const lisse::subdiv::Options options;
    const lisse::limit::Tessellation tess = lisse::limit::tessellate(cage, options, nullptr, 8);
    // every tessellation vertex, lifted by 1% of the size along its normal
    const std::vector<double>& p = tess.mesh.points();
    double lo = 1e300, hi = -1e300;
    for (double x : p) lo = std::min(lo, x), hi = std::max(hi, x);
    const double h = 0.01 * (hi - lo);
    std::vector<double> lifted(p.size());
    for (size_t i = 0; i < p.size(); ++i) lifted[i] = p[i] + h * tess.normals[i];
    const int64_t n = static_cast<int64_t>(p.size() / 3);
    const lisse::limit::ClosestPoints cp =
        lisse::limit::closestPoints(cage, options, lifted.data(), n);
    double worst = 0;
    for (size_t i = 0; i < p.size(); ++i) worst = std::max(worst, std::abs(cp.positions[i] - p[i]));
    std::printf("%s: limit tessellated into %d faces, %lld points projected back within %.3g\n",
                argv[1], tess.mesh.numFaces(), static_cast<long long>(n), worst);
    return tess.mesh.isClosed() == cage.isClosed() && worst < 1e-6 * (hi - lo) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
