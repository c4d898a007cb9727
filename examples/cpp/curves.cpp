// Curves from a C++ pipeline: the exact NURBS circle, its length, its intersections with a line
// and with a second circle, and its overlap with itself; checked against closed forms.
#include <cmath>
#include <cstdio>

#include "lisse/curves/curve.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/intersect.hpp"

namespace lc = lisse::curves;

lc::Curve circle(double cx, double cy, double r) {
  const double h = std::sqrt(0.5);
  const double unit[9][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}};
  double P[18], w[9];
  for (int i = 0; i < 9; ++i) {
    P[2 * i] = cx + r * unit[i][0];
    P[2 * i + 1] = cy + r * unit[i][1];
    w[i] = i % 2 ? h : 1.0;
  }
  const double U[12] = {0, 0, 0, .25, .25, .5, .5, .75, .75, 1, 1, 1};
  return lc::Curve::bspline(P, 9, 2, U, 2, w);
}

int main() {
  try {
    const lc::Curve a = circle(0, 0, 1), b = circle(1, 0, 1);
    const double length = lc::arcLengthTable(a).length();
    const double line[4] = {-2, 0.5, 2, 0.5};
    const lc::Curve chord = lc::Curve::bezier(line, 2, 2, nullptr);
    const lc::Intersections withLine = lc::intersect(a, chord);
    const lc::Intersections withCircle = lc::intersect(a, b);
    const lc::Intersections withItself = lc::intersect(a, a);
    std::printf("circle length %.15f (2 pi = %.15f)\n", length, 2 * M_PI);
    for (size_t i = 0; i < withLine.s.size(); ++i)
      std::printf("line hits at (%.12f, %.12f)\n", withLine.points[2 * i], withLine.points[2 * i + 1]);
    for (size_t i = 0; i < withCircle.s.size(); ++i)
      std::printf("circles meet at (%.12f, %.12f)\n", withCircle.points[2 * i], withCircle.points[2 * i + 1]);
    for (size_t i = 0; i < withItself.overlaps.size() / 4; ++i)
      std::printf("overlap with itself: s in [%g, %g], t in [%g, %g]\n", withItself.overlaps[4 * i],
                  withItself.overlaps[4 * i + 1], withItself.overlaps[4 * i + 2], withItself.overlaps[4 * i + 3]);
    bool ok = std::abs(length - 2 * M_PI) < 1e-12 && withLine.s.size() == 2 &&
              withCircle.s.size() == 2 && withItself.overlaps.size() == 4 && withItself.s.empty();
    for (size_t i = 0; i < withLine.s.size(); ++i)
      ok = ok && std::abs(std::abs(withLine.points[2 * i]) - std::sqrt(0.75)) < 1e-12;
    for (size_t i = 0; i < withCircle.s.size(); ++i)
      ok = ok && std::abs(withCircle.points[2 * i] - 0.5) < 1e-12 &&
           std::abs(std::abs(withCircle.points[2 * i + 1]) - std::sqrt(0.75)) < 1e-12;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
