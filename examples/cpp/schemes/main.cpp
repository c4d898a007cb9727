// The schemes OpenSubdiv lacks, from a C++ program through find_package(lisse): reads a
// triangle mesh, refines it twice with Loop's scheme in Warren's weights and once with Doo-Sabin,
// checks that closed stays closed with the same Euler characteristic, then refines a square
// with Chaikin's corner cutting and checks its limit points lie on the quadratic B-spline.
#include <cmath>
#include <cstdio>
#include <vector>

#include "lisse/mesh/io.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/schemes/curves.hpp"
#include "lisse/schemes/schemes.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s TRIANGLES.obj\n", argv[0]);
    return 2;
  }
  try {
    namespace ls = lisse::schemes;
    const lisse::Mesh cage = lisse::Mesh::fromData(lisse::io::readMesh(argv[1]));
    const lisse::Mesh loop = ls::subdivide(cage, ls::Scheme::LoopWarren, 2).mesh;
    const lisse::Mesh dual = ls::subdivide(loop, ls::Scheme::DooSabin, 1).mesh;
    std::printf("%s: %d triangles -> loop-warren x2: %d -> doo-sabin: %d faces\n", argv[1],
                cage.numFaces(), loop.numFaces(), dual.numFaces());
    bool ok = loop.numFaces() == 16 * cage.numFaces();
    for (const lisse::Mesh* m : {&loop, &dual})
      ok = ok && m->isClosed() == cage.isClosed() &&
           m->eulerCharacteristic() == cage.eulerCharacteristic();

    // Chaikin on the unit square: the limit points are the edge midpoints of the refined
    // polygon, on the quadratic B-spline of the square (its middle at each side's midpoint).
    const std::vector<double> square = {0, 0, 1, 0, 1, 1, 0, 1};
    ls::CurveOptions closed;
    closed.closed = true;
    const std::vector<double> fine =
        ls::subdivideCurve(square.data(), 4, 2, ls::CurveScheme::Chaikin, 3, closed);
    const std::vector<double> coarseLimit =
        ls::curveLimitPoints(square.data(), 4, 2, ls::CurveScheme::Chaikin, closed);
    std::printf("chaikin x3: %zu points; limit at the first side's middle (%.3f, %.3f)\n",
                fine.size() / 2, coarseLimit[0], coarseLimit[1]);
    ok = ok && fine.size() == 2 * 32 && std::abs(coarseLimit[0] - 0.5) < 1e-15 &&
         std::abs(coarseLimit[1]) < 1e-15;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
