// An implicit surface from a C++ program through find_package(lisse): compiles a sphere of
// radius 1 minus a cylinder of radius 1/2 (a pierced ball), meshes it with marching cubes on a
// 64^3 grid, uniformly and with the interval octree, and checks that both give the same closed
// mesh whose enclosed volume is the closed form 4/3 pi - the drilled cylinder with its caps,
// within the grid's error.
#include <cmath>
#include <cstdio>

#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/tape.hpp"
#include "lisse/mesh/mesh.hpp"

namespace {
// Signed volume enclosed by a closed triangle mesh (divergence theorem).
double enclosedVolume(const std::vector<double>& p, const std::vector<int32_t>& t) {
  double v = 0;
  for (size_t i = 0; i < t.size(); i += 3) {
    const double* a = &p[3 * t[i]];
    const double* b = &p[3 * t[i + 1]];
    const double* c = &p[3 * t[i + 2]];
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return v / 6;
}
}  // namespace

int main() {
  try {
    namespace li = lisse::implicit;
    // f < 0 inside: max(ball, -cylinder) removes the cylinder x^2 + y^2 < 1/4 from the ball.
    const li::TapePtr tape = li::compile("max(x^2 + y^2 + z^2 - 1, 0.25 - x^2 - y^2)", "xyz");
    const double box[6] = {-1.1, 1.1, -1.1, 1.1, -1.1, 1.1};
    const int res[3] = {64, 64, 64};
    li::SurfaceResult uniform = li::marchingCubes(*tape, box, res, false);
    li::SurfaceResult pruned = li::marchingCubes(*tape, box, res, true);
    const bool same = uniform.points == pruned.points && uniform.triangles == pruned.triangles;
    // Ball minus the drilled part: the cylinder r = 1/2 between the caps at |z| = sqrt(3)/2 and
    // the two spherical caps beyond them (height h = 1 - sqrt(3)/2 each).
    const double pi = std::acos(-1.0), zc = std::sqrt(3.0) / 2, h = 1 - zc;
    const double exact = 4 * pi / 3 - pi * 0.25 * 2 * zc - 2 * pi * h * h * (3 - h) / 3;
    // Orientation: normals towards f > 0, i.e. outwards, so the volume is positive.
    const double volume = enclosedVolume(uniform.points, uniform.triangles);
    const size_t triangles = uniform.triangles.size() / 3;
    std::printf("pierced ball, 64^3: %zu triangles; interval octree: %lld point evaluations "
                "instead of %lld, same mesh: %s\n", triangles,
                static_cast<long long>(pruned.pointEvals),
                static_cast<long long>(uniform.pointEvals), same ? "yes" : "NO");
    const lisse::Mesh mesh = li::surfaceMesh(std::move(uniform));
    std::printf("closed: %s, euler characteristic %lld (a torus: 0); volume %.5f, exact %.5f\n",
                mesh.isClosed() ? "yes" : "no", static_cast<long long>(mesh.eulerCharacteristic()), volume,
                exact);
    const bool ok = same && mesh.isClosed() && mesh.eulerCharacteristic() == 0 &&
                    std::abs(volume - exact) < 0.01 * exact &&
                    pruned.pointEvals < uniform.pointEvals;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
