#pragma once
// Shared by the anchor programs: arguments, input mesh, median timing, JSON output.
//   PROGRAM SCHEME LEVELS [--runs N] [--torus] [--boundary none|edge-only|edge-and-corner]
//           [--print-mesh]
// The mesh comes from stdin in the simple text format (tests/reference/simple_mesh.hpp) unless
// --torus asks for the built-in benchmark torus (256x256 quads, radii 1 and 0.3, one ring of
// edges around the tube with sharpness 2.5; split into triangles for loop). --print-mesh writes
// the input mesh to stdout and exits, so a Python benchmark can feed our kernel the same torus.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "simple_mesh.hpp"

namespace bench {

struct Args {
  std::string scheme;
  int levels = 0;
  int runs = 5;
  std::string boundary = "edge-only";
  simple_mesh::Mesh mesh;
};

[[noreturn]] inline void fail(const std::string& message) {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::exit(2);
}

inline Args parse(int argc, char** argv, const std::vector<std::string>& schemes) {
  std::string usage = std::string("usage: ") + argv[0] + " ";
  for (size_t i = 0; i < schemes.size(); ++i) usage += (i ? "|" : "") + schemes[i];
  usage += " LEVELS [--runs N] [--torus] [--boundary none|edge-only|edge-and-corner]";
  usage += " [--print-mesh] [< mesh]";
  if (argc < 3 || std::find(schemes.begin(), schemes.end(), argv[1]) == schemes.end())
    fail(usage);
  Args a;
  a.scheme = argv[1];
  a.levels = std::atoi(argv[2]);
  bool torus = false, print = false;
  for (int i = 3; i < argc; ++i) {
    const std::string opt = argv[i];
    if (opt == "--torus") torus = true;
    else if (opt == "--print-mesh") print = true;
    else if (opt == "--runs" && i + 1 < argc) a.runs = std::max(1, std::atoi(argv[++i]));
    else if (opt == "--boundary" && i + 1 < argc) a.boundary = argv[++i];
    else fail(usage);
  }
  if (a.levels < 1 || a.levels > 64) fail("LEVELS (a rate for osd_tessellate_bench) must be 1..64");
  if (torus) {
    a.mesh = simple_mesh::torus(256, 1.0, 0.3, 2.5f, a.scheme == "loop");
  } else {
    std::string error;
    if (!simple_mesh::read(std::cin, a.mesh, error)) fail("bad input mesh: " + error);
  }
  if (print) {
    simple_mesh::write(stdout, a.mesh);
    std::exit(0);
  }
  return a;
}

inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Median wall time in seconds of `runs` calls of f(); setup() runs untimed before each call.
template <typename Setup, typename F>
double median(int runs, Setup setup, F f) {
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    setup();
    const double t0 = now();
    f();
    t.push_back(now() - t0);
  }
  std::sort(t.begin(), t.end());
  return t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
}
template <typename F>
double median(int runs, F f) {
  return median(runs, [] {}, f);
}

}  // namespace bench
