// Where the time of lisse.implicit.surface goes, phase by phase, for one expression on an N^3
// grid (default the sphere at 256^3): the uniform method's grid evaluation alone (the same
// per-plane evaluator, planes in parallel), its whole marching cubes, the interval method's
// whole marching cubes, and building the returned Mesh from their arrays (the same for both
// methods: same vertices and triangles). Prints one JSON line of best-of-runs seconds.
// --only interval: the interval method alone (for a profiler).
//   implicit_phases [--expr EXPR] [--box L] [--n N] [--runs R] [--only interval]
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/eval.hpp"

using namespace lisse::implicit;

template <class F>
double best(int runs, F&& f) {
  double t = 1e30;
  for (int r = 0; r < runs; ++r) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t = std::min(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  return t;
}

int main(int argc, char** argv) {
  std::string expr = "x^2 + y^2 + z^2 - 1";
  double L = 1.2;
  int n = 256, runs = 5;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string o = argv[i];
    if (o == "--expr") expr = argv[i + 1];
    else if (o == "--box") L = std::atof(argv[i + 1]);
    else if (o == "--n") n = std::atoi(argv[i + 1]);
    else if (o == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
    else if (o == "--only" && std::string(argv[i + 1]) == "interval") only = argv[i + 1];
    else {
      std::fprintf(stderr,
                   "usage: %s [--expr EXPR] [--box L] [--n N] [--runs R] [--only interval]\n",
                   argv[0]);
      return 2;
    }
  }
  const TapePtr tape = compile(expr, "xyz");
  const double box[6] = {-L, L, -L, L, -L, L};
  const int res[3] = {n, n, n};
  std::vector<double> xs(n + 1);
  for (int i = 0; i <= n; ++i) xs[i] = lattice(-L, L, i, n);

  if (only == "interval") {
    size_t triangles = 0;
    const double interval = best(runs, [&] {
      triangles = marchingCubes(*tape, box, res, true).triangles.size() / 3;
    });
    std::printf("{\"n\": %d, \"triangles\": %zu, \"interval_marching_cubes\": %.6g}\n", n,
                triangles, interval);
    return 0;
  }
  const GridEvaluator ev(*tape, xs.data(), xs.size(), xs.data(), xs.size());
  struct Local {
    GridEvaluator::Scratch scratch;
    std::vector<double> plane;
  };
  tbb::enumerable_thread_specific<Local> tls;
  const double evalOnly = best(runs, [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, n + 1), [&](const tbb::blocked_range<int>& r) {
      Local& l = tls.local();
      l.plane.resize(xs.size() * xs.size());
      for (int k = r.begin(); k != r.end(); ++k) ev.plane(xs[k], l.plane.data(), l.scratch);
    });
  });
  size_t triangles = 0;
  const double uniform =
      best(runs, [&] { triangles = marchingCubes(*tape, box, res, false).triangles.size() / 3; });
  const double interval = best(runs, [&] { marchingCubes(*tape, box, res, true); });
  const SurfaceResult once = marchingCubes(*tape, box, res, false);
  double mesh = 1e30;
  for (int r = 0; r < runs; ++r) {
    SurfaceResult input = once;  // surfaceMesh consumes its input
    const auto a = std::chrono::steady_clock::now();
    const lisse::Mesh m = surfaceMesh(std::move(input));
    mesh = std::min(mesh, std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::printf(
      "{\"n\": %d, \"triangles\": %zu, \"uniform_evaluation\": %.6g, \"uniform_marching_cubes\": "
      "%.6g, \"interval_marching_cubes\": %.6g, \"mesh_build\": %.6g}\n",
      n, triangles, evalOnly, uniform, interval, mesh);
  return 0;
}
